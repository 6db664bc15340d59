#pragma once
// `lotus batch FILE`: flies the cases of a case file (studies/batch/batch_file.hpp documents the
// format) through the batch engine (core/batch/batch_runner.hpp) and writes one row per case.
//
// Grouping. The batch engine flies one system prototype: the law's configuration, the forces, the
// epoch, the altitude floor, the scheme and its settings, and the recording interval are shared by
// all its lanes, while the thrust, mass flow, dry mass, initial state, time limit, exhaust speed
// and the law's per-lane values (Q-law weights and coasting thresholds; DAG weights, thresholds
// and initial elements: GuidedSystem::set_law_lane) are per lane (set by the Loader). So the cases
// are grouped by prototype_key() (equal text = shareable prototype), each group flies in
// ONE batch::run call on SIMD packs of lotus::dvec, in order of first appearance, one group after
// another (each call uses all the threads), and every result is written by its case index. A
// lane's arithmetic does not depend on the other lanes (core tests check lanes against scalar runs
// bit for bit), so a case's result is the same whatever the grouping, the thread count and the
// order of the cases in the file.
//
// Output folder (--out, default results/<file stem>):
//   cases.csv     one row per case, in file order: index, name, status (the Outcome's name, or
//                 "input_error: <message>" for a case whose set-up failed; its other fields are
//                 empty), law, scheme, group, tof_s, propellant_kg, dv_m_s (exhaust speed x
//                 ln(m0/m)), steps (held: segments; adaptive: accepted steps), rejected, the final
//                 Cartesian state (x_km .. vz_km_s), the final osculating elements (a_km, e, i_deg,
//                 raan_deg, argp_deg, ta_deg) and mass_kg. Numbers in shortest round-trip form; a
//                 value that is not finite is left empty (never NaN).
//   summary.json  counts per outcome, cases, groups, the input errors, the files (relative to the
//                 folder): only what the cases give, so a resumed or merged run writes the same
//                 bytes. This process's threads, wall time, cases per second and lane usage are
//                 printed (`--json`: under "run"), not written.
//   results.sqlite  the results store (studies/store/README.md): each block of --block-cases
//                 cases (default 1,024; one batch-engine call each) is committed as it finishes;
//                 --resume continues a killed run, --shard K/N flies a part for `lotus merge`.
//   samples/<name>.oem  with --oem: the same samples as a CCSDS OEM 3.0 (one segment; GCRF, UTC,
//                 km, km/s; studies/oem/README.md). Written by the command at its end (not by
//                 `lotus merge`); a resumed run writes them again, alike but for CREATION_DATE.
//   samples/<name>.csv  per recorded case (record_every_s > 0): the rows of batch::sample_rows,
//                 t_s, Cartesian state, elements, mass, thrust angles (deg), throttle, and, with a
//                 reference case, the RIC state relative to it (ric_*_km, ric_v*_km_s); the
//                 reference's state between its samples is cubic Hermite in position (its
//                 velocity the derivative): exact at the reference's own sample times, so record
//                 both with the same record_every_s. Where the reference has ended the RIC cells
//                 are empty.
// With canonical units (forces.mu_km3_s2) the "km" and "s" columns are length and time units.
#include <cstddef>
#include <iosfwd>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/batch/batch_runner.hpp"
#include "core/batch/sample_rows.hpp"
#include "studies/batch/batch_file.hpp"
#include "studies/store/results_store.hpp"
#include "studies/store/study.hpp"

namespace lotus::studies {

struct BatchCommandOptions {
  std::string file;
  std::string out_dir;            ///< empty: results/<file stem>
  int threads = 0;                ///< 0: all cores
  bool json = false;              ///< print summary.json on stdout
  bool progress = true;           ///< progress on stderr (a terminal only: studies/progress/progress.hpp)
  bool json_progress = false;     ///< --json-progress: JSON progress lines on stderr instead
  bool resume = false;            ///< continue the run whose store is in the output folder
  bool overwrite = false;         ///< replace the previous run's files (studies/output/output_folder.hpp)
  std::optional<Shard> shard;     ///< --shard K/N: only those cases, into a shard store
  std::string program = "lotus";  ///< how the user called lotus (the printed resume command)
  /// Cases per batch-engine call and per store commit (a kill loses at most the block in flight;
  /// studies/store/README.md has the measured cost of smaller blocks).
  std::size_t block_cases = 1024;
  /// --oem: also samples/<name>.oem, each recorded case's samples as a CCSDS OEM 3.0 (studies/oem/);
  /// every recorded case then needs an epoch_utc and a forces preset (Earth, km, s)
  bool oem = false;
};

struct BatchCaseOutput {
  std::size_t index = 0;
  std::string name;
  std::string status;               ///< the outcome's name, or "input_error: ..."
  std::optional<InputError> error;  ///< the case's set-up error
  std::string law, scheme;          ///< "qlaw" | "dag" | "coast", "held" | "adaptive" (empty on an error)
  std::size_t group = 0;            ///< its batch-engine call (0, 1, ... in order of first appearance)
  /// As the batch engine returned it: y is the scheme's state vector (held: p, f, g, h, k, L, m;
  /// adaptive: x, y, z, vx, vy, vz, m); its samples are moved into `samples`.
  batch::CaseResult<7> result{};
  CartesianState<double> final_state{};
  Keplerian<double> final_elements{};
  std::vector<batch::SampleRow> samples;
};

struct BatchRunResult {
  std::vector<BatchCaseOutput> cases;  ///< by case index
  std::size_t groups = 0;
  batch::BatchStats stats{};
};

/// Flies every valid case of `file` on `threads` threads (0: all).
BatchRunResult run_batch(const BatchFile& file, int threads);

/// Writes cases.csv, samples/ and summary.json in `dir` from every case of the study as stored
/// (by batch_command, or joined by `lotus merge`) and the store's description; `msg` (if given)
/// gets the summary line (or, with `json`, summary.json plus this process's `run` figures), `err`
/// the input errors. Returns the exit code of the study (2 input errors, 1 failed cases, 0).
int write_batch_outputs(const std::string& dir, const std::map<std::string, std::string>& meta,
                        const std::vector<StoredCase>& rows, std::ostream* msg = nullptr, bool json = false,
                        const nlohmann::json* run = nullptr, std::ostream* err = nullptr);

/// The command: reads opt.file, flies it, writes the output folder. Returns 0 when every case
/// succeeded (guided: converged; coast: reached its time limit), 1 when a flown case did not, 2
/// when some case had an input error (its row says why); a fatal input error is thrown.
int batch_command(const BatchCommandOptions& opt, std::ostream& out, std::ostream& err);

}  // namespace lotus::studies
