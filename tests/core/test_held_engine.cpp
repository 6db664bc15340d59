// The held-control scheme (core/integrators/held_engine.hpp): Kepler time in the true longitude,
// its order, a tangential spiral against Edelbaum, the GTO-GEO Q-law and DAG transfers against
// the adaptive scheme, SIMD lanes against scalar runs, the batch engine's determinism, the time
// limit, a non-finite lane, and no allocation in a step.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "core/batch/batch_runner.hpp"
#include "core/dynamics/guided_system.hpp"
#include "core/guidance/baselines.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/integrators/held_engine.hpp"
#include "core/elements/anomaly.hpp"
#include "core/maneuvers/impulsive.hpp"

// ---- allocation counter for the whole test program ----
#include "tests/core/allocation_counter.hpp"

using namespace lotus;

namespace {
constexpr double kMu = 398600.4418;

// The gto-geo-qlaw problem of BENCHMARKS.md (canonical units, mu = 1, GEO radius = 1), written
// out from BENCHMARKS.md here rather than taken from studies/gto_geo/gto_geo_problem.hpp: the core
// tests do not depend on the studies layer, and a wrong constant there shows as a difference.
const Keplerian<double> kGto0{0.578004933118300, 0.730089040252759, 0.401425727958696,
                              1.745329251994330, 4.712388980384690, 0.401425727958696};
QLawConfig gto_geo_config() {
  QLawConfig c;
  c.mu_km3_s2 = 1.0;
  c.target = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  c.weights = {3.0, 1.0, 1.0, 1.0, 1.0};
  c.tolerances = {1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
  c.shaping = {3.0, 4.0, 2.0, 0.01, 1.0, 1.0, 0.1};
  c.coasting = {0.2, 0.3, 36};
  return c;
}

template <class T, class Law>
GuidedSystem<T, Law, Formulation::mee> gto_geo_system(const Law& law) {
  GuidedSystem<T, Law, Formulation::mee> sys;
  sys.forces.gravity = {GravityModel{1.0, 0.0, {}}, 0};
  sys.law = law;
  sys.thrust_n = T(14.9);  // 14.9e-3 / 1 kg = 0.0149 canonical
  sys.mdot_kg_s = T(0.0031);
  sys.dry_mass_kg = T(0.1);
  sys.altitude_floor_km = 0.05;
  return sys;
}

struct Flight {
  Outcome outcome;
  double tof, mass;
  long segments;
};

/// The adaptive reference's largest step (TU): the adaptive engine finds an event where its
/// function has changed sign between two step ends, so a thrust arc shorter than a step (a coast
/// switch that grazes above its band) is stepped over. Measured on the 1e-2 m/s^2 transfer below:
/// unbounded steps give a time of flight of 48.29 TU at rtol 1e-10 and 48.54 at 1e-13 (it creeps
/// with the tolerance); steps of at most 0.005 TU (0.3 deg of GEO) give 50.7032 at both 1e-10 and
/// 1e-12, which the held scheme with 0.01 deg segments and the law at every stage reproduces
/// (50.709). With 0.02 TU: 48.81.
constexpr double kAdaptiveHmax = 0.005;
/// The error control's tolerance these tests fly with (ode::Settings::hold_tol).
constexpr double kHoldTol = 1e-6;
/// Held-scheme settings: segments of step_deg at most; the error control at kHoldTol unless
/// hold_tol is given (0: fixed segments of step_deg).
ode::Settings held(double step_deg, bool held_direction = true, bool locate = true, int substeps = 1,
                   double hold_tol = kHoldTol) {
  ode::Settings st;
  st.hold_step_rad = step_deg * rad_per_deg;
  st.hold_tol = hold_tol;
  st.hold_substeps = substeps;
  st.hold_direction = held_direction;
  st.locate_switches = locate;
  return st;
}

template <class Law>
Flight fly_gto_geo_held(const Law& law, const ode::Settings& st) {
  auto sys = gto_geo_system<double>(law);
  ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
  eng.start(0.0, sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0), 1000.0);
  eng.run();
  return {eng.outcome(), eng.t(), eng.y()[6], eng.steps()};
}

}  // namespace

