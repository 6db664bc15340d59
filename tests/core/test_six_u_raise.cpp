// Issue 14's 6U raise: a 6U CubeSat (12 kg, 1 mN, Isp 1500 s) from 400 to 700 km with a 1 deg
// plane change under J2, with the Q-law and the DAG on the held scheme, both stopping on the
// first-order J2 mean a, e, i (MeanConvergence) and steering on the mean orbit (MeanSteering), the
// RAAN free (the node drifts by about 5 deg/day here). Sources: Edelbaum (1961) for the cost
// (circle to circle with a plane change at constant thrust acceleration: a lower bound of the
// delta-v of any steering; Kechichian, JGCD 20(3), 1997, eq. 31).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/dynamics/guided_system.hpp"
#include "core/elements/mean_elements.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/mean_convergence.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/integrators/held_engine.hpp"

using namespace lotus;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
const double kMu = vallado.mu_km3_s2, kRe = vallado.re_km, kJ2 = vallado.j[2];
const Keplerian<double> kStart{kRe + 400.0, 0.0005, 51.6 * kDeg, 30.0 * kDeg, 0.0, 0.0};
constexpr double kAt = 6378.137 + 700.0, kIt = 52.6 * kDeg;
const MeanTargets kTargets{kAt, 0.0, kIt, 1.0, 1e-3, 0.05 * kDeg};
constexpr double kThrustN = 1e-3, kIspS = 1500.0, kMassKg = 12.0, kDryKg = 11.0;

/// Edelbaum's delta-v (km/s) between circular orbits of radii a0, a1 and a plane change di.
double edelbaum(double a0, double a1, double di) {
  const double v0 = std::sqrt(kMu / a0), v1 = std::sqrt(kMu / a1);
  return std::sqrt(v0 * v0 + v1 * v1 - 2.0 * v0 * v1 * std::cos(0.5 * 3.14159265358979323846 * di));
}
double edelbaum_dv_km_s() { return edelbaum(kStart.a_km, kAt, kIt - kStart.i); }
/// The least Edelbaum delta-v that reaches the stop's box: from the start's mean orbit to the
/// box's nearest corner (a_t - a_tol, i_t - i_tol).
double edelbaum_box_dv_km_s() {
  const MeanElementsJ2<double> m0 = mean_aei_j2(keplerian_to_cartesian(kStart, kMu), kMu, kRe, kJ2);
  return edelbaum(m0.a_km, kAt - kTargets.a_tol_km, kIt - kTargets.i_tol_rad - m0.i_rad);
}

struct Raise {
  Outcome outcome;
  double t_s, mass_kg;
  MeanElementsJ2<double> mean;
};

template <class Law>
Raise fly(const Law& law) {
  using Wrapped = MeanConvergence<MeanSteering<Law>>;
  GuidedSystem<double, Wrapped, Formulation::mee> sys;
  sys.forces.gravity = {vallado, 2};
  sys.law = Wrapped(MeanSteering<Law>(law, kRe, kJ2), kRe, kJ2, kTargets);
  sys.thrust_n = kThrustN;
  sys.mdot_kg_s = kThrustN / (kIspS * g0_m_s2);
  sys.dry_mass_kg = kDryKg;
  sys.altitude_floor_km = 150.0;
  ode::Settings st;
  st.hold_step_rad = 2.5 * kDeg;
  st.hold_tol = 1e-6;
  ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
  // time limit: three times Edelbaum's minimum time at the start's acceleration (the campaign's)
  const double t_limit = 3.0 * edelbaum_dv_km_s() * 1e3 / (kThrustN / kMassKg);
  eng.start(0.0, sys.initial_state(keplerian_to_cartesian(kStart, kMu), kMassKg), t_limit);
  eng.run();
  const CartesianState<double> s = sys.cartesian(eng.y());
  return {eng.outcome(), eng.t(), eng.y()[6], mean_aei_j2(s, kMu, kRe, kJ2)};
}

QLawConfig qlaw_config(bool raan_free) {
  QLawConfig c;
  c.mu_km3_s2 = kMu;
  const double th = std::tan(0.5 * kIt);
  c.target = {kAt, 0.0, 0.0, th * std::cos(kStart.raan), th * std::sin(kStart.raan), 0.0};
  c.tolerances = {1.0, 1e-3, 1e-3, 0.025 * kDeg, 0.025 * kDeg};
  c.raan_free = raan_free;
  return c;
}

DagParams dag_params() {
  DagParams p;
  p.mu_km3_s2 = kMu;
  p.initial = kStart;
  p.a_km = dag_target(kAt, 1.0);
  p.e = dag_target(0.0, 1e-3);
  p.i_rad = dag_target(kIt, 0.05 * kDeg);
  return p;
}

void report(const char* name, const Raise& r) {
  const double dv = kIspS * g0_m_s2 * std::log(kMassKg / r.mass_kg) * 1e-3;
  std::printf("6U raise, %s: %s after %.2f d, dv %.4f km/s (Edelbaum %.4f), mean a %.3f km, e %.2e, i %.4f deg\n", name,
              std::string(to_string(r.outcome)).c_str(), r.t_s / 86400.0, dv, edelbaum_dv_km_s(), r.mean.a_km, r.mean.e,
              r.mean.i_rad / kDeg);
}
}  // namespace

TEST(SixURaise, QLawWithAFreeNodeAndTheDagConvergeOnMeanElementsUnderJ2) {
  const Raise q = fly(QLaw(qlaw_config(true)));
  const Raise d = fly(Dag(dag_params()));
  const Raise q_fixed = fly(QLaw(qlaw_config(false)));
  report("Q-law, node free", q);
  report("DAG", d);
  report("Q-law, node fixed at the epoch's (before raan_free)", q_fixed);
  const double dv_edelbaum = edelbaum_box_dv_km_s();
  std::printf("Edelbaum to the stop's box from the mean start: %.4f km/s\n", dv_edelbaum);
  for (const Raise* r : {&q, &d}) {
    EXPECT_EQ(r->outcome, Outcome::converged);
    // the stop: mean a, e, i within the targets' tolerances (1 km, 1e-3, 0.05 deg; 1e-9 rounding)
    EXPECT_LE(std::abs(r->mean.a_km - kAt), 1.0 + 1e-9);
    EXPECT_LE(r->mean.e, 1e-3 + 1e-12);
    EXPECT_LE(std::abs(r->mean.i_rad - kIt), 0.05 * kDeg + 1e-12);
    // Edelbaum's delta-v to the box is the least any steering needs (0.1 % for the first-order
    // mean elements and the small start eccentricity); a law that wanders (the flight ended at a = 18,700 km)
    // costs far more than 1.5 x
    const double dv = kIspS * g0_m_s2 * std::log(kMassKg / r->mass_kg) * 1e-3;
    EXPECT_GE(dv, dv_edelbaum * (1.0 - 1e-3));
    EXPECT_LE(dv, 1.5 * dv_edelbaum);
  }
}
