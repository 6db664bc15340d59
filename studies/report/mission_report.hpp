#pragma once
// Writers of a mission run's outputs (`lotus run FILE`): the JSON summary, the paper's Table 2
// (burns) and Table 3 (final RIC offset of the chase) beside the paper's values, the budget, the
// time history as CSV and the chaser's and target's ephemerides as CCSDS OEM 3.0 (studies/oem/).
// studies/report/README.md lists the files; studies/report/plot_mission.py draws the figures.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "studies/mission/mission_result.hpp"
#include "studies/mission/scenario.hpp"
#include "studies/oem/oem.hpp"

namespace lotus::studies {

class OutputFolder;
class Manifest;

/// The summary printed by `lotus run FILE --json` (and written as summary.json). Times are ISO
/// 8601 UTC, angles degrees, RIC offsets m and m/s. A non-finite number anywhere in `r` is a bug
/// upstream: throws std::logic_error naming the field (e.g. "phases[1].delta_v_m_s").
nlohmann::json mission_json(const MissionResult& r);

/// Writes summary.json, table2_delta_v.{md,csv}, table3_ric.{md,csv} (only when a phase of kind
/// "chase" has a final_relative), budget.md, capture_sweep.{md,csv} (when swept), history.csv,
/// chaser.oem and target.oem (mission_oem; the target's only when some history row has it) into the prepared
/// folder, each atomically (studies/output/output_folder.hpp), with a description for the
/// manifest. Throws std::logic_error as mission_json does, before writing anything, and
/// OutputError when a file cannot be written (the previous file of that name stays whole).
void write_mission_outputs(const Scenario& s, const MissionResult& r, OutputFolder& dir);

/// The run's manifest.json (studies/output/manifest.hpp): the scenario file's hash, the data
/// files of its force preset, scenario name, forces, status and every output; written last.
void write_mission_manifest(const Scenario& s, const MissionResult& r, OutputFolder& dir, Manifest& m);

/// Both of the above into out_dir, created if need be and locked, nothing removed: each file is
/// replaced atomically, so a failed write (a full disk) leaves the previous file whole. For tests
/// and library callers; `lotus run` applies the folder policy (refuse / --overwrite) before
/// flying (run_command.cpp).
void write_mission_outputs(const Scenario& s, const MissionResult& r, const std::string& out_dir);

/// The ephemeris of the chaser (target = false) or of the target (while it flies on its own) as a
/// CCSDS OEM 3.0 message (studies/oem/oem.hpp): GCRF, UTC, km and km/s, from the history rows.
/// The chaser's message has a new segment at every phase boundary and at every impulse (and at
/// the join of a capture): there two segments share the epoch, the first ending with the state
/// before the jump, the next starting with the state after it (the history holds both). The
/// target's has a segment per phase. Each segment's COMMENT names its phase (name, kind, method)
/// and the burns it starts after and ends before. No segments when there is no row for the body.
OemMessage mission_oem(const Scenario& s, const MissionResult& r, bool target, const std::string& creation_date);

/// The names `lotus run` may write (removed by --overwrite even without a manifest).
std::vector<std::string> run_output_names();

}  // namespace lotus::studies
