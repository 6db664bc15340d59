#include "studies/store/journal.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "core/errors/input_error.hpp"
#include "studies/output/sha256.hpp"
#include "studies/store/study.hpp"

namespace lotus::studies {

ResultsStore open_journal_store(const std::string& dir, const std::map<std::string, std::string>& meta, bool resume,
                                const std::string& command) {
  namespace fs = std::filesystem;
  const std::string path = (fs::path(dir) / kStoreFile).string();
  if (resume && !fs::exists(path))
    throw InputError(path, "--resume", dir,
                     "an output folder of an earlier run of this " + command + " (it has no " +
                         std::string(kStoreFile) + "); run without --resume to start");
  fs::create_directories(dir);
  ResultsStore store(path);
  if (!resume) {
    if (store.count() > 0)
      throw InputError(path, "output folder", dir,
                       "a folder without an earlier run's results store: pass --resume to continue that run or "
                       "--overwrite to start again");
    store.set_meta(meta);
    return store;
  }
  const std::vector<std::string> diff = differences(store.meta(), meta);
  if (!diff.empty()) {
    std::string what;
    for (const std::string& s : diff) what += (what.empty() ? "" : "; ") + s;
    throw InputError(path, "--resume", what,
                     "the same " + command +
                         " as the stored run (same scenario, options, lotus version and build, data files); run it "
                         "again without --resume (--overwrite) to recompute, or restore the inputs");
  }
  return store;
}

Journal::Journal(ResultsStore store) : store_(std::move(store)), rows_(store_.all()) {
  const auto m = store_.meta();
  std::string all;
  for (const auto& [k, v] : m) all += k + "=" + v + "\n";
  study_ = sha256_hex(all);
  for (std::size_t i = 0; i < rows_.size(); ++i)
    if (rows_[i].index != i)
      throw std::runtime_error(
          fmt::format("results store {}: record {} is missing (found {} first)", store_.path(), i, rows_[i].index));
}

std::optional<std::string> Journal::replay(const std::string& label) {
  if (next_ >= rows_.size()) return std::nullopt;
  const StoredCase& r = rows_[next_];
  const std::size_t nl = r.payload.find('\n');
  const std::string stored_label = r.payload.substr(0, nl);
  if (nl == std::string::npos || stored_label != label)
    throw std::runtime_error(fmt::format(
        "results store {}: record {} is '{}' but this run's step {} is '{}' (the run diverged from the stored one; "
        "start again with --overwrite)",
        store_.path(), next_, stored_label, next_, label));
  ++next_;
  return r.payload.substr(nl + 1);
}

void Journal::append(const std::string& label, const std::string& payload) {
  if (next_ < rows_.size()) throw std::logic_error("Journal::append before every stored record was replayed");
  const std::string key = sha256_hex(fmt::format("{}\n{}\n{}", study_, next_, label));
  StoredCase c{key, next_, label + "\n" + payload};
  store_.put({c});
  ++next_;
}

}  // namespace lotus::studies
