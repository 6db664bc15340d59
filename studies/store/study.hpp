#pragma once
// What every resumable, shardable study command shares (studies/store/README.md):
//   - the shard of a study (`--shard K/N`: the cases i with i mod N == K - 1),
//   - the stop request of SIGINT / SIGTERM (the case or block in flight finishes, the store is
//     flushed, the command exits with 128 + the signal's number and prints how to resume),
//   - opening a study's results store: a new run starts an empty store; `--resume` reopens it and
//     refuses (lotus::InputError naming what changed) when the study's description (command,
//     canonical input, lotus version, data-file hashes, case count, shard) or a stored case's key
//     differs from what the files give now. Changed studies are refused, never partly recomputed:
//     a resumed run's outputs are then byte-identical to an uninterrupted run's.
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "studies/store/distributor.hpp"
#include "studies/store/results_store.hpp"

namespace lotus::studies {

/// `--shard K/N` (1 <= K <= N): the cases i with i mod N == K - 1. Round-robin rather than
/// contiguous blocks: neighbouring cases of a design often cost alike (a factorial's last
/// parameter varies fastest), so every shard gets a fair share of the slow ones.
struct Shard {
  int k = 1, n = 1;
  bool holds(std::size_t i) const { return static_cast<int>(i % static_cast<std::size_t>(n)) == k - 1; }
  bool whole() const { return n == 1; }
  std::string text() const { return std::to_string(k) + "/" + std::to_string(n); }
};

/// Parses "K/N" (integers, 1 <= K <= N <= 1,000,000). `where` names the option in errors.
Shard parse_shard(const std::string& text, const std::string& where);

/// The name of the results store in an output folder.
inline constexpr const char* kStoreFile = "results.sqlite";

/// Installs handlers of SIGINT and SIGTERM that only set the stop request (async-signal-safe);
/// the previous handlers come back when the guard is destroyed. A second signal of the same kind
/// has the default action (SA_RESETHAND): a user who presses Ctrl-C twice gets the process ended.
class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
};
/// 0, or the number of the signal that asked the running study to stop.
int stop_signal();
/// Asks the running study to stop as a signal would (tests, MPI ranks told by rank 0).
void request_stop(int signal_number);
/// Clears the stop request (a new study in the same process).
void clear_stop();
/// "SIGINT", "SIGTERM", ...
std::string signal_name(int signal_number);

/// A study as its command describes it before any case runs.
struct StudyDescription {
  std::string command;                        ///< "sweep", "batch"
  std::map<std::string, std::string> fields;  ///< input hash, version, data hashes, ... (compared on resume)
  std::vector<std::string> keys;              ///< every case's key, by index (the whole study)
  Shard shard;
};

/// The store's study description: `fields` plus command, case count, shard and a hash of the
/// list of keys (what `lotus merge` compares between shards).
std::map<std::string, std::string> store_meta(const StudyDescription& d);

/// The differences between a stored description and today's, one phrase each ("version changed
/// (0.1.0 -> 0.2.0)", "data.x is new (...)", "y is gone (was ...)"); 64-digit hashes shortened.
std::vector<std::string> differences(const std::map<std::string, std::string>& was,
                                     const std::map<std::string, std::string>& now);

/// Opens `dir`/results.sqlite. Without `resume` the store must not hold cases (an error naming
/// the folder and the options otherwise). With `resume` an existing store must describe the
/// same study, and every stored case must carry the key its index has now; an InputError says
/// what changed. Returns the store with the description written.
ResultsStore open_study_store(const std::string& dir, const StudyDescription& d, bool resume);

/// How run_study runs a study's pending cases.
struct RunStudyOptions {
  std::string dir;  ///< output folder (holds the store)
  bool resume = false;
  bool progress = true;                    ///< the progress display (studies/progress/progress.hpp); false: none
  bool json_progress = false;              ///< JSON progress lines instead (--json-progress)
  CaseDistributor* distributor = nullptr;  ///< null: this process
  int threads = 1;                         ///< threads of this process (each rank's under MPI)
  /// Cases per compute call in this process: 1 runs cases in parallel, one commit each (sweep);
  /// more runs blocks one after another, each using every thread (batch: a block is one
  /// batch-engine call), one commit per block.
  std::size_t block_cases = 1;
  /// The order in which pending cases run (every index once; empty: index order). Batch: by
  /// group, so that a block is one batch-engine call.
  std::vector<std::size_t> order;
  std::string resume_command;  ///< printed when a signal stops the run
  std::string label;           ///< "sweep", "batch" (messages)
};

/// Called on the root once every case of the study (or shard) is stored: writes the outputs,
/// prints the command's summary on `msg`, returns the exit code (0: every case completed).
using FinishFn = std::function<int(const std::map<std::string, std::string>& meta, const std::vector<StoredCase>& rows,
                                   std::ostream& msg)>;

/// Opens the study's store (open_study_store), runs the shard's cases the store does not hold
/// (compute, in this process or over the distributor's ranks), commits each finished case or
/// block, and calls `finish` with every stored case. Returns finish's exit code, or 128 + the
/// signal's number when SIGINT or
/// SIGTERM stopped it (the cases in flight finished and were stored; `err` then gets the
/// resume command). Every rank of a distributor calls it and gets the same code.
int run_study(const StudyDescription& d, const RunStudyOptions& o, const BlockFn& compute, const FinishFn& finish,
              std::ostream& out, std::ostream& err);

/// A command line, each word quoted for a POSIX shell where it needs it.
std::string shell_command(const std::vector<std::string>& words);

}  // namespace lotus::studies
