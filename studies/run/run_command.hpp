#pragma once
// `lotus run FILE`: load a scenario, fly it, write its results folder, optionally print the JSON
// summary. Returns the process exit code (0: the sequence completed, whether or not it is
// feasible; 1: a phase failed).
#include <optional>
#include <ostream>
#include <string>

namespace lotus::studies {

struct RunCommandOptions {
  std::string file;
  std::string out_dir;                ///< empty: results/<scenario name>
  std::optional<std::string> forces;  ///< override the scenario's preset
  bool json = false;                  ///< print the JSON summary on stdout (progress goes to stderr)
  bool alternatives = true;           ///< fly the `compare` methods too
  bool quiet = false;
  /// --json-progress: JSON progress lines on stderr (studies/progress/progress.hpp), no log lines
  bool json_progress = false;
  std::string program = "lotus";  ///< how the user called lotus (the printed resume command)
  /// Draw the figures into the results folder with studies/report/plot_mission.py (the plot step,
  /// studies/report/plot_step.hpp); a missing interpreter or matplotlib is reported, not fatal.
  bool plots = true;
  /// The output-folder policy (studies/output/output_folder.hpp): an existing non-empty folder is
  /// refused unless `overwrite` (the previous run's files are removed first) or `resume`:
  /// continue the killed or interrupted run whose results store (results.sqlite, one record per
  /// finished phase: studies/mission/mission_checkpoint.hpp) is in the folder, at its next phase.
  bool overwrite = false;
  bool resume = false;
};

int run_command(const RunCommandOptions& opt, std::ostream& out, std::ostream& err);

}  // namespace lotus::studies
