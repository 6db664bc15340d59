#pragma once
// The progress display of the long commands (sweep, batch, pareto, run): cases done of the total,
// the rate, the estimated time left and the failures so far, on stderr. Three modes:
//   automatic (the default): on a terminal, one line rewritten in place ("\r", then the line and an
//     erase-to-end-of-line), a newline at the end; nothing at all when stderr is not a terminal
//     (a pipe, a file, a batch system's log) or when the stream is not std::cerr (the Python
//     module's log callback, a test's string stream), so that logs stay clean.
//   json (`--json-progress`): one JSON object per line on the stream, for programs:
//     {"phase":"sweep","done":12,"total":64,"failed":1,"rate_per_s":3.2,"eta_s":16.3}
//     rate_per_s is cases per second since the phase began (0 before the first case), eta_s the
//     cases left over that rate (null while the rate is 0). At most one line per 0.25 s of a phase
//     (4 per second) plus the phase's last line (done == total), which is always written.
//   off (`--quiet`): nothing.
// Thread-safe: the batch engine's workers and TBB tasks call add() at once; one mutex orders the
// counts and the lines, so the printed counts never go down within a phase.
#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <mutex>
#include <string>

namespace lotus::studies {

enum class ProgressMode { automatic, json, off };

/// The mode of a command's flags: --quiet wins, then --json-progress, else automatic.
inline ProgressMode progress_mode(bool quiet, bool json_progress) {
  return quiet ? ProgressMode::off : json_progress ? ProgressMode::json : ProgressMode::automatic;
}

class Progress {
 public:
  /// `err`: where the lines go (automatic mode writes only when it is std::cerr on a terminal).
  Progress(std::ostream& err, ProgressMode mode);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Starts a phase ("sweep", "dag generations", "phases", ...) of `total` cases, `done_before`
  /// of which (and `failed_before` failed) were finished by an earlier run (--resume): they count
  /// as done but not in the rate. Ends the previous phase's terminal line.
  void start(const std::string& phase, std::size_t total, std::size_t done_before = 0, std::size_t failed_before = 0);
  /// `done` more cases finished, `failed` of them failed. A line when due (see above).
  void add(std::size_t done, std::size_t failed = 0);
  /// Ends the phase: its last line (json) or the newline after the terminal line.
  void finish();

  /// True when this reporter writes anything.
  bool active() const { return active_; }

 private:
  void emit_locked(bool last);
  std::ostream& err_;
  ProgressMode mode_;
  bool active_ = false;
  bool tty_line_open_ = false;
  std::mutex m_;
  std::string phase_;
  std::size_t total_ = 0, done_ = 0, failed_ = 0, done_before_ = 0;
  bool finished_ = true;
  std::chrono::steady_clock::time_point t0_{}, last_{};
  bool printed_ = false;
};

}  // namespace lotus::studies