TEST(HeldEngine, KeplerTimeInTrueLongitude) {
  // Coasting (no thrust) on the GTO of gto-geo-qlaw (e = 0.73): the elements must not move and
  // the time at which L has advanced is Kepler's. Source: Kepler's equation
  // (core/kepler/mean_anomaly.hpp) for the true anomaly at the end time. The scheme's error is
  // RK4's on dt/dL = p^1.5 / (sqrt(mu) w^2) with 5 deg steps; tolerance 1e-5 rad in L after three
  // revolutions (measured 4.3e-7), and p..k unchanged to 1e-13 (their rates are exactly 0).
  auto sys = gto_geo_system<double>(QLaw(gto_geo_config()));
  sys.thrust_n = 0.0;
  sys.mdot_kg_s = 0.0;
  const double period = two_pi * std::sqrt(std::pow(kGto0.a_km, 3) / 1.0);
  ode::Settings st;
  ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
  const auto y0 = sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
  const double t_end = 3.3 * period;
  eng.start(0.0, y0, t_end);
  eng.run();
  EXPECT_EQ(eng.outcome(), Outcome::time_limit);
  EXPECT_NEAR(eng.t(), t_end, 1e-12 * t_end);
  for (int q = 0; q < 5; ++q) EXPECT_NEAR(eng.y()[q], y0[q], 1e-13) << q;
  // the true longitude at t_end from Kepler's equation
  const double m0 = true_to_mean(kGto0.ta, kGto0.e);
  const double m1 = m0 + two_pi * 3.3;
  const double nu1 = mean_to_true(m1, kGto0.e);
  const double l1 = kGto0.raan + kGto0.argp + nu1;
  const double dl = std::remainder(eng.y()[5] - l1, two_pi);
  std::printf("Kepler: L error after 3.3 revolutions %.3e rad, %ld segments\n", dl, eng.steps());
  EXPECT_LT(std::abs(dl), 1e-5);
}

TEST(HeldEngine, FourthOrderInTheSegmentLength) {
  // The same coast with 10, 5 and 2.5 deg segments: RK4's error falls by 2^4 per halving
  // (band 12..20 for the two ratios).
  auto sys = gto_geo_system<double>(QLaw(gto_geo_config()));
  sys.thrust_n = 0.0;
  sys.mdot_kg_s = 0.0;
  const double period = two_pi * std::sqrt(std::pow(kGto0.a_km, 3) / 1.0);
  const auto y0 = sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
  const double m0 = true_to_mean(kGto0.ta, kGto0.e);
  const double l1 = kGto0.raan + kGto0.argp + mean_to_true(m0 + two_pi * 2.3, kGto0.e);
  double err[3];
  for (int j = 0; j < 3; ++j) {
    ode::Settings st;
    st.hold_step_rad = 10.0 / (1 << j) * rad_per_deg;
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
    eng.start(0.0, y0, 2.3 * period);
    eng.run();
    err[j] = std::abs(std::remainder(eng.y()[5] - l1, two_pi));
  }
  std::printf("order: errors %.3e %.3e %.3e, ratios %.2f %.2f\n", err[0], err[1], err[2], err[0] / err[1],
              err[1] / err[2]);
  EXPECT_GT(err[0] / err[1], 12.0);
  EXPECT_LT(err[0] / err[1], 20.0);
  EXPECT_GT(err[1] / err[2], 12.0);
  EXPECT_LT(err[1] / err[2], 20.0);
}

TEST(HeldEngine, GtoToGeoQLawConvergesToTheAdaptiveScheme) {
  // Reference: the same law flown by the adaptive scheme (DOP853 at 1e-10 on the Cartesian
  // state, the law at every stage, coasting switches as events with the 1e-3 band), flown here
  // with steps of at most kAdaptiveHmax (see there). The held scheme's only approximation is the
  // control's discretisation, so as the segment shrinks it must land on the adaptive flight: with
  // the law at each stage, 0.5 deg segments at most: final mass and time of flight within 0.1 %
  // (the guidance issue's tolerance; measured -0.012 % and +0.06 %).
  // The benchmark setting (segments of 2.5 deg at most, direction held, switches located) with
  // the error control at hold_tol = 1e-6: final mass and time of flight within 0.1 % (measured
  // -0.017 % and +0.05 %, 8,023 segments; before the second-order command, the coasting band and
  // the located switches of the error control: -0.026 % and +3.0 %; fixed 2.5 deg segments give
  // -0.22 % and -6 %). Fixed 5 deg segments (hold_tol = 0) are shown not to converge (propellant
  // exhausted in a limit cycle of the end game); with the error control the same 5 deg cap
  // converges within 0.1 % (measured mass -0.020 %, time of flight +0.02 %).
  auto csys = GuidedSystem<double, QLaw>();
  csys.forces.gravity = {GravityModel{1.0, 0.0, {}}, 0};
  csys.law = QLaw(gto_geo_config());
  csys.thrust_n = 14.9;
  csys.mdot_kg_s = 0.0031;
  csys.dry_mass_kg = 0.1;
  csys.altitude_floor_km = 0.05;
  ode::Settings as;
  as.rtol = as.atol = 1e-10;
  as.h_max = kAdaptiveHmax;
  ode::Engine<ode::Dop853, GuidedSystem<double, QLaw>, double> ref(csys, as);
  ref.start(0.0, csys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0), 1000.0);
  ref.run();
  ASSERT_EQ(ref.outcome(), Outcome::converged);
  const double tof_ref = ref.t(), m_ref = ref.y()[6];

  const Flight fine = fly_gto_geo_held(QLaw(gto_geo_config()), held(0.5, false, true));
  const Flight bench = fly_gto_geo_held(QLaw(gto_geo_config()), held(2.5, true, true));
  const Flight coarse = fly_gto_geo_held(QLaw(gto_geo_config()), held(5.0, true, true, 1, 0.0));
  const Flight coarse_ec = fly_gto_geo_held(QLaw(gto_geo_config()), held(5.0, true, true));
  std::printf("adaptive: tof %.3f TU, mass %.5f, %ld steps + %ld rejected\n", tof_ref, m_ref, ref.steps(),
              ref.rejected());
  for (const Flight* f : {&fine, &bench, &coarse, &coarse_ec})
    std::printf("held: %s, tof %.3f TU (%+.2f %%), mass %.5f (%+.3f %%), %ld segments\n",
                std::string(to_string(f->outcome)).c_str(), f->tof, 100 * (f->tof / tof_ref - 1), f->mass,
                100 * (f->mass / m_ref - 1), f->segments);
  EXPECT_EQ(fine.outcome, Outcome::converged);
  EXPECT_NEAR(fine.mass / m_ref, 1.0, 1e-3);
  EXPECT_NEAR(fine.tof / tof_ref, 1.0, 1e-3);
  EXPECT_EQ(bench.outcome, Outcome::converged);
  EXPECT_NEAR(bench.mass / m_ref, 1.0, 1e-3);
  EXPECT_NEAR(bench.tof / tof_ref, 1.0, 1e-3);
  EXPECT_EQ(coarse.outcome, Outcome::propellant_exhausted);
  EXPECT_EQ(coarse_ec.outcome, Outcome::converged);
  EXPECT_NEAR(coarse_ec.mass / m_ref, 1.0, 1e-3);
  EXPECT_NEAR(coarse_ec.tof / tof_ref, 1.0, 1e-3);
}

