// `lotus pareto --resume` and `lotus run --resume` (studies/store/journal.hpp,
// studies/pareto/pareto_journal.hpp, studies/mission/mission_checkpoint.hpp) on the built `lotus`:
// a small pareto run and a reduced mission run killed with SIGKILL at seeded random moments and
// resumed (the resumed runs killed again) until one ends write the same bytes as an uninterrupted
// run: every file of the output folder but the results store and the lock file, manifest.json
// without its start and end times (what test_store_resume compares for sweep and batch). SIGINT
// and SIGTERM finish the generation or phase in flight, exit 130 / 143 and print a command that
// finishes the run with the same bytes; a resume whose options or scenario changed is refused,
// naming what changed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "studies/store/results_store.hpp"

using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {
const std::string kLotus = std::string(LOTUS_BINARY_DIR) + "/studies/lotus";
fs::path root() { return fs::path(LOTUS_BINARY_DIR) / "test_resume_commands"; }
fs::path fresh(const std::string& name) {
  const fs::path d = root() / name;
  fs::remove_all(d);
  return d;
}
std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
bool is_oem(const std::string& name) { return name.size() > 4 && name.substr(name.size() - 4) == ".oem"; }
/// Every output file (relative path -> bytes) but the store and the lock. Left out, the only
/// values that differ between two uninterrupted runs: manifest.json's start and end times, and
/// the CREATION_DATE line of a CCSDS OEM (the wall clock at writing, which the OEM standard
/// requires; hence also the manifest's SHA-256 of each .oem file, whose bytes are compared here
/// without that line).
std::map<std::string, std::string> outputs(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name.find("results.sqlite") == 0 || name == ".lotus.lock") continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel == "manifest.json") {
      nlohmann::json j = nlohmann::json::parse(read(e.path()));
      j.erase("start_utc");
      j.erase("end_utc");
      if (j.contains("outputs"))
        for (auto& o : j["outputs"])
          if (o.contains("file") && is_oem(o["file"].get<std::string>())) o.erase("sha256");
      m[rel] = j.dump(1);
    } else if (is_oem(name)) {
      std::string kept;
      std::stringstream in(read(e.path()));
      for (std::string line; std::getline(in, line);)
        if (line.rfind("CREATION_DATE", 0) != 0) kept += line + "\n";
      m[rel] = kept;
    } else {
      m[rel] = read(e.path());
    }
  }
  return m;
}
/// Runs `args` --out dir uninterrupted and renames dir to `ref` (the outputs name their folder:
/// the killed run then writes into the same path).
void reference(std::vector<std::string> args, const fs::path& dir, const fs::path& ref, int code, const fs::path& log);
void expect_same(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  EXPECT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    if (!b.count(name))
      ADD_FAILURE() << name << " missing in the resumed run";
    else if (b.at(name) != bytes)
      ADD_FAILURE() << name << " differs";
  }
}
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(kLotus.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(kLotus.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}
struct Child {
  pid_t pid = -1;
  bool ended = false;
  int status = 0;
  int wait() {
    if (!ended) waitpid(pid, &status, 0);
    ended = true;
    return status;
  }
};
int run(const std::vector<std::string>& args, const fs::path& log) {
  Child c{spawn(args, log)};
  const int st = c.wait();
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}
void reference(std::vector<std::string> args, const fs::path& dir, const fs::path& ref, int code, const fs::path& log) {
  fs::remove_all(dir);
  fs::remove_all(ref);
  args.insert(args.end(), {"--out", dir.string()});
  ASSERT_EQ(run(args, log), code) << read(log);
  fs::rename(dir, ref);
}
std::size_t stored(const fs::path& dir) {
  const fs::path p = dir / "results.sqlite";
  if (!fs::exists(p)) return 0;
  try {
    return ResultsStore(p.string(), /*read_only=*/true).count();
  } catch (const std::exception&) {
    return 0;
  }
}
/// Waits (at most 120 s) until the store holds `n` records (true) or the process ended.
bool wait_rows(const fs::path& dir, std::size_t n, Child& c) {
  for (int i = 0; i < 120000; ++i) {
    if (stored(dir) >= n) return true;
    if (waitpid(c.pid, &c.status, WNOHANG) == c.pid) {
      c.ended = true;
      return false;
    }
    usleep(1000);
  }
  return false;
}

/// Kills `args` --out dir at seeded random moments (after 1..max_step more stored records plus
/// 0..max_delay_us), resuming each time, until a run ends by itself; returns the kills that left
/// work to resume. The last run's exit code must be `code`.
int kill_and_resume(const std::vector<std::string>& args, const fs::path& dir, std::uint64_t seed, std::size_t max_step,
                    unsigned max_delay_us, std::size_t total, int code, const fs::path& log) {
  std::mt19937_64 rng(seed);
  int kills = 0, mid = 0;
  for (int attempt = 0; attempt < 10; ++attempt) {
    std::vector<std::string> a = args;
    a.insert(a.end(), {"--out", dir.string()});
    if (kills > 0) a.push_back("--resume");
    const std::size_t before = stored(dir);
    Child c{spawn(a, log)};
    const bool last = attempt == 9 || before + 2 >= total;
    if (!last && wait_rows(dir, before + 1 + rng() % max_step, c)) {
      usleep(static_cast<useconds_t>(rng() % max_delay_us));
      kill(c.pid, SIGKILL);
      if (WIFSIGNALED(c.wait())) {
        ++kills;
        const std::size_t n = stored(dir);
        mid += n < total;
        std::cout << "kill " << kills << ": " << n << " of " << total << " records stored\n";
        continue;
      }
    }
    const int st = c.wait();
    EXPECT_TRUE(WIFEXITED(st)) << read(log);
    EXPECT_EQ(WEXITSTATUS(st), code) << read(log);
    break;
  }
  return mid;
}

/// The reference scenario flown two-body, without the capture sweep (quick: about a second).
fs::path scenario(const std::string& name) {
  std::string text = read(fs::path(LOTUS_SOURCE_DIR) / "studies/scenarios/debris_chase.toml");
  const std::string key = "forces = \"hpop\"";
  text.replace(text.find(key), key.size(), "forces = \"two-body\"");
  text = text.substr(0, text.find("[sweep]"));
  fs::create_directories(root());
  const fs::path p = root() / name;
  std::ofstream(p) << text;
  return p;
}

/// A small pareto study: 2 laws x 8 legs x 4 generations, 2 eps searches of up to 4 legs each
/// per law: 8 generation records and up to 4 eps rounds.
std::vector<std::string> pareto_args(const fs::path& scen) {
  return {"pareto",        scen.string(), "--forces",          "two-body", "--population", "8",
          "--generations", "3",           "--eps-points",      "2",        "--seed",       "3",
          "--threads",     "2",           "--eps-evaluations", "4",        "--no-plots"};
}
std::vector<std::string> run_args(const fs::path& scen) { return {"run", scen.string(), "--no-compare", "--no-plots"}; }
}  // namespace

