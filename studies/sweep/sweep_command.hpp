#pragma once
// `lotus sweep FILE`: a design of experiments over any scalar of a mission scenario. The sweep
// file (TOML) names the scenario, the design and the parameters:
//
//   scenario = "debris_chase.toml"   # relative to the sweep file
//   design = "lhs"                   # full-factorial | lhs | sobol
//   samples = 16                     # lhs and sobol: an integer 1 ... 1000000 (full-factorial:
//                                    # the product of the levels)
//   seed = 1                         # lhs, and sobol (Owen-scrambled: designs.hpp); integer >= 0
//   forces = "j2-drag"               # optional: override the scenario's preset
//   alternatives = false             # fly the transfer's `compare` methods in every case
//   capture_sweep = false            # keep the scenario's own [sweep] in every case
//   threads = 0                      # 0: all cores
//   [[parameter]]
//   path = "target.mass_kg"          # a TOML path of the scenario: table.key, phase[2].key or
//                                    # phase[chase].key (by name), phase[0].law.eta_min
//   values = [5.0, 20.0, 50.0]       # full-factorial levels
//   range = [5.0, 100.0]             # lhs / sobol bounds
//
// Every key is type-checked (a string, a boolean or an integer where one is due: `forces = 3`,
// `samples = 2.7` or `samples = 1e12` is an InputError naming the key, never ignored or cast).
//
// Each case is the scenario's TOML with the parameters set, read by the scenario parser (so a
// value out of range is that case's InputError, naming the field) and flown by run_mission.
// A failing case is a row with its status; the sweep goes on.
//
// Cases run in parallel; each finished row is committed to the output folder's results store
// (results.sqlite, studies/store/README.md) under the case's content key, and sweep.csv is
// written from the store in case order at the end. `--resume` continues a killed or interrupted
// run (nothing finished is recomputed, the outputs are byte-identical to an uninterrupted run's;
// a changed sweep file, scenario, lotus version or data file is refused, naming what changed).
// SIGINT / SIGTERM: the cases in flight finish, the store is flushed, and the command exits with
// 128 + the signal number, printing the command that resumes. `--shard K/N` runs the cases
// i with i mod N == K - 1 into a shard store only (no sweep.csv); `lotus merge` joins shards.
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "studies/store/distributor.hpp"
#include "studies/store/results_store.hpp"
#include "studies/store/study.hpp"

namespace lotus::studies {

/// One [[parameter]] of a sweep file.
struct SweepParameter {
  std::string path;
  std::vector<double> values;  ///< full-factorial
  double lo = 0.0, hi = 0.0;   ///< lhs / sobol
};

/// A sweep file as read (the keys above, type-checked).
struct SweepFile {
  std::string scenario_path;  ///< relative to the sweep file's folder, joined to it
  std::string design = "full-factorial";
  int samples = 0;
  std::uint64_t seed = 1;
  std::optional<std::string> forces;
  bool alternatives = false, capture_sweep = false;
  int threads = 0;
  std::vector<SweepParameter> parameters;
};

/// Reads a sweep file's text; `path` names it in errors and locates the scenario (not read
/// here). Throws lotus::InputError naming the key, the value and what is valid (the fuzz target
/// fuzz/fuzz_sweep.cpp holds it to that on arbitrary bytes).
SweepFile parse_sweep_file(std::string_view text, const std::string& path);

struct SweepOptions {
  std::string file;
  std::string out_dir;                     ///< empty: results/<sweep file stem>
  std::optional<int> threads;              ///< overrides the file's
  bool json = false;                       ///< print a JSON summary on stdout
  bool progress = true;                    ///< progress on stderr (a terminal only: studies/progress/progress.hpp)
  bool json_progress = false;              ///< --json-progress: JSON progress lines on stderr instead
  bool resume = false;                     ///< continue the run whose store is in the output folder
  bool overwrite = false;                  ///< replace the previous run's files (studies/output/output_folder.hpp)
  std::optional<Shard> shard;              ///< --shard K/N: only those cases, into a shard store
  std::string program = "lotus";           ///< how the user called lotus (the printed resume command)
  CaseDistributor* distributor = nullptr;  ///< --mpi: cases over MPI ranks (null: this process)
};

/// Writes sweep.csv in `dir` from a complete set of stored rows (every case of the study once,
/// as sweep_command and `lotus merge` have them) and the store's description. Returns the
/// number of failed cases.
std::size_t write_sweep_outputs(const std::string& dir, const std::map<std::string, std::string>& meta,
                                const std::vector<StoredCase>& rows);
/// The same from a source of rows: `next` fills the next row in case order and returns false
/// after the last (`lotus merge` streams a study's rows through it without holding them; the
/// bytes are those of the overload above).
std::size_t write_sweep_outputs(const std::string& dir, const std::map<std::string, std::string>& meta,
                                const std::function<bool(StoredCase&)>& next);

/// Returns the exit code: 0 when every case completed, 1 when some failed (their rows say why).
int sweep_command(const SweepOptions& opt, std::ostream& out, std::ostream& err);

}  // namespace lotus::studies