TEST(HeldEngine, DagGtoToGeoCase10) {
  // REFERENCES case 10 (Ruggiero et al., IEPC-2011-102): GTO 24396 km, e 0.7283, 7 deg to GEO
  // with 89 mN, Isp 1650 s, 367 kg: 49 +- 2 kg in under 105 days (the guidance issue's
  // tolerance, as in test_dag). Held scheme, 2.5 deg segments, direction held.
  DagParams p;
  p.mu_km3_s2 = kMu;
  p.initial = {24396.0, 0.7283, 7.0 * rad_per_deg, 1.0 * rad_per_deg, 1.0 * rad_per_deg, 1.0 * rad_per_deg};
  p.a_km = dag_target(42164.0, 20.0);
  p.e = dag_target(0.011, 5e-5);
  p.i_rad = dag_target(0.001 * rad_per_deg, 5e-3 * rad_per_deg);
  GuidedSystem<double, Dag, Formulation::mee> sys;
  sys.forces.gravity = {GravityModel{kMu, 6378.137, {}}, 0};
  sys.law = Dag(p);
  sys.thrust_n = 0.089;
  sys.mdot_kg_s = 0.089 / (1650.0 * g0_m_s2);
  sys.dry_mass_kg = 300.0;
  ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, held(2.5));
  eng.start(0.0, sys.initial_state(keplerian_to_cartesian(p.initial, kMu), 367.0), 200 * 86400.0);
  eng.run();
  std::printf("DAG case 10, held 2.5 deg: %s, %.3f kg in %.2f days, %ld segments\n",
              std::string(to_string(eng.outcome())).c_str(), 367.0 - eng.y()[6], eng.t() / 86400, eng.steps());
  EXPECT_EQ(eng.outcome(), Outcome::converged);
  EXPECT_NEAR(367.0 - eng.y()[6], 49.0, 2.0);
  EXPECT_LT(eng.t(), 105 * 86400.0);
}

TEST(HeldEngine, DagGtoGeoBenchmarkSettingConvergesAtEveryThrustLevel) {
  // The DAG benchmark of results/bench (the gto-geo-qlaw problem, targets a = 1, e = 0, i = 0
  // within 1e-3, unit weights, no coasting, efficiency-weighted blend, 2.5 deg held segments) at
  // 16 thrust levels over +-10 %. Checks: every case converges within 400 TU; the final osculating
  // elements, recomputed here by cartesian_to_keplerian (Vallado Algorithm 9), are within the
  // tolerances (1e-3, with 1e-12 for rounding); without coasting the thrust never stops, so the
  // propellant is exactly mdot x time of flight (closed form; 1e-12 relative for the sum of
  // segment masses). Fixed 2.5 deg segments (hold_tol = 0): this end game converges only because
  // a 2.5 deg segment can jump into the tolerance box; the continuous law circles the box (the
  // adaptive scheme stalls, core/guidance/README_dag.md), and so does the error-controlled held
  // scheme (measured: propellant exhausted at 290 TU), which follows the continuous law.
  DagParams p;
  p.mu_km3_s2 = 1.0;
  p.initial = kGto0;
  p.blend = DagBlend::efficiency_weighted;
  p.a_km = dag_target(1.0, 1e-3);
  p.e = dag_target(0.0, 1e-3);
  p.i_rad = dag_target(0.0, 1e-3);
  const ode::Settings st = held(2.5, true, true, 1, 0.0);
  double worst = 0.0, tof_sum = 0.0;
  for (int k = 0; k < 16; ++k) {
    auto sys = gto_geo_system<double>(Dag(p));
    sys.thrust_n = 14.9 * (1.0 + 0.1 * (2.0 * k / 15.0 - 1.0));
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
    eng.start(0.0, sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0), 400.0);
    eng.run();
    ASSERT_EQ(eng.outcome(), Outcome::converged) << "thrust level " << k;
    const Keplerian<double> kf = cartesian_to_keplerian(sys.cartesian(eng.y()), 1.0);
    EXPECT_LE(std::abs(kf.a_km - 1.0), 1e-3 + 1e-12) << k;
    EXPECT_LE(kf.e, 1e-3 + 1e-12) << k;
    EXPECT_LE(kf.i, 1e-3 + 1e-12) << k;
    const double expected = 0.0031 * eng.t();
    worst = std::max(worst, std::abs((1.0 - eng.y()[6]) / expected - 1.0));
    tof_sum += eng.t();
  }
  std::printf("DAG benchmark setting, 16 thrust levels: all converged, mean %.2f TU; propellant vs mdot x tof: %.1e\n",
              tof_sum / 16.0, worst);
  EXPECT_LT(worst, 1e-12);
}