TEST(ResumeCommands, ParetoKilledAtRandomMomentsAndResumedWritesTheSameBytes) {
  const fs::path scen = scenario("pareto.toml");
  const fs::path ref = fresh("pareto_ref"), dir = fresh("pareto_killed");
  reference(pareto_args(scen), dir, ref, 0, root() / "pareto_ref.log");
  const std::size_t total = stored(ref);
  std::cout << "uninterrupted: " << total << " records\n";
  ASSERT_GE(total, 9u);  // 8 generations and at least one eps round
  // kills after 1-3 more records plus 0-40 ms (inside a generation, inside a commit, between)
  const int mid = kill_and_resume(pareto_args(scen), dir, 16, 3, 40000, total, 0, root() / "pareto_killed.log");
  EXPECT_GE(mid, 2);  // at least two kills left work to resume
  EXPECT_EQ(stored(dir), total);
  const auto want = outputs(ref);
  EXPECT_EQ(want.size(), 6u);  // front_dag, front_qlaw, eps_dag, eps_qlaw, summary.json, manifest.json
  expect_same(want, outputs(dir));
}

TEST(ResumeCommands, ParetoSigintAndSigtermStopAfterTheGenerationAndPrintTheResumeCommand) {
  const fs::path scen = scenario("pareto_sig.toml");
  const fs::path ref = fresh("pareto_sig_ref"), dir = fresh("pareto_sig");
  reference(pareto_args(scen), dir, ref, 0, root() / "pareto_sig_ref.log");
  for (const int sig : {SIGINT, SIGTERM}) {
    fs::remove_all(dir);
    const fs::path log = root() / (sig == SIGINT ? "pareto_sigint.log" : "pareto_sigterm.log");
    std::vector<std::string> b = pareto_args(scen);
    b.insert(b.end(), {"--out", dir.string()});
    Child c{spawn(b, log)};
    ASSERT_TRUE(wait_rows(dir, 2, c)) << read(log);
    kill(c.pid, sig);
    const int st = c.wait();
    const std::string text = read(log);
    ASSERT_TRUE(WIFEXITED(st)) << text;
    EXPECT_EQ(WEXITSTATUS(st), 128 + sig) << text;
    const std::size_t n = stored(dir);
    EXPECT_GE(n, 2u);
    EXPECT_LT(n, stored(ref));
    EXPECT_FALSE(fs::exists(dir / "summary.json"));  // stopped before the outputs
    const std::string mark = "resume with: ";
    const std::size_t at = text.find(mark);
    ASSERT_NE(at, std::string::npos) << text;
    const std::string command = text.substr(at + mark.size(), text.find('\n', at) - at - mark.size());
    std::cout << (sig == SIGINT ? "SIGINT" : "SIGTERM") << " after " << n << " records; printed: " << command << "\n";
    EXPECT_EQ(command.rfind(kLotus + " pareto " + scen.string() + " --out " + dir.string() + " --resume", 0), 0u)
        << command;
    // The printed command (plus --no-plots, as the original run) finishes it with the same bytes.
    const int rc =
        std::system((command + " --no-plots > " + (root() / "pareto_resumed.log").string() + " 2>&1").c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 0) << read(root() / "pareto_resumed.log");
    expect_same(outputs(ref), outputs(dir));
  }
}

