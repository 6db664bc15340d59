// The chase hop problem (optim/chase/chase_hops.hpp), issue 15's budget: under 1 s per solve.
//   BM_ChaseCwIpopt: one Ipopt solve of the CW hop problem (V-bar from 1 km behind, 2 hops
//     outside the 200 m sphere, 2 inside; the debris of Sah et al. 2021 at 7046.14 km).
//   BM_ChaseSolve: solve_chase whole (three starts, each with its nonlinear flight under J2 and
//     exponential drag: re-targeting, one-day abort drifts, corrections).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "core/elements/elements.hpp"
#include "optim/chase/chase_hops.hpp"

using namespace lotus;
using namespace lotus::optim;

namespace {
constexpr double kMu = 398600.4415;

ForceModel j2_drag(double area_m2) {
  ForceModel fm;
  fm.gravity = {GravityModel{kMu, 6378.1363, {0, 0, 1.08262668355315e-3, 0, 0, 0, 0}}, 2};
  fm.atmosphere = AtmosphereModel::exponential;
  fm.drag_area_m2 = area_m2;
  return fm;
}

ChaseStart start() {
  ChaseStart s;
  s.flight.chaser_forces = j2_drag(0.06);
  s.flight.target_forces = j2_drag(0.25);
  s.flight.settings.rtol = 1e-11;
  s.flight.settings.atol = 1e-11;
  s.target =
      keplerian_to_cartesian(Keplerian<double>{7046.14, 0.0, 98.3 * std::numbers::pi / 180, 2.45, 0.0, 0.5}, kMu);
  s.target_mass_kg = 20.0;
  s.chaser_mass_kg = 19.0;
  s.mu_km3_s2 = kMu;
  return s;
}
}  // namespace

static void BM_ChaseCwIpopt(benchmark::State& state) {
  const ChaseConfig c{Approach::vbar_behind, 2, 2};
  const ChaseSettings s;
  const double a = 7046.14, n = std::sqrt(kMu / (a * a * a));
  const Problem p = chase_cw_problem(c, s, n, differential_in_track_m_s2(start()));
  IpoptOptions io;
  io.x0 = chase_initial_guess(c, s);
  io.tol = 1e-7;
  io.constr_viol_tol = 1e-4;
  std::size_t iterations = 0;
  for (auto _ : state) {
    const IpoptResult r = ipopt_solve(p, io);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["ipopt_iterations"] = static_cast<double>(iterations);
}
BENCHMARK(BM_ChaseCwIpopt)->Unit(benchmark::kMillisecond);

static void BM_ChaseSolve(benchmark::State& state) {
  const ChaseStart st = start();
  double dv = 0.0;
  for (auto _ : state) {
    const ChasePlan p = solve_chase(st, {Approach::vbar_behind, 2, 2}, {});
    dv = p.dv_m_s;
    if (!p.accepted()) state.SkipWithError(p.message.c_str());
    benchmark::DoNotOptimize(dv);
  }
  state.counters["dv_m_s"] = dv;
}
BENCHMARK(BM_ChaseSolve)->Unit(benchmark::kMillisecond);