TEST(HeldEngine, HighThrustEccentricTransferWithErrorControlAgreesWithTheAdaptiveScheme) {
  // gto-geo-qlaw with three times the thrust: 0.0447 canonical = 1.0e-2 m/s^2 at the start (GEO
  // gravity 0.2242 m/s^2), the top of the guidance issue's range, on the e = 0.73 GTO. Fixed
  // 2.5 deg segments (hold_tol = 0): a segment near apoapsis lasts long enough to move a by
  // several percent under one held command, and the flight never converges (measured: propellant
  // exhausted at 116 TU). With the error control (hold_tol = 1e-6): converged, final mass
  // within 0.1 % of the adaptive flight (stepped at most kAdaptiveHmax) in final mass, propellant
  // and time of flight (the guidance issue's tolerance; measured final mass -0.005 %, propellant
  // +0.024 %, time of flight +0.05 %, 6,225 segments). Before the coasting band, the located
  // switches and the second-order command of the error control: time of flight +11.3 % against
  // the unbounded-step adaptive flight, +6.5 % against this one.
  auto csys = GuidedSystem<double, QLaw>();
  csys.forces.gravity = {GravityModel{1.0, 0.0, {}}, 0};
  csys.law = QLaw(gto_geo_config());
  csys.thrust_n = 3.0 * 14.9;
  csys.mdot_kg_s = 3.0 * 0.0031;
  csys.dry_mass_kg = 0.1;
  csys.altitude_floor_km = 0.05;
  ode::Settings as;
  as.rtol = as.atol = 1e-10;
  as.h_max = kAdaptiveHmax;
  ode::Engine<ode::Dop853, GuidedSystem<double, QLaw>, double> ref(csys, as);
  ref.start(0.0, csys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0), 1000.0);
  ref.run();
  ASSERT_EQ(ref.outcome(), Outcome::converged);
  auto fly = [&](const ode::Settings& st) {
    auto sys = gto_geo_system<double>(QLaw(gto_geo_config()));
    sys.thrust_n = 3.0 * 14.9;
    sys.mdot_kg_s = 3.0 * 0.0031;
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
    eng.start(0.0, sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0), 1000.0);
    eng.run();
    return Flight{eng.outcome(), eng.t(), eng.y()[6], eng.steps()};
  };
  const Flight fixed = fly(held(2.5, true, true, 1, 0.0));
  const Flight ec = fly(held(2.5));
  const double p_ref = 1.0 - ref.y()[6];
  std::printf("3x thrust: adaptive tof %.3f TU, propellant %.5f\n", ref.t(), p_ref);
  for (const Flight* f : {&fixed, &ec})
    std::printf("  held: %s, tof %.3f TU (%+.2f %%), propellant %.5f (%+.3f %%), %ld segments\n",
                std::string(to_string(f->outcome)).c_str(), f->tof, 100 * (f->tof / ref.t() - 1), 1.0 - f->mass,
                100 * ((1.0 - f->mass) / p_ref - 1), f->segments);
  EXPECT_EQ(fixed.outcome, Outcome::propellant_exhausted);
  ASSERT_EQ(ec.outcome, Outcome::converged);
  EXPECT_NEAR((1.0 - ec.mass) / p_ref, 1.0, 1e-3);
  EXPECT_NEAR(ec.mass / ref.y()[6], 1.0, 1e-3);
  EXPECT_NEAR(ec.tof / ref.t(), 1.0, 1e-3);
}

