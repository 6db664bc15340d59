#pragma once
// Runs a mission scenario end to end: the phases in order (transfer, chase, capture, de-orbit,
// decay), each flown in the nonlinear propagator with the scenario's force preset, plus the
// transfer alternatives of the `compare` list flown from the same start.
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "studies/mission/mission_result.hpp"
#include "studies/mission/scenario.hpp"

namespace lotus::studies {

struct RunOptions {
  std::optional<std::string> forces;  ///< overrides the scenario's preset
  bool alternatives = true;           ///< fly the transfer phase's `compare` methods
  /// Progress lines (phase names and what they found); empty: silent.
  std::function<void(const std::string&)> log;
  /// `lotus run --resume` (studies/mission/mission_checkpoint.hpp): called when phase `index` has
  /// finished (with its alternatives), with the checkpoint of the run there (encode_checkpoint);
  /// returning false stops the run after it (run_mission throws MissionStopped). Not called for
  /// a phase that failed. Empty: none.
  std::function<bool(std::size_t index, const std::string& checkpoint)> phase_done;
  /// The checkpoints of phases 0 .. k-1 of an earlier run of the same scenario and options, in
  /// order: the run restores them and flies from phase k.
  std::vector<std::string> resume_from;
};

/// Thrown by run_mission when phase_done asked it to stop (SIGINT / SIGTERM in `lotus run`).
struct MissionStopped : std::runtime_error {
  std::size_t phases_done;
  explicit MissionStopped(std::size_t n) : std::runtime_error("the mission run was stopped"), phases_done(n) {}
};

/// A failing phase ends the sequence with its outcome in `status`; what was computed before it
/// is kept. Configuration errors (bad scenario values) are InputErrors.
MissionResult run_mission(const Scenario& scenario, const RunOptions& options = {});

}  // namespace lotus::studies
