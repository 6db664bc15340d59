#pragma once
// The results store of a study whose work is a sequence of steps that each depend on the ones
// before (lotus pareto: NSGA-II generations and epsilon-search rounds; lotus run: the mission's
// phases), as opposed to the independent cases of a sweep or a batch (study.hpp).
//
// Each finished step is one record, appended in one transaction in the order the steps finish:
// index 0, 1, 2, ..., a label naming the step ("dag generation 3", "phase 2 chase") and the
// payload the command needs to continue without recomputing the step. A record's key is
// SHA-256 of the study's description hash, its index and its label, so a record is taken once.
//
// Resume by replay: a resumed run starts from the beginning and, step by step, takes the stored
// record instead of computing the step (replay() returns it while the store has one). The steps
// that are cheap and deterministic (NSGA-II's selection and variation from its seeded RNG,
// COBYLA's iterations, a phase's set-up) run again and reach the same state bit for bit, so no
// RNG or optimiser state has to be serialised, and the run goes on from the first step the store
// does not hold; the final outputs are written by the same code as in an uninterrupted run. A
// stored record whose label is not the one the replay asks for means that the run diverged from
// the stored one (a different build that the description did not catch): an error, never a mix.
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "studies/store/results_store.hpp"

namespace lotus::studies {

/// Thrown after a step is stored when SIGINT or SIGTERM asked the study to stop (study.hpp
/// stop_signal): the command catches it, prints how to resume and exits with 128 + the signal.
struct StudyStopped : std::runtime_error {
  int signal_number;
  explicit StudyStopped(int sig) : std::runtime_error("stopped by a signal"), signal_number(sig) {}
};

/// Opens `dir`/results.sqlite for a journal study: without `resume` the store must hold no record
/// (an error naming the folder and the options otherwise); with `resume` it must exist and its
/// description must equal `meta` (lotus::InputError naming what changed: input, version, git,
/// data files, settings). `command` names the study in messages ("pareto", "run").
ResultsStore open_journal_store(const std::string& dir, const std::map<std::string, std::string>& meta, bool resume,
                                const std::string& command);

class Journal {
 public:
  /// Takes the opened store; records already in it are replayed in order.
  explicit Journal(ResultsStore store);

  /// The payload of the next stored record, which must carry `label` (std::runtime_error naming
  /// both otherwise); nullopt once every stored record has been replayed.
  std::optional<std::string> replay(const std::string& label);
  /// Appends the next record (one transaction; kill -9 after this returns keeps it).
  void append(const std::string& label, const std::string& payload);

  std::size_t stored() const { return rows_.size(); }  ///< records in the store when it was opened
  std::size_t position() const { return next_; }       ///< records replayed or appended so far
  bool replaying() const { return next_ < rows_.size(); }
  ResultsStore& store() { return store_; }

 private:
  ResultsStore store_;
  std::vector<StoredCase> rows_;
  std::size_t next_ = 0;
  std::string study_;
};

/// Binary payloads: doubles as their 8 bytes (bit-exact, NaN included), sizes as 8 bytes, strings
/// length-prefixed. Read back on the machine that wrote them (the store is a run's state, not an
/// exchange format).
class ByteWriter {
 public:
  void f64(double v) { raw(&v, 8); }
  void u64(std::uint64_t v) { raw(&v, 8); }
  void str(std::string_view s) {
    u64(s.size());
    out_.append(s);
  }
  const std::string& bytes() const { return out_; }

 private:
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}
  double f64() {
    double v = 0.0;
    raw(&v, 8);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    raw(&v, 8);
    return v;
  }
  std::string str() {
    const std::uint64_t n = u64();
    if (n > in_.size() - pos_) throw std::runtime_error("results store: a truncated record");
    std::string s(in_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  bool done() const { return pos_ == in_.size(); }

 private:
  void raw(void* p, std::size_t n) {
    if (n > in_.size() - pos_) throw std::runtime_error("results store: a truncated record");
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }
  std::string_view in_;
  std::size_t pos_ = 0;
};

}  // namespace lotus::studies