TEST(HeldEngine, EmptyTankAndTargetAreLocatedInsideASegment) {
  // Tangential thrust from a 24396 km circle (REFERENCES case 10's spacecraft: 89 mN, Isp
  // 1650 s), so the thrust never stops and the mass flow is constant.
  // (1) A tank of 1 kg: it is empty at t = 1 kg / mdot exactly (closed form), which falls inside
  // a segment; the lane ends there with the dry mass (tolerances: 1e-9 kg, 1e-9 relative in time;
  // before the exact stop the lane burned to the end of the segment: measured 0.0012 kg past the
  // tank, 219 s late, with 2.5 deg segments).
  // (2) A target a = 25000 km: the flight ends where vis-viva's a equals the target (the law's
  // convergence function, located within 1e-13 of a segment: tolerance 1e-6 km; before: up to one
  // segment's change of a, measured 0.64 km past the target).
  auto make = [](double a_target_km) {
    GuidedSystem<double, TangentialLaw, Formulation::mee> sys;
    sys.forces.gravity = {GravityModel{kMu, 6378.137, {}}, 0};
    sys.law = TangentialLaw(kMu, a_target_km, 1.0);
    sys.thrust_n = 0.089;
    sys.mdot_kg_s = 0.089 / (1650.0 * g0_m_s2);
    return sys;
  };
  const double v0 = std::sqrt(kMu / 24396.0);
  const CartesianState<double> c0{{24396.0, 0, 0}, {0, v0, 0}};
  {
    auto sys = make(42164.0);
    sys.dry_mass_kg = 366.0;
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, held(2.5));
    eng.start(0.0, sys.initial_state(c0, 367.0), 400 * 86400.0);
    eng.run();
    const double t_empty = 1.0 / sys.mdot_kg_s;
    std::printf("tank: %s at %.6f s (closed form %.6f s), mass %.12f kg (dry 366)\n",
                std::string(to_string(eng.outcome())).c_str(), eng.t(), t_empty, eng.y()[6]);
    EXPECT_EQ(eng.outcome(), Outcome::propellant_exhausted);
    EXPECT_NEAR(eng.y()[6], 366.0, 1e-9);
    EXPECT_NEAR(eng.t() / t_empty, 1.0, 1e-9);
  }
  {
    auto sys = make(25000.0);
    sys.dry_mass_kg = 300.0;
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, held(2.5));
    eng.start(0.0, sys.initial_state(c0, 367.0), 400 * 86400.0);
    eng.run();
    const CartesianState<double> s = sys.cartesian(eng.y());
    const double a = 1.0 / (2.0 / norm(s.r_km) - norm2(s.v_km_s) / kMu);
    std::printf("target a: %s, a = %.9f km (target 25000)\n", std::string(to_string(eng.outcome())).c_str(), a);
    EXPECT_EQ(eng.outcome(), Outcome::converged);
    EXPECT_NEAR(a, 25000.0, 1e-6);
  }
}

TEST(HeldEngine, EscapeIsATerminalEventLocatedAtZeroEnergy) {
  // Tangential thrust at 1 m/s^2 (89 N on 89 kg) from a 7000 km circle with an unreachable target
  // (a = 1e9 km): the orbit opens until it is a parabola. The lane must end Outcome::escaped where
  // the specific energy v^2/2 - mu/r crosses 0 (vis-viva; located to 1e-9 of mu/r), not as a
  // non-finite state (before the escape event: non_finite at t = 22,521 s, measured). With an escape radius of 30,000
  // km a 0.089 N spiral from 24,396 km ends escaped at r = 30,000 km (1e-6 km). A hyperbolic start ends escaped at once
  // (energy > 0).
  auto make = [](double thrust_n, double mass_kg) {
    GuidedSystem<double, TangentialLaw, Formulation::mee> sys;
    sys.forces.gravity = {GravityModel{kMu, 6378.137, {}}, 0};
    sys.law = TangentialLaw(kMu, 1e9, 1.0);
    sys.thrust_n = thrust_n;
    sys.mdot_kg_s = thrust_n / (3000.0 * g0_m_s2);
    sys.dry_mass_kg = 0.1 * mass_kg;
    return sys;
  };
  {
    auto sys = make(89.0, 89.0);
    const double v0 = std::sqrt(kMu / 7000.0);
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, held(2.5));
    eng.start(0.0, sys.initial_state(CartesianState<double>{{7000.0, 0, 0}, {0, v0, 0}}, 89.0), 86400.0);
    eng.run();
    const CartesianState<double> s = sys.cartesian(eng.y());
    const double r = norm(s.r_km), energy = 0.5 * norm2(s.v_km_s) - kMu / r;
    std::printf("escape: %s at %.3f s, r %.1f km, energy %.3e (mu/r %.3e)\n",
                std::string(to_string(eng.outcome())).c_str(), eng.t(), r, energy, kMu / r);
    EXPECT_EQ(eng.outcome(), Outcome::escaped);
    EXPECT_LE(std::abs(energy), 1e-9 * kMu / r);
  }
  {
    auto sys = make(0.089, 367.0);
    ode::Settings st = held(2.5);
    st.escape_radius_km = 30000.0;
    const double v0 = std::sqrt(kMu / 24396.0);
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
    eng.start(0.0, sys.initial_state(CartesianState<double>{{24396.0, 0, 0}, {0, v0, 0}}, 367.0), 400 * 86400.0);
    eng.run();
    const double r = norm(sys.cartesian(eng.y()).r_km);
    std::printf("escape radius: %s at %.1f d, r = %.9f km\n", std::string(to_string(eng.outcome())).c_str(),
                eng.t() / 86400, r);
    EXPECT_EQ(eng.outcome(), Outcome::escaped);
    EXPECT_NEAR(r, 30000.0, 1e-6);
  }
  {
    auto sys = make(0.089, 367.0);
    const double v_hyp = 1.1 * std::sqrt(2.0 * kMu / 7000.0);
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, held(2.5));
    eng.start(0.0, sys.initial_state(CartesianState<double>{{7000.0, 0, 0}, {0, v_hyp, 0}}, 367.0), 86400.0);
    EXPECT_EQ(eng.outcome(), Outcome::escaped);
    EXPECT_FALSE(eng.any_active());
  }
}

