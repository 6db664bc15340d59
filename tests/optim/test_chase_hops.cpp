// The chase hop problem (optim/chase/chase_hops.hpp): the two-impulse CW rendezvous against its
// closed form, abort safety checked independently on the nonlinear propagation, reproducibility.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/propagation/propagate.hpp"
#include "core/errors/input_error.hpp"
#include "optim/chase/chase_hops.hpp"

using namespace lotus;
using namespace lotus::optim;

namespace {

constexpr double kMu = 398600.4415, kRe = 6378.1363, kJ2 = 1.08262668355315e-3;

ForceModel two_body() {
  ForceModel fm;
  fm.gravity = {GravityModel{kMu, kRe, {0, 0, kJ2, 0, 0, 0, 0}}, 0};
  return fm;
}
ForceModel j2_drag(double area_m2) {
  ForceModel fm = two_body();
  fm.gravity.n_max = 2;
  fm.atmosphere = AtmosphereModel::exponential;
  fm.drag_area_m2 = area_m2;
  return fm;
}

/// The debris of the mission (Sah et al. 2021, Table 1): a circle of a = 7046.14 km at 98.3 deg.
ChaseStart start(const ForceModel& chaser, const ForceModel& target) {
  ChaseStart s;
  s.flight.chaser_forces = chaser;
  s.flight.target_forces = target;
  s.flight.settings.rtol = 1e-12;
  s.flight.settings.atol = 1e-12;
  s.target =
      keplerian_to_cartesian(Keplerian<double>{7046.14, 0.0, 98.3 * std::numbers::pi / 180, 2.45, 0.0, 0.5}, kMu);
  s.target_mass_kg = 20.0;
  s.chaser_mass_kg = 19.0;
  s.mu_km3_s2 = kMu;
  return s;
}

/// The independent check: the plan re-flown with core's propagate() (chaser and debris apart, DOP853
/// restarted every sample_s), the recorded burns applied in the debris's RIC frame; returns the
/// least distance of each outside hop's one-day free drift and the final relative state.
struct Replay {
  std::vector<double> abort_min_m;
  RelativeState<double> final_m;
};
Replay replay(const ChaseStart& st, const ChasePlan& plan, double sample_s) {
  ode::Settings set = st.flight.settings;
  OrbitSystem<double> cs, ts;
  cs.forces = st.flight.chaser_forces;
  ts.forces = st.flight.target_forces;
  auto y_of = [](const CartesianState<double>& s, double m) {
    return std::array<double, 7>{s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z, m};
  };
  auto fly = [&](const OrbitSystem<double>& sys, std::array<double, 7> y, double t0, double t1) {
    return propagate(sys, y, t0, t1, Method::dop853, set).y;
  };
  auto rel = [](const std::array<double, 7>& c, const std::array<double, 7>& t) {
    const RelativeState<double> r =
        relative_ric(Vec3<double>{t[0], t[1], t[2]}, {t[3], t[4], t[5]}, {c[0], c[1], c[2]}, {c[3], c[4], c[5]});
    return RelativeState<double>{r.pos_ric * 1e3, r.vel_ric * 1e3};
  };
  auto burn = [](std::array<double, 7>& c, const std::array<double, 7>& t, const Vec3<double>& dv_ric_m_s) {
    const Vec3<double> dv = ric_to_inertial(ric_basis(Vec3<double>{t[0], t[1], t[2]}, {t[3], t[4], t[5]}), dv_ric_m_s);
    c[3] += dv.x * 1e-3;
    c[4] += dv.y * 1e-3;
    c[5] += dv.z * 1e-3;
  };
  const Vec3<double> e = approach_axis(plan.config.approach);
  std::array<double, 7> t = y_of(st.target, st.target_mass_kg);
  std::array<double, 7> c = y_of(at_rest_relative(st.target, plan.hold_m[0] * e), st.chaser_mass_kg);
  double now = st.t_s;
  Replay out;
  for (const HopRecord& h : plan.hops) {
    burn(c, t, h.dv_ric_m_s);
    if (!h.inside && plan.settings.keep_out_m > 0.0) {
      std::array<double, 7> cd = c, td = t;
      double d = norm(rel(cd, td).pos_ric);
      const double end = now + h.duration_s + plan.settings.abort_horizon_s;
      for (double tt = now; tt < end;) {
        const double next = std::min(tt + sample_s, end);
        cd = fly(cs, cd, tt, next);
        td = fly(ts, td, tt, next);
        d = std::min(d, norm(rel(cd, td).pos_ric));
        tt = next;
      }
      out.abort_min_m.push_back(d);
    }
    c = fly(cs, c, now, now + h.duration_s);
    t = fly(ts, t, now, now + h.duration_s);
    now += h.duration_s;
  }
  const RelativeState<double> r = rel(c, t);
  burn(c, t, -1.0 * r.vel_ric);
  out.final_m = rel(c, t);
  return out;
}

}  // namespace

