// What the results store and the manifest cost (studies/store/README.md; issue: at most 2 % of the
// compute), on the two studies of the issue:
//  * the gto-geo batch corpus: 1,024 cases of BENCHMARKS' gto-geo-qlaw problem (the defaults of
//    studies/scenarios/batch_gto_geo.toml, thrust +-10 % by the golden-ratio sequence of
//    bench_guidance), 2 threads;
//  * a 64-case mission sweep: studies/scenarios/debris_chase.toml with the forces of
//    debris_mass_sweep.toml (j2-drag), target mass x thruster Isp, 8 x 8 levels, 2 threads.
// Each iteration runs the compute alone and then the whole command, back to back, so that both
// see the same load on a shared machine:
//  * batch: run_batch (the batch engine over every case, what batch_command calls per block)
//    against batch_command (reading, case keys, the store's commits, outputs, manifest);
//  * sweep: each case's scenario text parsed and run_mission flown, in parallel as the sweep
//    does, against sweep_command (the same plus keys, one commit per case, sweep.csv, manifest).
// The command also writes its outputs (cases.csv and summary.json; sweep.csv), which a run
// without a store writes too: the difference is an upper bound of the store's and manifest's
// cost. Counters: wall and process CPU (user + sys, every thread) of each part, and the overhead
// (command / compute - 1) in percent.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <iomanip>
#include <sstream>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "studies/batch/batch_command.hpp"
#include "studies/batch/batch_file.hpp"
#include "studies/mission/mission_runner.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/output/sha256.hpp"
#include "studies/store/results_store.hpp"
#include "studies/store/study.hpp"
#include "studies/scenario/scenario_file.hpp"
#include "studies/sweep/sweep_command.hpp"

