#include "studies/store/merge_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <queue>
#include <system_error>
#include <tuple>
#include <utility>

#include "core/errors/input_error.hpp"
#include "studies/batch/batch_command.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/output/sha256.hpp"
#include "studies/store/results_store.hpp"
#include "studies/store/study.hpp"
#include "studies/sweep/sweep_command.hpp"

namespace lotus::studies {

namespace {
namespace fs = std::filesystem;
constexpr const char* kWhere = "lotus merge";
/// Rows per transaction of the merged store (one commit per chunk, the chunk is all a merge holds).
constexpr std::size_t kChunkRows = 2048;

struct ShardStore {
  std::string dir;
  Shard shard;
  ResultsStore store;
};

/// Every key once over all shards, every case in its own shard: the shards' rows streamed in key
/// order (each store's primary-key index, no sort) and merged over a heap of one row per shard,
/// so that a key held twice comes out twice in a row. Memory: one row per shard.
void check_keys(const std::vector<ShardStore>& shards) {
  using Cursor = ResultsStore::Cursor;
  std::vector<Cursor> cursors;
  std::vector<StoredCase> head(shards.size());
  using Item = std::pair<std::string, std::size_t>;  // (key, shard), smallest key first
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  for (std::size_t s = 0; s < shards.size(); ++s) {
    cursors.push_back(shards[s].store.cursor(ResultsStore::Order::key, false));
    if (cursors[s].next(head[s])) heap.emplace(head[s].key, s);
  }
  std::optional<Item> last;
  while (!heap.empty()) {
    Item top = heap.top();
    heap.pop();
    const std::size_t s = top.second;
    const ShardStore& sh = shards[s];
    if (last && last->first == top.first)
      throw InputError(kWhere, sh.dir, fmt::format("case {} (key {})", head[s].index, top.first.substr(0, 12)),
                       "each case key in one shard only (it is in " + shards[last->second].dir + " too)");
    if (!sh.shard.holds(head[s].index))
      throw InputError(kWhere, sh.dir, fmt::format("case {}", head[s].index),
                       "the cases of shard " + sh.shard.text() + " only");
    last = std::move(top);
    if (cursors[s].next(head[s])) heap.emplace(head[s].key, s);
  }
}

/// Reads the study's rows in case order from the shards (case i is in shard i mod N + 1: no heap
/// needed), one row at a time, checking that every index 0 ... n-1 comes once.
class RowsInOrder {
 public:
  RowsInOrder(const std::vector<ShardStore>& shards, int n_shards, bool with_payload) {
    by_k_.resize(static_cast<std::size_t>(n_shards));
    for (const ShardStore& s : shards)
      by_k_[static_cast<std::size_t>(s.shard.k - 1)].emplace(s.store.cursor(ResultsStore::Order::index, with_payload));
  }
  /// The next case (index `i_`) into `c`; false after n cases.
  bool next(StoredCase& c, std::size_t n_cases) {
    if (i_ == n_cases) return false;
    auto& cur = by_k_[i_ % by_k_.size()];
    if (!cur || !cur->next(c) || c.index != i_)
      throw InputError(kWhere, "SHARD_DIR...", fmt::format("case {}", i_), "every case index once");
    ++i_;
    return true;
  }

