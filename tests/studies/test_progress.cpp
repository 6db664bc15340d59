// The progress display (studies/progress/progress.hpp): JSON lines that parse, with counts that
// never go down and end at the total, from many threads at once; nothing written in automatic
// mode when the stream is not a terminal's stderr; and on the built `lotus` (stderr to a file, not
// a terminal): a sweep, a run, a pareto run and gto-geo-front print no progress without a flag, and with
// --json-progress every stderr line is a progress object ending at the total. The flag is in the
// bash completion of each command. No clock is asserted (the throttle's rate is printed only).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "studies/progress/progress.hpp"

using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {
const std::string kLotus = std::string(LOTUS_BINARY_DIR) + "/studies/lotus";
fs::path root() { return fs::path(LOTUS_BINARY_DIR) / "test_progress"; }

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// Runs lotus with `args`; stdout to out.log, stderr to err.log (files: not a terminal).
int run(const std::vector<std::string>& args, const std::string& tag) {
  fs::create_directories(root());
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open((root() / (tag + ".out")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open((root() / (tag + ".err")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(e, 2);
    std::vector<char*> argv{const_cast<char*>(kLotus.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(kLotus.c_str(), argv.data());
    _exit(127);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/// Checks JSON progress lines: each parses with the six keys; within a phase `done` and `failed`
/// never go down, `done` <= `total`, and the phase's last line has done == total. Returns the
/// phases in order.
std::vector<std::string> check_json_lines(const std::vector<std::string>& lines) {
  std::vector<std::string> phases;
  std::size_t done = 0, failed = 0, total = 0;
  bool ended = true;
  for (const std::string& l : lines) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(l);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a JSON line: " << l;
      continue;
    }
    for (const char* k : {"done", "total", "failed", "rate_per_s", "eta_s", "phase"})
      EXPECT_TRUE(j.contains(k)) << k << " missing in " << l;
    const std::string phase = j["phase"];
    if (phases.empty() || phases.back() != phase) {
      EXPECT_TRUE(ended) << "phase " << (phases.empty() ? "" : phases.back()) << " did not end at its total";
      phases.push_back(phase);
      done = failed = 0;
      total = j["total"];
    }
    EXPECT_GE(j["done"].get<std::size_t>(), done) << l;
    EXPECT_GE(j["failed"].get<std::size_t>(), failed) << l;
    EXPECT_EQ(j["total"].get<std::size_t>(), total) << l;
    done = j["done"];
    failed = j["failed"];
    EXPECT_LE(done, total) << l;
    EXPECT_LE(failed, done) << l;
    ended = done == total;
    if (ended) {
      EXPECT_EQ(j["eta_s"], 0.0) << l;
    }
  }
  EXPECT_TRUE(ended) << "the last phase did not end at its total";
  return phases;
}

fs::path two_body_scenario() {
  std::string text = read(fs::path(LOTUS_SOURCE_DIR) / "studies/scenarios/debris_chase.toml");
  const std::string key = "forces = \"hpop\"";
  text.replace(text.find(key), key.size(), "forces = \"two-body\"");
  text = text.substr(0, text.find("[sweep]"));
  fs::create_directories(root());
  const fs::path p = root() / "two_body.toml";
  std::ofstream(p) << text;
  return p;
}

fs::path sweep_file() {
  fs::create_directories(root());
  const fs::path f = root() / "sweep.toml";
  std::ofstream(f) << "scenario = \"" << two_body_scenario().string()
                   << "\"\ndesign = \"full-factorial\"\n[[parameter]]\npath = \"target.mass_kg\"\n"
                      "values = [-1.0, 5.0, 20.0]\n";
  return f;
}
}  // namespace

TEST(Progress, JsonLinesFromManyThreadsParseAreMonotoneAndEndAtTheTotal) {
  std::ostringstream s;
  {
    Progress p(s, ProgressMode::json);
    EXPECT_TRUE(p.active());
    p.start("cases", 4000, 100, 3);  // 100 done (3 failed) by an earlier run
    std::vector<std::thread> t;
    for (int k = 0; k < 4; ++k)
      t.emplace_back([&p, k] {
        for (int i = 0; i < 975; ++i) p.add(1, (i % 100 == 0 && k == 0) ? 1 : 0);
      });
    for (std::thread& x : t) x.join();
    p.finish();
    p.finish();  // once only
  }
  const std::vector<std::string> lines = lines_of(s.str());
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(check_json_lines(lines), std::vector<std::string>{"cases"});
  const nlohmann::json first = nlohmann::json::parse(lines.front()), last = nlohmann::json::parse(lines.back());
  EXPECT_EQ(first["done"], 100);  // the start line counts the stored cases
  EXPECT_EQ(first["rate_per_s"], 0.0);
  EXPECT_TRUE(first["eta_s"].is_null());  // no rate yet
  EXPECT_EQ(last["done"], 4000);
  EXPECT_EQ(last["failed"], 3 + 10);
  // The throttle (at most 4 lines a second plus the last) keeps 3,900 adds to a few lines; the
  // count depends on the machine's speed, so it is printed, not asserted.
  std::cout << lines.size() << " lines for 3,900 adds; last: " << lines.back() << "\n";
  RecordProperty("json_lines", static_cast<int>(lines.size()));
}

TEST(Progress, PhasesEachEndWithTheirOwnLastLine) {
  std::ostringstream s;
  Progress p(s, ProgressMode::json);
  p.start("a", 2);
  p.add(1);
  p.add(1, 1);
  p.start("b", 3);
  p.add(2);
  p.finish();  // stopped early: the last line says so (done 2 of 3)
  const std::vector<std::string> lines = lines_of(s.str());
  const nlohmann::json last = nlohmann::json::parse(lines.back());
  EXPECT_EQ(last["phase"], "b");
  EXPECT_EQ(last["done"], 2);
  EXPECT_EQ(last["total"], 3);
  std::size_t a_end = 0;
  for (const std::string& l : lines) {
    const nlohmann::json j = nlohmann::json::parse(l);
    if (j["phase"] == "a" && j["done"] == 2) ++a_end;
  }
  EXPECT_EQ(a_end, 1u);  // phase a's last line once
  EXPECT_EQ(nlohmann::json::parse(lines.front())["phase"], "a");
}

TEST(Progress, AutomaticModeWritesNothingUnlessStderrIsATerminal) {
  std::ostringstream s;
  {
    Progress p(s, ProgressMode::automatic);  // not std::cerr: a log stream, never a terminal line
    EXPECT_FALSE(p.active());
    p.start("x", 3);
    p.add(3);
  }
  {
    Progress p(s, ProgressMode::off);
    EXPECT_FALSE(p.active());
    p.start("x", 3);
    p.add(3);
  }
  EXPECT_EQ(s.str(), "");
  Progress on_stderr(std::cerr, ProgressMode::automatic);
  EXPECT_EQ(on_stderr.active(), isatty(2) == 1);  // ctest's stderr is a pipe: inactive there
}

TEST(Progress, TheCommandsPrintNoProgressToAPipeAndJsonLinesWithTheFlag) {
  const fs::path sweep = sweep_file(), scen = two_body_scenario();
  struct Case {
    std::string tag;
    std::vector<std::string> args;
    int code;
    std::vector<std::string> phases;
  };
  const std::string out = (root() / "out").string();
  const std::vector<Case> cases = {{"sweep", {"sweep", sweep.string(), "--threads", "2"}, 1, {"sweep"}},
                                   {"run",
                                    {"run", scen.string(), "--no-compare", "--no-plots"},
                                    1,
                                    {"run phases"}},  // 1: not feasible (test_run_command)
                                   {"pareto",
                                    {"pareto", scen.string(), "--forces", "two-body", "--population", "4",
                                     "--generations", "1", "--eps-points", "1", "--eps-evaluations", "2", "--no-plots"},
                                    0,
                                    {"pareto dag", "pareto qlaw", "pareto eps searches"}},
                                   {"gto-geo",
                                    {"gto-geo-front", "--population", "4", "--generations", "1", "--no-adaptive-check",
                                     "--no-plots", "--threads", "2"},
                                    0,
                                    {"gto-geo qlaw", "gto-geo dag"}}};
  for (const Case& c : cases) {
    for (const bool flag : {false, true}) {
      std::vector<std::string> args = c.args;
      const std::string dir = out + "_" + c.tag + (flag ? "_json" : "");
      fs::remove_all(dir);
      args.insert(args.end(), {"--out", dir});
      if (flag) args.push_back("--json-progress");
      const std::string tag = c.tag + (flag ? "_json" : "_plain");
      EXPECT_EQ(run(args, tag), c.code) << read(root() / (tag + ".err"));
      const std::string err = read(root() / (tag + ".err"));
      if (!flag) {
        // stderr is a file here: no progress line (no "\r", no JSON); run and sweep print
        // nothing at all on stderr, pareto and gto-geo-front their log lines
        EXPECT_EQ(err.find('\r'), std::string::npos) << c.tag;
        EXPECT_EQ(err.find("\"done\""), std::string::npos) << c.tag << ": " << err;
        if (c.tag != "pareto" && c.tag != "gto-geo") {
          EXPECT_EQ(err, "") << c.tag;
        }
      } else {
        // every stderr line is a progress object (the log lines are left out)
        const std::vector<std::string> lines = lines_of(err);
        EXPECT_EQ(check_json_lines(lines), c.phases) << err;
        std::cout << c.tag << " --json-progress: " << lines.size() << " lines; last " << lines.back() << "\n";
      }
    }
  }
}

TEST(Progress, TheFlagIsInTheBashCompletionOfEachCommand) {
  ASSERT_EQ(run({"completion", "bash"}, "completion"), 0);
  const std::string script = read(root() / "completion.out");
  for (const std::string cmd : {"sweep", "batch", "pareto", "run", "gto-geo-front"}) {
    const std::size_t at = script.find("    " + cmd + ") opts=\"");
    ASSERT_NE(at, std::string::npos) << cmd;
    const std::string line = script.substr(at, script.find('\n', at) - at);
    EXPECT_NE(line.find("--json-progress"), std::string::npos) << line;
    if (cmd == "pareto" || cmd == "run") {
      EXPECT_NE(line.find("--resume"), std::string::npos) << line;
    }
  }
}
