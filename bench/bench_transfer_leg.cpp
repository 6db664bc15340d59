// The mission's transfer leg (studies/scenarios/debris_chase.toml, j2 forces) for a population of
// designs, as `lotus pareto` flies a generation: on the batch engine's SIMD lanes (fly_legs,
// studies/legs/transfer_leg.hpp; the moving node's re-flights as rounds over the population)
// against one scalar fly_transfer_leg per design (what `lotus pareto` did before), one thread each
// (tbb::global_control), the same legs bit for bit (tests/studies/test_transfer_leg.cpp).
//   bench_transfer_leg --benchmark_filter=Qlaw
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <limits>
#include <string>
#include <vector>

#include "studies/legs/transfer_leg.hpp"
#include "studies/mission/guided_leg.hpp"
#include "studies/scenario/scenario_file.hpp"

namespace {

using namespace lotus;
using namespace lotus::studies;

const TransferLeg& leg() {
  static const TransferLeg l = make_transfer_leg(
      load_scenario(std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/debris_chase.toml"), 0, "j2", "bench");
  return l;
}

/// 32 designs spread over the pareto box (eta_min, w_e, w_i), rated thrust, no delay.
std::vector<LegDesign> designs(double eta_hi) {
  std::vector<LegDesign> d;
  for (int k = 0; k < 32; ++k)
    d.push_back({eta_hi * ((k * 7) % 32) / 32.0, 1.0, 0.2 + 2.8 * ((k * 11) % 32) / 32.0,
                 0.2 + 2.8 * ((k * 13) % 32) / 32.0, leg().thruster.thrust_n, 0.0});
  return d;
}

void batch_legs(benchmark::State& state, const std::string& method, bool moving) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const std::vector<LegDesign> d = designs(method == "dag" ? 0.95 : 0.9);
  for (auto _ : state) benchmark::DoNotOptimize(fly_legs(leg(), method, moving, d));
  state.counters["legs/s"] = benchmark::Counter(double(d.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void scalar_legs(benchmark::State& state, const std::string& method, bool moving) {
  const TransferLeg& l = leg();
  const std::vector<LegDesign> d = designs(method == "dag" ? 0.95 : 0.9);
  const NodeTarget nt = moving_node_target(l.target, l.debris_at_start.s, l.forces);
  for (auto _ : state)
    for (const LegDesign& x : d) {
      PhaseSpec ph = l.phase;
      ph.law.eta_min = x.eta_min;
      ph.law.w_e = x.w_e;
      ph.law.w_i = x.w_i;
      benchmark::DoNotOptimize(
          fly_transfer_leg(method, ph, l.forces, l.epoch_tt_s, l.thruster, l.start, moving ? nt.target : l.target, {},
                           1e9, 30.0, moving ? nt.raan_rate_rad_s : std::numeric_limits<double>::quiet_NaN(), l.tol));
    }
  state.counters["legs/s"] = benchmark::Counter(double(d.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_DagBatch(benchmark::State& s) { batch_legs(s, "dag", false); }
void BM_DagScalar(benchmark::State& s) { scalar_legs(s, "dag", false); }
void BM_QlawMovingBatch(benchmark::State& s) { batch_legs(s, "qlaw", true); }
void BM_QlawMovingScalar(benchmark::State& s) { scalar_legs(s, "qlaw", true); }
// Kluever's law (per-lane weights; no threshold: eta_min is not used)
void BM_KlueverBatch(benchmark::State& s) { batch_legs(s, "kluever", false); }
void BM_KlueverScalar(benchmark::State& s) { scalar_legs(s, "kluever", false); }
BENCHMARK(BM_DagBatch)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_DagScalar)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_QlawMovingBatch)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_QlawMovingScalar)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_KlueverBatch)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_KlueverScalar)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