TEST(ResumeCommands, AParetoResumeWithOtherOptionsOrScenarioIsRefusedNamingWhatChanged) {
  const fs::path scen = scenario("pareto_changed.toml");
  const fs::path dir = fresh("pareto_changed");
  std::vector<std::string> a = pareto_args(scen);
  a.insert(a.end(), {"--out", dir.string()});
  a[7] = "0";  // --generations 0: quick
  ASSERT_EQ(run(a, root() / "pareto_changed.log"), 0) << read(root() / "pareto_changed.log");
  std::vector<std::string> b = a;
  b[11] = "4";  // another seed
  b.push_back("--resume");
  EXPECT_EQ(run(b, root() / "pareto_changed2.log"), 2);
  std::string text = read(root() / "pareto_changed2.log");
  std::cout << text;
  EXPECT_NE(text.find("options changed"), std::string::npos) << text;
  // the scenario edited (another thrust): the input changed
  std::string s = read(scen);
  s.replace(s.find("thrust_n = "), 11, "thrust_n = 0.09 # ");
  std::ofstream(scen) << s;
  a.push_back("--resume");
  EXPECT_EQ(run(a, root() / "pareto_changed3.log"), 2);
  text = read(root() / "pareto_changed3.log");
  std::cout << text;
  EXPECT_NE(text.find("input changed"), std::string::npos) << text;
}

TEST(ResumeCommands, RunKilledAtRandomMomentsAndResumedWritesTheSameBytes) {
  const fs::path scen = scenario("run.toml");
  const fs::path ref = fresh("run_ref"), dir = fresh("run_killed");
  reference(run_args(scen), dir, ref, 1, root() / "run_ref.log");  // 1: not feasible
  const std::size_t total = stored(ref);
  ASSERT_EQ(total, 5u);  // one record per phase: transfer, chase, capture, de-orbit, decay
  // kills after 1-2 more phases plus 0-30 ms
  const int mid = kill_and_resume(run_args(scen), dir, 23, 2, 30000, total, 1, root() / "run_killed.log");
  EXPECT_GE(mid, 1);
  EXPECT_EQ(stored(dir), total);
  const auto want = outputs(ref);
  EXPECT_GE(want.size(), 8u);  // summary.json, tables, budget, history.csv, OEMs, manifest.json
  expect_same(want, outputs(dir));
}

TEST(ResumeCommands, RunSigtermStopsAfterThePhaseAndThePrintedCommandFinishesIt) {
  const fs::path scen = scenario("run_sig.toml");
  const fs::path ref = fresh("run_sig_ref"), dir = fresh("run_sigterm");
  reference(run_args(scen), dir, ref, 1, root() / "run_sig_ref.log");
  const fs::path log = root() / "run_sigterm.log";
  std::vector<std::string> b = run_args(scen);
  b.insert(b.end(), {"--out", dir.string()});
  Child c{spawn(b, log)};
  ASSERT_TRUE(wait_rows(dir, 1, c)) << read(log);
  kill(c.pid, SIGTERM);
  const int st = c.wait();
  const std::string text = read(log);
  ASSERT_TRUE(WIFEXITED(st)) << text;
  EXPECT_EQ(WEXITSTATUS(st), 128 + SIGTERM) << text;
  const std::size_t n = stored(dir);
  EXPECT_GE(n, 1u);
  EXPECT_LT(n, 5u);
  const std::string mark = "resume with: ";
  const std::size_t at = text.find(mark);
  ASSERT_NE(at, std::string::npos) << text;
  const std::string command = text.substr(at + mark.size(), text.find('\n', at) - at - mark.size());
  std::cout << "SIGTERM after " << n << " phases; printed: " << command << "\n";
  EXPECT_EQ(command, kLotus + " run " + scen.string() + " --out " + dir.string() + " --resume --no-compare --no-plots");
  const int rc = std::system((command + " > " + (root() / "run_resumed.log").string() + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 1) << read(root() / "run_resumed.log");
  expect_same(outputs(ref), outputs(dir));
}