// The two-impulse CW rendezvous in closed form (Clohessy & Wiltshire 1960; Vallado, Fundamentals
// of Astrodynamics and Applications, 4th ed., sec. 6.8): from rest at y0 on V-bar to rest at y1 in
// t, the CW matrix inverted gives v0 = (-2n(1-c) dy, n s dy) / (8(1-c) - 3 n t s) (c, s of n t,
// dy = y1 - y0) and the arrival velocity (c vx + 2 s vy, -2 s vx + (4c - 3) vy). In the CW limit
// (100 m -> 10 m behind a circular two-body orbit, no keep-out sphere) the least propellant for
// a time bound of 0.3 orbits is the closed form's at that time (the cost falls with t below one
// orbit): the optimiser's time must sit at the bound and its flown delta-v on the closed form.
TEST(ChaseHops, TwoImpulseCwRendezvousMatchesClosedForm) {
  const ChaseStart st = start(two_body(), two_body());
  const double a = 7046.14, n = std::sqrt(kMu / (a * a * a)), period = two_pi / n;
  ChaseSettings s;
  s.start_m = 100.0;
  s.final_m = 10.0;
  s.keep_out_m = 0.0;
  s.max_time_s = 0.3 * period;
  const ChasePlan p = solve_chase(st, {Approach::vbar_behind, 1, 0}, s);
  ASSERT_TRUE(p.accepted()) << p.message;
  ASSERT_EQ(p.hops.size(), 1u);
  const double t = p.duration_s[0];
  const double c = std::cos(n * t), sn = std::sin(n * t), dy = -10.0 - (-100.0);
  const double den = 8.0 * (1.0 - c) - 3.0 * n * t * sn;
  const double vx = -2.0 * n * (1.0 - c) * dy / den, vy = n * sn * dy / den;
  const double dv_closed =
      std::hypot(vx, vy) + std::hypot(c * vx + 2.0 * sn * vy, -2.0 * sn * vx + (4.0 * c - 3.0) * vy);
  std::printf("time %.6f orbits (bound 0.3); dv flown %.9f m/s, CW problem %.9f, closed form %.9f (rel. %.2e)\n",
              t / period, p.dv_m_s, p.dv_cw_m_s, dv_closed, p.dv_m_s / dv_closed - 1.0);
  RecordProperty("dv_flown_m_s", std::to_string(p.dv_m_s));
  RecordProperty("dv_closed_form_m_s", std::to_string(dv_closed));
  // The time bound is active: Ipopt's constraint tolerance 1e-4 of an orbit.
  EXPECT_NEAR(t / period, 0.3, 1e-4);
  // CW against the nonlinear flight at 100 m: the neglected terms are of order rho / r = 1.4e-5
  // (Vallado sec. 6.8): 1e-4 relative.
  EXPECT_NEAR(p.dv_m_s / dv_closed, 1.0, 1e-4);
  // The CW problem's own objective is the closed form to the smoothing (1e-6 m/s per burn).
  EXPECT_NEAR(p.dv_cw_m_s, dv_closed, 3e-6);
}

// Abort safety honoured on the nonlinear propagation: J2 and exponential drag, the chaser
// (0.06 m^2, 19 kg) and the debris (0.25 m^2, 20 kg) drifting apart by differential drag; from
// 1 km behind on V-bar, two hops outside the 200 m sphere and two inside. Every outside hop's
// one-day free drift, re-flown independently (core's propagate, each body alone, restarted every
// 2 s), stays at least 200 m from the debris (less 5 cm: the replay and the optimiser's pair
// flight are two integrations of the same model, which agree to millimetres over the day); the
// final state is in the mission's box (1 cm, 1 mm/s).
TEST(ChaseHops, AbortSafetyHoldsOnTheNonlinearPropagation) {
  const ChaseStart st = start(j2_drag(0.06), j2_drag(0.25));
  ChaseSettings s;
  const ChasePlan p = solve_chase(st, {Approach::vbar_behind, 2, 2}, s);
  ASSERT_TRUE(p.accepted()) << p.message;
  const Replay r = replay(st, p, 2.0);
  ASSERT_EQ(r.abort_min_m.size(), 2u);
  for (std::size_t k = 0; k < r.abort_min_m.size(); ++k) {
    std::printf("hop %zu (%.1f -> %.1f m, %.3f orbits): free drift min %.3f m (optimiser's %.3f m, CW %.3f m)\n", k + 1,
                p.hops[k].from_m, p.hops[k].to_m, p.hops[k].duration_s / p.period_s, r.abort_min_m[k],
                p.hops[k].abort_min_m, p.hops[k].abort_min_cw_m);
    EXPECT_GE(r.abort_min_m[k], s.keep_out_m - 0.05);
  }
  const Vec3<double> fp = r.final_m.pos_ric;
  std::printf("final RIC (%.5f, %.5f, %.5f) m, speed %.2e m/s; dv %.4f m/s in %.2f h\n", fp.x, fp.y, fp.z,
              norm(r.final_m.vel_ric), p.dv_m_s, p.time_s / 3600.0);
  EXPECT_NEAR(fp.y, -1.0, 0.01);  // the box: 1 m in-track (behind), 1 cm
  EXPECT_LE(std::hypot(fp.x, fp.z), 0.01);
  EXPECT_LE(norm(r.final_m.vel_ric), 1e-3);
}