TEST(HeldEngine, TangentialSpiralMatchesEdelbaum) {
  // Tangential thrust from a circle (REFERENCES case 10's spacecraft, 24396 -> 42164 km): the
  // delta-v of the spiral is v0 - v1 (Edelbaum's coplanar value) within 1 %, never below it
  // (as test_guided_system's adaptive flight). Held direction: tangential at the segment start.
  GuidedSystem<double, TangentialLaw, Formulation::mee> sys;
  sys.forces.gravity = {GravityModel{kMu, 6378.137, {}}, 0};
  sys.law = TangentialLaw(kMu, 42164.0, 1.0);
  sys.thrust_n = 0.089;
  sys.mdot_kg_s = 0.089 / (1650.0 * g0_m_s2);
  sys.dry_mass_kg = 300.0;
  const double v0 = std::sqrt(kMu / 24396.0);
  const CartesianState<double> c0{{24396.0, 0, 0}, {0, v0, 0}};
  ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, held(2.5));
  eng.start(0.0, sys.initial_state(c0, 367.0), 400 * 86400.0);
  eng.run();
  const double dv = 1650.0 * g0_m_s2 * std::log(367.0 / eng.y()[6]) * 1e-3;
  const double edel = edelbaum_dv(kMu, 24396.0, 42164.0, 0.0);
  std::printf("tangential spiral (held): %s, dv %.5f km/s (Edelbaum %.5f)\n",
              std::string(to_string(eng.outcome())).c_str(), dv, edel);
  EXPECT_EQ(eng.outcome(), Outcome::converged);
  EXPECT_NEAR(dv / edel, 1.0, 0.01);
  EXPECT_GE(dv, edel * (1.0 - 1e-3));
}

namespace {
/// Case k of a small gto-geo batch: thrust 14.9 +- 10 % (golden-ratio sequence), its own end
/// time, so that lanes finish at different times and are refilled.
double thrust_case(std::size_t k) {
  const double u = std::fmod(0.5 + 0.6180339887498949 * double(k), 1.0);
  return 14.9 * (1.0 + 0.1 * (2.0 * u - 1.0));
}
template <class T>
std::vector<batch::CaseResult<7>> gto_geo_batch(std::size_t n, int threads, std::size_t block, bool reverse,
                                                const ode::Settings& st) {
  const auto proto = gto_geo_system<T>(QLaw(gto_geo_config()));
  const auto y0 = proto.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
  std::vector<batch::CaseResult<7>> out;
  batch::run<ode::HeldLongitude<ode::Rk4>>(n, proto,
                                           [&](GuidedSystem<T, QLaw, Formulation::mee>& sys, int l, std::size_t i) {
                                             const std::size_t k = reverse ? n - 1 - i : i;
                                             set_lane(sys.thrust_n, l, thrust_case(k));
                                             return batch::CaseStart<7>{0.0, y0, 20.0 + 7.0 * double(k % 5), 0.0};
                                           },
                                           st, out, {threads, block});
  if (reverse) std::reverse(out.begin(), out.end());
  return out;
}
}  // namespace

TEST(HeldEngine, SimdLanesAndBatchEqualScalarRunsWhateverThreadsAndOrder) {
  // Determinism (the batch-engine issue): each case's result through the SIMD batch engine equals
  // the same case flown alone by a scalar engine, bit for bit, with 1 or 2 threads, any block size
  // and the cases in reverse order. Cases end at the time limit mid-transfer (20-48 TU), so that
  // lanes are refilled at different times; switches are located in many segments.
  const ode::Settings st = held(2.5);
  const std::size_t n = 24;
  const auto a = gto_geo_batch<dvec>(n, 1, 0, false, st);
  const auto b = gto_geo_batch<dvec>(n, 2, 8, false, st);
  const auto c = gto_geo_batch<dvec>(n, 2, 0, true, st);
  for (std::size_t k = 0; k < n; ++k) {
    auto sys = gto_geo_system<double>(QLaw(gto_geo_config()));
    sys.thrust_n = thrust_case(k);
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
    eng.start(0.0, sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0), 20.0 + 7.0 * double(k % 5));
    eng.run();
    EXPECT_EQ(a[k].outcome, eng.outcome()) << k;
    EXPECT_EQ(a[k].steps, eng.steps()) << k;
    EXPECT_EQ(a[k].t_s, eng.t()) << k;
    for (int q = 0; q < 7; ++q) {
      EXPECT_EQ(a[k].y[q], eng.y()[q]) << k << " " << q;
      EXPECT_EQ(b[k].y[q], a[k].y[q]) << k << " " << q;
      EXPECT_EQ(c[k].y[q], a[k].y[q]) << k << " " << q;
    }
    EXPECT_EQ(a[k].outcome, Outcome::time_limit) << k;
    EXPECT_NEAR(a[k].t_s, 20.0 + 7.0 * double(k % 5), 1e-10) << k;
  }
}