 private:
  std::vector<std::optional<ResultsStore::Cursor>> by_k_;
  std::size_t i_ = 0;
};
}  // namespace

int merge_command(const MergeOptions& opt, std::ostream& out, std::ostream& err) {
  (void)err;
  if (opt.shard_dirs.empty()) throw InputError(kWhere, "SHARD_DIR", "none", "one or more shard output folders");
  std::map<std::string, std::string> study;  // the first shard's description, without its shard
  std::string first_dir;
  int n_shards = 0;
  std::map<int, std::string> shard_dir_of;  // K -> folder
  std::vector<ShardStore> shards;
  std::size_t stored = 0;
  for (const std::string& dir : opt.shard_dirs) {
    const std::string path = (fs::path(dir) / kStoreFile).string();
    if (!fs::exists(path))
      throw InputError(kWhere, "SHARD_DIR", dir, std::string("a shard's output folder (it has no ") + kStoreFile + ")");
    ResultsStore s(path);
    std::map<std::string, std::string> m = s.meta();
    const Shard sh = parse_shard(m["shard"], path);
    m.erase("shard");
    if (study.empty()) {
      study = m;
      first_dir = dir;
      n_shards = sh.n;
    } else {
      for (const auto& [k, v] : m)
        if (study[k] != v)
          throw InputError(kWhere, dir, k + " = " + v.substr(0, 64),
                           "the same study as " + first_dir + " (" + k + " = " + study[k].substr(0, 64) + ")");
      if (m.size() != study.size()) throw InputError(kWhere, dir, "its description", "the same study as " + first_dir);
      if (sh.n != n_shards)
        throw InputError(kWhere, dir, "shard " + sh.text(),
                         fmt::format("a shard of the same split as {} (N = {})", first_dir, n_shards));
    }
    if (!shard_dir_of.emplace(sh.k, dir).second)
      throw InputError(kWhere, dir, "shard " + sh.text(),
                       "a shard given once (" + shard_dir_of[sh.k] + " is shard " + sh.text() + " too)");
    stored += s.count();
    shards.push_back({dir, sh, std::move(s)});
  }
  // Nothing below holds more than a chunk of rows: the checks stream the shards' keys (key order,
  // then case order), the outputs stream the rows (studies/store/README.md, "Shards and merge").
  check_keys(shards);
  const std::size_t n_cases = std::stoul(study["cases"]);
  if (stored != n_cases) {
    std::string missing;
    for (int k = 1; k <= n_shards; ++k)
      if (!shard_dir_of.count(k))
        missing += (missing.empty() ? "" : ", ") + std::to_string(k) + "/" + std::to_string(n_shards);
    throw InputError(
        kWhere, "SHARD_DIR...", fmt::format("{} of {} cases", stored, n_cases),
        "every case of the study" + (missing.empty() ? std::string(" (a shard is unfinished: resume it with --resume)")
                                                     : " (missing shards: " + missing + ")"));
  }
  {
    RowsInOrder keys(shards, n_shards, false);
    Sha256 all;
    StoredCase c;
    while (keys.next(c, n_cases)) {
      all.update(c.key);
      all.update("\n");
    }
    if (all.hex() != study["keys_sha256"])
      throw InputError(kWhere, "SHARD_DIR...", "the cases' keys",
                       "the keys of the study the shards describe (keys_sha256)");
  }
  const std::string command = study["command"];
  if (command != "sweep" && command != "batch")
    throw InputError(kWhere, first_dir, "command " + command, "shards of lotus sweep or lotus batch");

  // OUT locked while it is written (studies/output/output_folder.hpp). Its other entries are kept
  // (mode resume): `lotus sweep --slurm` puts the scripts and the shards in OUT/slurm; a folder
  // that holds a run already is refused by the store check below.
  OutputFolder folder(opt.out_dir, FolderMode::resume, "merge");
  Manifest manifest("merge");
  for (const std::string& dir : opt.shard_dirs) manifest.add_input("shard", (fs::path(dir) / kStoreFile).string());
  std::map<std::string, std::string> meta = study;
  meta["shard"] = Shard{}.text();
  const std::string merged_path = (fs::path(opt.out_dir) / kStoreFile).string();
  std::size_t failed = 0;
  int code = 0;
  std::optional<ResultsStore> merged(std::in_place, merged_path);
  if (merged->count() > 0)
    throw InputError(kWhere, "OUT", opt.out_dir, "a folder without a results store (this one holds a run already)");
  try {
    merged->set_meta(meta);
    // The rows in case order from the shards into the merged store, a chunk per transaction; a
    // sweep's sweep.csv is written from the same stream (the bytes of a one-process run: the same
    // writer, the same rows in the same order).
    RowsInOrder rows(shards, n_shards, true);
    std::vector<StoredCase> chunk;
    auto next = [&](StoredCase& c) {
      if (!rows.next(c, n_cases)) return false;
      chunk.push_back(c);
      if (chunk.size() == kChunkRows) {
        merged->put(chunk);
        chunk.clear();
      }
      return true;
    };
    if (command == "sweep") {
      failed = write_sweep_outputs(opt.out_dir, meta, next);
      code = failed > 0 ? 1 : 0;
    } else {
      StoredCase c;
      while (next(c)) {
      }
    }
    merged->put(chunk);
    merged->checkpoint();
    if (command == "batch") {
      // A batch's outputs relate cases to their reference case (RIC columns) and list every error
      // and samples file: written from the rows in memory, as a one-process batch does.
      const std::vector<StoredCase> all = merged->all();
      code = write_batch_outputs(opt.out_dir, meta, all);
      for (const StoredCase& r : all) failed += r.payload.compare(0, 2, "1\n") != 0;
    }
  } catch (...) {
    // No half-merged store left behind (it was empty or absent before): a corrected merge into
    // OUT must not be refused as "holds a run already".
    merged.reset();
    std::error_code ec;
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(merged_path + suffix, ec);
    throw;
  }
  merged.reset();
  folder.record(kStoreFile, "the whole study's results store");
  for (const auto& e : fs::recursive_directory_iterator(opt.out_dir)) {
    const std::string rel = fs::relative(e.path(), opt.out_dir).string();
    const bool ours =
        rel == "sweep.csv" || rel == "cases.csv" || rel == "summary.json" || rel.rfind("samples/", 0) == 0;
    if (e.is_regular_file() && ours) folder.record(rel);
  }
  manifest.details() = {{"command", command}, {"shards", n_shards}, {"cases", n_cases}, {"failed", failed}};
  manifest.write(folder);  // last
  if (opt.json)
    out << nlohmann::json{{"merge", opt.out_dir},
                          {"command", command},
                          {"shards", n_shards},
                          {"cases", n_cases},
                          {"failed", failed}}
               .dump(2)
        << "\n";
  else
    out << fmt::format("lotus merge: {} shards of a {} study, {} cases, {} failed; outputs in {}\n", n_shards, command,
                       n_cases, failed, opt.out_dir);
  return code;
}

}  // namespace lotus::studies
