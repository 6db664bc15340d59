// `lotus merge` streamed (studies/store/merge_command.hpp): shards of a sweep merged give the
// bytes the sweep.csv format defines (the header line, then each row's CSV text in case order)
// and the merged store holds every row once; a key in two shards or a case outside its shard is
// refused naming it; a merge that fails while writing leaves no merged store behind, so that the
// same merge, repeated, is not refused. The shards here are written directly through the store's
// API (16 shards of 1,000 cases, rows stored out of order), so nothing is flown: the merge alone
// is under test. Exact comparisons (bytes): no tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors/input_error.hpp"
#include "studies/output/atomic_write.hpp"
#include "studies/output/sha256.hpp"
#include "studies/store/merge_command.hpp"
#include "studies/store/results_store.hpp"
#include "studies/store/study.hpp"

using namespace lotus;
using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(LOTUS_BINARY_DIR) / "test_merge" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A synthetic sweep study of n cases: case i's key is SHA-256 of "case i"; every 7th case failed
/// ("0\n" payload prefix); rows of 20 to ~3,000 bytes, so that sweep.csv (~1.5 MB) crosses the
/// streaming writer's 1 MiB buffer.
struct Study {
  StudyDescription d;
  std::vector<StoredCase> rows;
  std::string expected_csv;
};
Study make_study(std::size_t n) {
  Study s;
  s.d.command = "sweep";
  s.d.fields["sweep.header"] = "case,x,status";
  s.d.fields["version"] = "test";
  s.expected_csv = "case,x,status\n";
  for (std::size_t i = 0; i < n; ++i) {
    s.d.keys.push_back(sha256_hex("case " + std::to_string(i)));
    const std::string row = std::to_string(i) + "," + std::string(20 + (i * 7919) % 2980, 'a' + char(i % 26)) +
                            (i % 7 == 0 ? ",failed" : ",completed");
    s.rows.push_back({s.d.keys[i], i, std::string(i % 7 == 0 ? "0\n" : "1\n") + row});
    s.expected_csv += row + "\n";
  }
  return s;
}
/// Shard K/N of the study into `dir`, its rows stored in a shuffled order in several transactions.
void write_shard(const Study& s, const fs::path& dir, int k, int n, const std::vector<StoredCase>& extra = {}) {
  StudyDescription d = s.d;
  d.shard = Shard{k, n};
  ResultsStore st((dir / kStoreFile).string());
  st.set_meta(store_meta(d));
  std::vector<StoredCase> mine;
  for (const StoredCase& c : s.rows)
    if (d.shard.holds(c.index)) mine.push_back(c);
  std::mt19937_64 g(static_cast<std::uint64_t>(k));
  std::shuffle(mine.begin(), mine.end(), g);
  for (std::size_t a = 0; a < mine.size(); a += 17)
    st.put(std::vector<StoredCase>(mine.begin() + long(a), mine.begin() + long(std::min(a + 17, mine.size()))));
  st.put(extra);
  st.checkpoint();
}
}  // namespace

TEST(Merge, SixteenShardsGiveTheSweepCsvBytesAndEveryRowOnce) {
  const Study s = make_study(1000);
  std::vector<std::string> dirs;
  for (int k = 1; k <= 16; ++k) {
    const fs::path dir = fresh_dir("shard" + std::to_string(k));
    write_shard(s, dir, k, 16);
    dirs.push_back(dir.string());
  }
  std::reverse(dirs.begin(), dirs.end());  // any order on the command line
  const fs::path out = fresh_dir("merged");
  std::ostringstream msg, err;
  // 143 of the 1,000 cases failed (i = 0, 7, ..., 994): exit 1, as the one-process sweep.
  EXPECT_EQ(merge_command(MergeOptions{out.string(), dirs}, msg, err), 1);
  const std::string csv = read(out / "sweep.csv");
  std::printf("merged 16 shards: %zu bytes of sweep.csv, %s", csv.size(), msg.str().c_str());
  EXPECT_EQ(csv.size(), s.expected_csv.size());
  EXPECT_TRUE(csv == s.expected_csv);
  EXPECT_NE(msg.str().find("1000 cases, 143 failed"), std::string::npos) << msg.str();
  const std::vector<StoredCase> merged = ResultsStore((out / kStoreFile).string()).all();
  ASSERT_EQ(merged.size(), s.rows.size());
  for (std::size_t i = 0; i < merged.size(); ++i) {
    EXPECT_EQ(merged[i].index, i);
    EXPECT_EQ(merged[i].key, s.rows[i].key);
    EXPECT_TRUE(merged[i].payload == s.rows[i].payload) << "case " << i;
  }
}

TEST(Merge, AKeyInTwoShardsOrACaseOutsideItsShardIsRefusedNamingIt) {
  const Study s = make_study(40);
  auto refused = [&](const std::vector<std::string>& dirs, const std::string& words) {
    std::ostringstream msg, err;
    try {
      merge_command(MergeOptions{fresh_dir("refused").string(), dirs}, msg, err);
      ADD_FAILURE() << "merged, expected: " << words;
    } catch (const InputError& e) {
      std::printf("refused: %s\n", e.what());
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  // Shard 2/2 holds, besides its own cases, case 0's key under index 41 (one of its indices).
  const fs::path a = fresh_dir("dup_a"), b = fresh_dir("dup_b");
  write_shard(s, a, 1, 2);
  write_shard(s, b, 2, 2, {{s.rows[0].key, 41, "1\nforged"}});
  refused({a.string(), b.string()}, "each case key in one shard only");
  // Shard 1/2 holds case 1 (shard 2's) under a key of its own.
  const fs::path c = fresh_dir("out_a"), e = fresh_dir("out_b");
  write_shard(s, c, 1, 2, {{sha256_hex("stray"), 1, "1\nstray"}});
  write_shard(s, e, 2, 2);
  refused({c.string(), e.string()}, "the cases of shard 1/2 only");
}

TEST(Merge, AFailedWriteLeavesNoMergedStoreAndTheSameMergeThenSucceeds) {
  const Study s = make_study(50);
  std::vector<std::string> dirs;
  for (int k = 1; k <= 3; ++k) {
    const fs::path dir = fresh_dir("w" + std::to_string(k));
    write_shard(s, dir, k, 3);
    dirs.push_back(dir.string());
  }
  const fs::path out = fresh_dir("w_merged");
  std::ostringstream msg, err;
  // Every write of an atomic output fails with ENOSPC (the test hook of atomic_write.hpp).
  ::setenv("LOTUS_FAULT_WRITE_DEVICE", "/dev/full", 1);
  EXPECT_THROW(merge_command(MergeOptions{out.string(), dirs}, msg, err), OutputError);
  ::unsetenv("LOTUS_FAULT_WRITE_DEVICE");
  const bool store_left = fs::exists(out / kStoreFile);
  std::printf("after the failed merge: results store left = %d, sweep.csv = %d\n", int(store_left),
              int(fs::exists(out / "sweep.csv")));
  EXPECT_FALSE(store_left);
  EXPECT_FALSE(fs::exists(out / "sweep.csv"));
  EXPECT_EQ(merge_command(MergeOptions{out.string(), dirs}, msg, err), 1);
  EXPECT_TRUE(read(out / "sweep.csv") == s.expected_csv);
}