// The constraint matters: the plan optimised without the day of drift (abort_horizon_s = 0, only
// the hop itself kept outside) is cheaper and its one-day drift enters the sphere.
TEST(ChaseHops, WithoutTheAbortHorizonTheDriftEntersTheSphere) {
  const ChaseStart st = start(j2_drag(0.06), j2_drag(0.25));
  ChaseSettings s;
  s.abort_horizon_s = 0.0;
  const ChasePlan loose = solve_chase(st, {Approach::vbar_behind, 2, 2}, s);
  ASSERT_TRUE(loose.accepted()) << loose.message;
  ChaseSettings full;
  const ChasePlan check = fly_chase_plan(st, loose.config, full, loose.hold_m, loose.duration_s);
  double worst = 1e300;
  for (const HopRecord& h : check.hops)
    if (!h.inside) worst = std::min(worst, h.abort_min_m);
  std::printf("no horizon: dv %.4f m/s; its one-day drift comes to %.2f m\n", loose.dv_m_s, worst);
  EXPECT_LT(worst, full.keep_out_m);
}

// Seeded runs are reproducible: the solver has no random draw; two solves give the same bits.
TEST(ChaseHops, RepeatedSolvesAreBitIdentical) {
  const ChaseStart st = start(j2_drag(0.06), j2_drag(0.25));
  const ChasePlan a = solve_chase(st, {Approach::rbar_below, 1, 2}, {});
  const ChasePlan b = solve_chase(st, {Approach::rbar_below, 1, 2}, {});
  EXPECT_EQ(a.dv_m_s, b.dv_m_s);
  EXPECT_EQ(a.hold_m, b.hold_m);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.iterations, b.iterations);
}

// Bad settings are InputErrors naming the field.
TEST(ChaseHops, BadSettingsNameTheField) {
  const ChaseStart st = start(two_body(), two_body());
  ChaseSettings s;
  s.keep_out_m = 5000.0;
  try {
    solve_chase(st, {Approach::vbar_behind, 1, 1}, s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keep_out_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_approach("vbar", "test"), InputError);
}

// The CW drift with a constant in-track acceleration f (the abort constraint's model): the closed
// form (particular solution x = (2f/n^2)(nt - sin nt), y = (f/n^2)(4(1 - cos nt) - 3/2 n^2 t^2)
// added to the CW free motion) against the CW equations x'' = 3n^2 x + 2n y', y'' = -2n x' + f,
// z'' = -n^2 z integrated by classical RK4 at 0.5 s (global error ~1e-9 m here), its least
// distance over a day found on a 0.5 s grid: the closed form's minimum within 1 mm.
TEST(ChaseHops, ForcedCwDriftMinimumMatchesIntegratedEquations) {
  const double a = 7046.14, n = std::sqrt(kMu / (a * a * a));
  const double f = 3.1e-8;  // m/s^2, the scenario's differential drag (results/mission_fronts)
  // A slow drift towards the debris from 900 m behind (secular rate -3 vy0 = 9 mm/s), which f slows.
  const Vec3<double> r0{0.0, -900.0, 5.0}, v0{0.0, -0.003, -0.001};
  const double span = 86400.0, h = 0.5;
  auto acc = [&](const std::array<double, 6>& y) {
    return std::array<double, 6>{y[3], y[4], y[5], 3 * n * n * y[0] + 2 * n * y[4], -2 * n * y[3] + f, -n * n * y[2]};
  };
  std::array<double, 6> y{r0.x, r0.y, r0.z, v0.x, v0.y, v0.z};
  double dmin = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
  for (double t = 0.0; t < span - 1e-9; t += h) {
    const auto k1 = acc(y);
    std::array<double, 6> y2, y3, y4;
    for (int i = 0; i < 6; ++i) y2[i] = y[i] + 0.5 * h * k1[i];
    const auto k2 = acc(y2);
    for (int i = 0; i < 6; ++i) y3[i] = y[i] + 0.5 * h * k2[i];
    const auto k3 = acc(y3);
    for (int i = 0; i < 6; ++i) y4[i] = y[i] + h * k3[i];
    const auto k4 = acc(y4);
    for (int i = 0; i < 6; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    dmin = std::min(dmin, std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]));
  }
  const double closed = cw_min_distance_m(r0, v0, n, span, 256, f);
  const double unforced = cw_min_distance_m(r0, v0, n, span, 256, 0.0);
  std::printf("least distance over a day: closed form %.6f m, integrated %.6f m (without f: %.3f m)\n", closed, dmin,
              unforced);
  EXPECT_NEAR(closed, dmin, 1e-3);
  EXPECT_GT(std::abs(closed - unforced), 1.0);  // the forcing matters at this size
}
