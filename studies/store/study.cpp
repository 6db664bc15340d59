#include "studies/store/study.hpp"

#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <ostream>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "core/errors/input_error.hpp"
#include "studies/output/sha256.hpp"
#include "studies/progress/progress.hpp"

namespace lotus::studies {

namespace {
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int sig) { g_stop.store(sig, std::memory_order_relaxed); }

struct sigaction g_old_int {
}, g_old_term{};
int g_guards = 0;
}  // namespace

Shard parse_shard(const std::string& text, const std::string& where) {
  const std::size_t slash = text.find('/');
  auto integer = [](const std::string& s, long& v) {
    if (s.empty() || s.size() > 7) return false;
    for (char c : s)
      if (c < '0' || c > '9') return false;
    v = std::stol(s);
    return true;
  };
  long k = 0, n = 0;
  if (slash == std::string::npos || !integer(text.substr(0, slash), k) || !integer(text.substr(slash + 1), n) ||
      k < 1 || n < 1 || k > n || n > 1000000)
    throw InputError(where, "--shard", text, "K/N with integers 1 <= K <= N <= 1000000, e.g. 2/8");
  return {static_cast<int>(k), static_cast<int>(n)};
}

StopOnSignals::StopOnSignals() {
  if (g_guards++ > 0) return;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second Ctrl-C ends the process
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopOnSignals::~StopOnSignals() {
  if (--g_guards > 0) return;
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int stop_signal() { return g_stop.load(std::memory_order_relaxed); }
void request_stop(int signal_number) { g_stop.store(signal_number, std::memory_order_relaxed); }
void clear_stop() { g_stop.store(0, std::memory_order_relaxed); }

std::string signal_name(int s) {
  if (s == SIGINT) return "SIGINT";
  if (s == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(s);
}

std::map<std::string, std::string> store_meta(const StudyDescription& d) {
  std::map<std::string, std::string> m = d.fields;
  m["command"] = d.command;
  m["store_format"] = "1";
  m["cases"] = std::to_string(d.keys.size());
  m["shard"] = d.shard.text();
  std::string all;
  for (const std::string& k : d.keys) all += k + "\n";
  m["keys_sha256"] = sha256_hex(all);
  return m;
}

namespace {
std::string short_hash(const std::string& v) { return v.size() == 64 ? v.substr(0, 12) : v; }
}  // namespace

std::vector<std::string> differences(const std::map<std::string, std::string>& was,
                                     const std::map<std::string, std::string>& now) {
  std::vector<std::string> out;
  for (const auto& [k, v] : now) {
    const auto it = was.find(k);
    if (it == was.end())
      out.push_back(fmt::format("{} is new ({})", k, short_hash(v)));
    else if (it->second != v)
      out.push_back(fmt::format("{} changed ({} -> {})", k, short_hash(it->second), short_hash(v)));
  }
  for (const auto& [k, v] : was)
    if (!now.count(k)) out.push_back(fmt::format("{} is gone (was {})", k, short_hash(v)));
  return out;
}

ResultsStore open_study_store(const std::string& dir, const StudyDescription& d, bool resume) {
  namespace fs = std::filesystem;
  const std::string path = (fs::path(dir) / kStoreFile).string();
  const bool existed = fs::exists(path);
  if (resume && !existed)
    throw InputError(path, "--resume", dir,
                     "an output folder of an earlier run of this study (it has no " + std::string(kStoreFile) +
                         "); run without --resume to start");
  ResultsStore store(path);
  const std::map<std::string, std::string> now = store_meta(d);
  if (!resume) {
    if (store.count() > 0)
      throw InputError(path, "output folder", dir,
                       "a folder without an earlier run's results store: pass --resume to continue that run or "
                       "--overwrite to start again");
    store.set_meta(now);
    return store;
  }
  const std::map<std::string, std::string> was = store.meta();
  std::vector<std::string> diff = differences(was, now);
  // Which stored cases no longer have their key (the input, version or data changed for them).
  std::size_t changed = 0;
  std::string first;
  for (const StoredCase& c : store.all())
    if (c.index >= d.keys.size() || d.keys[c.index] != c.key) {
      if (changed++ == 0) first = std::to_string(c.index);
    }
  if (changed > 0)
    diff.push_back(fmt::format("{} stored case{} now {} another key (first: case {})", changed, changed == 1 ? "" : "s",
                               changed == 1 ? "has" : "have", first));
  if (!diff.empty()) {
    std::string what;
    for (const std::string& s : diff) what += (what.empty() ? "" : "; ") + s;
    throw InputError(path, "--resume", what,
                     "the same study as the stored run (same " + d.command +
                         " file and scenario values, lotus version, data files and --shard); run it again without "
                         "--resume (--overwrite) to recompute, or restore the inputs");
  }
  return store;
}

int run_study(const StudyDescription& d, const RunStudyOptions& o, const BlockFn& compute, const FinishFn& finish,
              std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  CaseDistributor* dist = o.distributor;
  const bool root = !dist || dist->is_root();
  clear_stop();
  StopOnSignals guard;
  std::optional<ResultsStore> store;
  std::vector<std::size_t> pending;
  std::size_t stored_before = 0, in_shard = 0;
  if (root) {
    try {
      fs::create_directories(o.dir);
      store.emplace(open_study_store(o.dir, d, o.resume));
      std::vector<bool> have(d.keys.size(), false);
      for (const StoredCase& c : store->all()) have[c.index] = true;
      std::vector<std::size_t> order = o.order;
      if (order.empty())
        for (std::size_t i = 0; i < d.keys.size(); ++i) order.push_back(i);
      for (std::size_t i : order) {
        if (!d.shard.holds(i)) continue;
        ++in_shard;
        if (have[i])
          ++stored_before;
        else
          pending.push_back(i);
      }
    } catch (...) {
      if (dist) dist->broadcast(2);  // the other ranks end too
      throw;
    }
  }
  if (dist && dist->broadcast(0) != 0) return 2;

  std::mutex mtx;
  // Progress (studies/progress/progress.hpp): on a terminal one updating line, --json-progress
  // JSON lines, else nothing. The stored cases of a resumed run count as done, not in the rate.
  Progress progress(err, progress_mode(!o.progress, o.json_progress));
  if (root) {
    std::size_t failed_before = 0;
    for (const StoredCase& c : store->all())
      failed_before += d.shard.holds(c.index) && c.payload.compare(0, 2, "1\n") != 0;
    progress.start(o.label, in_shard, stored_before, failed_before);
  }
  auto done = [&](const std::vector<std::size_t>& block, const std::vector<std::string>& payloads) {
    std::vector<StoredCase> rows;
    rows.reserve(block.size());
    std::size_t failed = 0;
    for (std::size_t i = 0; i < block.size(); ++i) {
      rows.push_back({d.keys[block[i]], block[i], payloads[i]});
      failed += payloads[i].compare(0, 2, "1\n") != 0;
    }
    std::lock_guard<std::mutex> lock(mtx);
    store->put(rows);  // one transaction: kill -9 after this line keeps the block
    progress.add(block.size(), failed);
  };
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(std::max(1, o.threads)));
  if (dist) {
    dist->run(pending, o.block_cases, compute, done);
  } else {
    if (o.block_cases <= 1) {
      tbb::parallel_for(std::size_t(0), pending.size(), [&](std::size_t j) {
        if (stop_signal()) return;  // the cases already in flight finish; the rest wait for --resume
        const std::vector<std::size_t> one{pending[j]};
        done(one, compute(one));
      });
    } else {
      for (std::size_t b = 0; b < pending.size() && !stop_signal(); b += o.block_cases) {
        const std::vector<std::size_t> block(
            pending.begin() + static_cast<std::ptrdiff_t>(b),
            pending.begin() + static_cast<std::ptrdiff_t>(std::min(pending.size(), b + o.block_cases)));
        done(block, compute(block));
      }
    }
  }
  int code = 0;
  progress.finish();
  if (root) {
    const int sig = stop_signal();
    const std::vector<StoredCase> rows = [&] {
      std::vector<StoredCase> all = store->all(), mine;
      for (StoredCase& c : all)
        if (d.shard.holds(c.index)) mine.push_back(std::move(c));
      return mine;
    }();
    if (sig != 0 && rows.size() < in_shard) {
      store.reset();  // closed: the WAL is folded in by the next opener
      err << fmt::format(
          "lotus {}: stopped by {}: the cases in flight finished; {} of {} cases are stored in {}\n"
          "resume with: {}\n",
          o.label, signal_name(sig), rows.size(), in_shard, (fs::path(o.dir) / kStoreFile).string(), o.resume_command);
      code = 128 + sig;
    } else {
      if (rows.size() != in_shard)
        throw std::runtime_error(
            fmt::format("results store {}: {} of {} cases after the run", store->path(), rows.size(), in_shard));
      store->checkpoint();
      code = finish(store->meta(), rows, out);
    }
  }
  return dist ? dist->broadcast(code) : code;
}

std::string shell_command(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) {
    if (!out.empty()) out += ' ';
    const bool plain = !w.empty() && w.find_first_not_of(
                                         "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
                                         "-_./=:+,@%") == std::string::npos;
    if (plain) {
      out += w;
    } else {
      out += '\'';
      for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
      out += '\'';
    }
  }
  return out;
}

}  // namespace lotus::studies