TEST(HeldEngine, PerLaneLawParametersEqualScalarFlightsOfEachLaw) {
  // Many weight sets on one SIMD pack (GuidedSystem::set_law_lane): each lane's flight must be,
  // bit for bit, the flight of a scalar system whose law has that lane's weights, thresholds (and
  // for the DAG initial elements) - lanes are independent (batch-engine issue). Q-law: four weight
  // sets and coasting thresholds; DAG: four weight sets, thresholds and starts. Full transfers
  // (to convergence) on the 2.5 deg held scheme, through the batch engine on 2 threads: the
  // Q-law with the error control (lanes reject different segments), the DAG on fixed segments
  // (its benchmark setting, see DagGtoGeoBenchmarkSettingConvergesAtEveryThrustLevel).
  const ode::Settings st_q = held(2.5);
  const ode::Settings st_d = held(2.5, true, true, 1, 0.0);
  auto qcfg = [](int k) {
    QLawConfig c = gto_geo_config();
    c.weights = {3.0 - 0.4 * k, 1.0 + 0.3 * k, 1.0, 1.0 + 0.2 * k, 1.0};
    c.coasting.eta_abs = 0.2 + 0.05 * k;
    c.coasting.eta_rel = 0.3 - 0.05 * k;
    return c;
  };
  auto dparams = [](int k) {
    DagParams p;
    p.mu_km3_s2 = 1.0;
    p.initial = kGto0;
    p.initial.a_km = kGto0.a_km * (1.0 + 0.05 * k);  // a different start of the adaptive ratios
    p.blend = DagBlend::efficiency_weighted;
    p.a_km = dag_target(1.0, 1e-3, 1.0 + 0.5 * k, 0.05 * k);
    p.e = dag_target(0.0, 1e-3, 1.0, 0.05 * k);
    p.i_rad = dag_target(0.0, 1e-3, 2.0 - 0.3 * k, 0.02 + 0.05 * k);
    return p;
  };
  const std::size_t n = 8;
  const auto y0 = gto_geo_system<double>(QLaw(gto_geo_config())).initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
  auto check = [&](auto proto_law, auto make_law, const char* name, const ode::Settings& st) {
    using Law = decltype(proto_law);
    auto proto = gto_geo_system<dvec>(proto_law);
    std::vector<batch::CaseResult<7>> out;
    batch::run<ode::HeldLongitude<ode::Rk4>>(n, proto,
                                             [&](GuidedSystem<dvec, Law, Formulation::mee>& sys, int l, std::size_t k) {
                                               sys.set_law_lane(l, make_law(int(k % 4)));
                                               return batch::CaseStart<7>{0.0, y0, 400.0, 0.0};
                                             },
                                             st, out, {2, 0});
    for (std::size_t k = 0; k < n; ++k) {
      auto sys = gto_geo_system<double>(make_law(int(k % 4)));
      ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
      eng.start(0.0, y0, 400.0);
      eng.run();
      std::printf("%s lane set %zu: %s at %.4f TU, mass %.5f\n", name, k % 4,
                  std::string(to_string(out[k].outcome)).c_str(), out[k].t_s, out[k].y[6]);
      EXPECT_EQ(out[k].outcome, Outcome::converged) << name << " " << k;
      EXPECT_EQ(out[k].outcome, eng.outcome()) << name << " " << k;
      EXPECT_EQ(out[k].steps, eng.steps()) << name << " " << k;
      EXPECT_EQ(out[k].t_s, eng.t()) << name << " " << k;
      for (int q = 0; q < 7; ++q) EXPECT_EQ(out[k].y[q], eng.y()[q]) << name << " " << k << " " << q;
    }
  };
  check(
      QLaw(gto_geo_config()), [&](int k) { return QLaw(qcfg(k)); }, "Q-law", st_q);
  check(
      Dag(dparams(1)), [&](int k) { return Dag(dparams(k)); }, "DAG", st_d);

  // A lane may vary values, not what the law targets or how it is set up: InputError naming it.
  auto qs = gto_geo_system<dvec>(QLaw(gto_geo_config()));
  QLawConfig free_f = gto_geo_config();
  free_f.weights[1] = 0.0;
  EXPECT_THROW(qs.set_law_lane(1, QLaw(free_f)), InputError);
  QLawConfig other_target = gto_geo_config();
  other_target.target.a_km = 1.1;
  EXPECT_THROW(qs.set_law_lane(1, QLaw(other_target)), InputError);
  auto ds = gto_geo_system<dvec>(Dag(dparams(1)));
  DagParams no_thresholds = dparams(1);
  no_thresholds.a_km.eta_min = no_thresholds.e.eta_min = no_thresholds.i_rad.eta_min = 0.0;
  EXPECT_THROW(ds.set_law_lane(0, Dag(no_thresholds)), InputError);
  DagParams other_tol = dparams(1);
  other_tol.e.tol = 2e-3;
  EXPECT_THROW(ds.set_law_lane(0, Dag(other_tol)), InputError);
}