using namespace lotus;
using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path work_dir() {
  const fs::path d = fs::temp_directory_path() / ("lotus_bench_store_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// Wall and process CPU (user + sys of every thread) since construction.
struct Meter {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double cpu0 = cpu_s();
  static double cpu_s() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  double cpu() const { return cpu_s() - cpu0; }
};

/// Thrust of case k: 14.9 "N" +-10 % (bench_guidance's golden-ratio sequence over [-1, 1]).
double thrust_case(std::size_t k) {
  const double u = std::fmod(0.5 + 0.6180339887498949 * double(k), 1.0);
  return 14.9 * (1.0 + 0.1 * (2.0 * u - 1.0));
}

std::string digits17(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

/// The gto-geo batch corpus: batch_gto_geo.toml's [defaults] (everything before its first
/// [[case]]) and n Q-law cases.
fs::path gto_geo_corpus(const fs::path& dir, std::size_t n) {
  const std::string src = read(fs::path(LOTUS_SOURCE_DIR) / "studies/scenarios/batch_gto_geo.toml");
  std::string text = src.substr(0, src.find("[[case]]"));
  for (std::size_t k = 0; k < n; ++k)
    text +=
        "[[case]]\nname = \"c" + std::to_string(k) + "\"\nthruster = { thrust_n = " + digits17(thrust_case(k)) + " }\n";
  const fs::path f = dir / "gto_geo_1024.toml";
  std::ofstream(f) << text;
  return f;
}

void report(benchmark::State& st, double compute_wall, double compute_cpu, double command_wall, double command_cpu,
            double n) {
  st.counters["compute_wall_s"] = compute_wall / n;
  st.counters["compute_cpu_s"] = compute_cpu / n;
  st.counters["command_wall_s"] = command_wall / n;
  st.counters["command_cpu_s"] = command_cpu / n;
  st.counters["overhead_wall_pct"] = 100.0 * (command_wall / compute_wall - 1.0);
  st.counters["overhead_cpu_pct"] = 100.0 * (command_cpu / compute_cpu - 1.0);
}

void BM_store_cost_gto_geo_batch(benchmark::State& st) {
  const fs::path dir = work_dir();
  const fs::path file = gto_geo_corpus(dir, 1024);
  const BatchFile bf = load_batch_file(file.string());
  double cw = 0, cc = 0, mw = 0, mc = 0, n = 0, sw = 0, sc = 0;
  for (auto _ : st) {
    Meter a;
    const BatchRunResult r = run_batch(bf, 2);
    benchmark::DoNotOptimize(r.cases.data());
    const double aw = a.wall(), ac = a.cpu();
    BatchCommandOptions o;
    o.file = file.string();
    o.out_dir = (dir / "out").string();
    o.threads = 2;
    o.progress = false;
    o.overwrite = true;
    std::ostringstream out, err;
    Meter b;
    const int code = batch_command(o, out, err);
    const double bw = b.wall(), bc = b.cpu();
    if (code != 0) st.SkipWithError(("batch_command exit " + std::to_string(code) + ": " + err.str()).c_str());
    // The store and manifest alone, on the rows the command stored: the cases' keys (SHA-256 of a
    // text of each case's size), a fresh store, its description, the rows in one transaction
    // (one block of 1,024), the read-back the outputs are written from, the checkpoint, and
    // manifest.json (the input file hashed).
    std::vector<StoredCase> rows;
    std::map<std::string, std::string> meta;
    {
      ResultsStore done((dir / "out" / kStoreFile).string());
      rows = done.all();
      meta = done.meta();
    }
    fs::remove_all(dir / "store");
    Meter c;
    {
      OutputFolder folder(dir / "store", FolderMode::fresh, "batch");
      std::size_t key_chars = 0;
      for (const StoredCase& r : rows) key_chars += sha256_hex(r.payload).size();
      benchmark::DoNotOptimize(key_chars);
      ResultsStore s((dir / "store" / kStoreFile).string());
      s.set_meta(meta);
      s.put(rows);
      benchmark::DoNotOptimize(s.all().size());
      s.checkpoint();
      Manifest m("batch");
      m.add_input("cases", file.string());
      m.write(folder);
    }
    sw += c.wall(), sc += c.cpu();
    cw += aw, cc += ac, mw += bw, mc += bc, n += 1;
    st.SetIterationTime(bw);
  }
  report(st, cw, cc, mw, mc, n);
  st.counters["store_manifest_wall_s"] = sw / n;
  st.counters["store_manifest_pct_wall"] = 100.0 * sw / cw;
  st.counters["store_manifest_pct_cpu"] = 100.0 * sc / cc;
  fs::remove_all(dir);
}
BENCHMARK(BM_store_cost_gto_geo_batch)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_store_cost_mission_sweep(benchmark::State& st) {
  const fs::path dir = work_dir();
  const fs::path scen = fs::path(LOTUS_SOURCE_DIR) / "studies/scenarios/debris_chase.toml";
  std::vector<double> mass, isp;
  for (int k = 0; k < 8; ++k) {
    mass.push_back(5.0 + 95.0 * k / 7.0);
    isp.push_back(220.0 + 1280.0 * k / 7.0);
  }
  std::string sweep = "scenario = \"" + scen.string() + "\"\ndesign = \"full-factorial\"\nforces = \"j2-drag\"\n";
  auto list = [](const std::vector<double>& v) {
    std::ostringstream s;
    s << std::setprecision(17) << "[";
    for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
    return s.str() + "]";
  };
  sweep += "[[parameter]]\npath = \"target.mass_kg\"\nvalues = " + list(mass) + "\n";
  sweep += "[[parameter]]\npath = \"thruster.isp_s\"\nvalues = " + list(isp) + "\n";
  const fs::path file = dir / "sweep64.toml";
  std::ofstream(file) << sweep;
  // The compute alone: the cases' scenarios as the sweep makes them (the base document with the
  // two values set, serialised, parsed), flown by run_mission, two at a time.
  const std::string base_text = read(scen);
  const toml::table base = toml::parse(base_text, scen.string());
  std::vector<std::string> texts;
  for (double m : mass)
    for (double s : isp) {
      toml::table doc = base;
      doc["target"].as_table()->insert_or_assign("mass_kg", m);
      doc["thruster"].as_table()->insert_or_assign("isp_s", s);
      std::ostringstream t;
      t << doc;
      texts.push_back(t.str());
    }
  double cw = 0, cc = 0, mw = 0, mc = 0, n = 0;
  for (auto _ : st) {
    Meter a;
    {
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
      std::vector<std::string> status(texts.size());
      tbb::parallel_for(std::size_t(0), texts.size(), [&](std::size_t k) {
        Scenario sc = parse_scenario(texts[k], "case");
        sc.sweep = {};
        RunOptions ro;
        ro.forces = "j2-drag";
        ro.alternatives = false;
        status[k] = run_mission(sc, ro).status;
      });
      benchmark::DoNotOptimize(status.data());
    }
    const double aw = a.wall(), ac = a.cpu();
    SweepOptions o;
    o.file = file.string();
    o.out_dir = (dir / "out").string();
    o.threads = 2;
    o.progress = false;
    o.overwrite = true;
    std::ostringstream out, err;
    Meter b;
    sweep_command(o, out, err);  // 1 when a case is infeasible: a row, not an error
    const double bw = b.wall(), bc = b.cpu();
    cw += aw, cc += ac, mw += bw, mc += bc, n += 1;
    st.SetIterationTime(bw);
  }
  report(st, cw, cc, mw, mc, n);
  fs::remove_all(dir);
}
BENCHMARK(BM_store_cost_mission_sweep)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