TEST(HeldEngine, NonFiniteLaneEndsAndDisturbsNoOther) {
  // A lane whose thrust is NaN ends with Outcome::non_finite at its last good state (here its
  // start: the first segment is already NaN); the other lanes fly exactly as alone.
  auto sys = gto_geo_system<dvec>(QLaw(gto_geo_config()));
  set_lane(sys.thrust_n, 2, std::nan(""));
  ode::HeldEngine<ode::Rk4, decltype(sys), dvec> eng(sys, held(2.5));
  const auto y0 = sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
  eng.start(0.0, y0, 30.0);
  eng.run();
  auto ssys = gto_geo_system<double>(QLaw(gto_geo_config()));
  ode::HeldEngine<ode::Rk4, decltype(ssys), double> alone(ssys, held(2.5));
  alone.start(0.0, y0, 30.0);
  alone.run();
  for (int l = 0; l < width_v<dvec>; ++l) {
    if (l == 2) {
      EXPECT_EQ(eng.outcome(l), Outcome::non_finite);
      EXPECT_EQ(lane(eng.y()[0], l), y0[0]);
      continue;
    }
    EXPECT_EQ(eng.outcome(l), Outcome::time_limit);
    EXPECT_EQ(lane(eng.y()[6], l), alone.y()[6]);
    EXPECT_EQ(lane(eng.y()[0], l), alone.y()[0]);
  }
}

TEST(HeldEngine, NothingIsAllocatedInsideAStep) {
  // After construction and prime, stepping (located switches and the shortened last segment
  // included) must not touch the heap.
  auto sys = gto_geo_system<dvec>(QLaw(gto_geo_config()));
  ode::HeldEngine<ode::Rk4, decltype(sys), dvec> eng(sys, held(2.5));
  eng.start(0.0, sys.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0), 40.0);
  const long before = g_allocations.load();
  long steps = 0;
  while (eng.any_active()) {
    eng.step();
    ++steps;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(steps, 100);
  EXPECT_EQ(eng.outcome(0), Outcome::time_limit);
}

TEST(HeldEngine, BadSettingsAreClearErrors) {
  auto sys = gto_geo_system<double>(QLaw(gto_geo_config()));
  ode::Settings st;
  st.hold_step_rad = 0.5;
  try {
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, st);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hold_step_rad"), std::string::npos) << e.what();
  }
  ode::Settings neg;
  neg.hold_tol = -1e-7;
  try {
    ode::HeldEngine<ode::Rk4, decltype(sys), double> eng(sys, neg);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hold_tol"), std::string::npos) << e.what();
  }
}

TEST(HeldEngine, BatchRecordsSamplesWithTheHeldThrottle) {
  // Sampled output through the batch engine: samples every 0.5 TU from the segments' cubic
  // Hermite in time, the throttle of the segment flown (coast arcs appear as 0), the end state
  // last; recording does not change the result (bit for bit).
  const auto proto = gto_geo_system<dvec>(QLaw(gto_geo_config()));
  const auto y0 = proto.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
  auto load = [&](GuidedSystem<dvec, QLaw, Formulation::mee>& sys, int l, std::size_t k) {
    set_lane(sys.thrust_n, l, thrust_case(k));
    return batch::CaseStart<7>{0.0, y0, 30.0, 0.0};
  };
  std::vector<batch::CaseResult<7>> plain, rec;
  batch::run<ode::HeldLongitude<ode::Rk4>>(6, proto, load, held(2.5), plain, {1, 0});
  batch::run<ode::HeldLongitude<ode::Rk4>>(6, proto, load, held(2.5), rec, {1, 0, 0.5});
  for (std::size_t k = 0; k < 6; ++k) {
    for (int q = 0; q < 7; ++q) EXPECT_EQ(rec[k].y[q], plain[k].y[q]);
    const auto& s = rec[k].samples;
    ASSERT_EQ(s.size(), 61u) << k;  // t = 0, 0.5, ..., 29.5 (60) and the end point 30
    int coast = 0;
    for (std::size_t j = 1; j < s.size(); ++j) {
      EXPECT_GT(s[j].t_s, s[j - 1].t_s);
      EXPECT_LE(s[j].y[6], s[j - 1].y[6]);  // the mass never grows
      EXPECT_TRUE(s[j].throttle == 0.0 || s[j].throttle == 1.0);
      coast += s[j].throttle == 0.0;
    }
    EXPECT_GT(coast, 0) << k;  // the Q-law coasts near apoapsis in the first 30 TU
    EXPECT_EQ(s.back().y[0], rec[k].y[0]);
    // a sample inside a segment lies on the flight: L increases monotonically through it
    for (std::size_t j = 1; j < s.size(); ++j) EXPECT_GT(s[j].y[5], s[j - 1].y[5]);
  }
}
