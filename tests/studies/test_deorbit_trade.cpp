// The de-orbit trade (studies/deorbit/deorbit_trade.hpp) against closed forms in two-body.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "studies/deorbit/deorbit_trade.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {
constexpr double kMu = 398600.4415, kRe = 6378.1363;

ForceModel two_body() {
  ForceModel fm;
  fm.gravity = {GravityModel{kMu, kRe, {0, 0, 1.08262668355315e-3, 0, 0, 0, 0}}, 0};
  return fm;
}

/// The stack on the debris's circle of Sah et al. (2021), Table 1: a = 7046.14 km.
DeorbitSetup setup() {
  DeorbitSetup s;
  s.scenario.thruster.isp_s = 220.0;
  s.scenario.thruster.thrust_n = 0.1;
  s.scenario.propagator.rtol = 1e-12;
  s.scenario.propagator.atol = 1e-12;
  s.start = keplerian_to_cartesian(Keplerian<double>{7046.14, 0.0, 98.3 * rad_per_deg, 2.45, 0.0, 0.3}, kMu);
  s.chaser_mass_kg = 24.0;
  s.entry_altitude_km = 120.0;
  s.decay_span_s = 86400.0;
  return s;
}
}  // namespace

// One tangential burn from the circle r to the perigee r_p: Vallado, Fundamentals of Astrodynamics
// and Applications (4th ed.), Algorithm 36 (first Hohmann burn), Curtis, Orbital Mechanics for
// Engineering Students, eq. 6.2-6.3: dv = sqrt(mu / r) (1 - sqrt(2 r_p / (r + r_p))). Flown with a
// perigee of 60 km (below the 120 km interface): the burn within 1e-9 relative; the propellant by
// the rocket equation m0 (1 - exp(-dv / (Isp g0))) within 1e-12 relative; the time to the
// interface by Kepler's equation on the ellipse (Vallado sec. 2.2: from apoapsis,
// t = (pi - (E - e sin E)) / n at r = a (1 - e cos E)) within 1e-6 relative (the event is
// located to 1e-9 s on the dense output).
TEST(DeorbitTrade, OneBurnPerigeeLoweringMatchesVisViva) {
  const DeorbitSetup s = setup();
  const double r = norm(s.start.r_km), rp = kRe + 60.0;
  const DeorbitRow row = fly_deorbit(s, {"single-burn", 60.0}, 20.0, 0.25, two_body());
  const double closed = std::sqrt(kMu / r) * (1.0 - std::sqrt(2.0 * rp / (r + rp)));
  const double vallado = hohmann(kMu, r, rp).dv1_km_s;
  const double c = 220.0 * g0_m_s2, m0 = 44.0;
  const double a = 0.5 * (r + rp), e = (r - rp) / (r + rp), n = std::sqrt(kMu / (a * a * a));
  const double ecc_anom = std::acos((1.0 - (kRe + 120.0) / a) / e);
  const double t_kepler = (pi - (ecc_anom - e * std::sin(ecc_anom))) / n;
  std::printf(
      "dv %.12f m/s (closed form %.12f, Vallado Alg. 36 %.12f); propellant %.12f kg; re-entry %.6f s "
      "(Kepler %.6f s)\n",
      row.dv_m_s, closed * 1e3, vallado * 1e3, row.propellant_kg, row.reentry_s, t_kepler);
  RecordProperty("dv_m_s", std::to_string(row.dv_m_s));
  EXPECT_NEAR(row.dv_m_s / (closed * 1e3), 1.0, 1e-9);
  EXPECT_NEAR(row.dv_m_s / (vallado * 1e3), 1.0, 1e-9);
  EXPECT_NEAR(row.propellant_kg / (m0 * (1.0 - std::exp(-row.dv_m_s / c))), 1.0, 1e-12);
  EXPECT_TRUE(row.reentered) << row.outcome;
  EXPECT_NEAR(row.reentry_s / t_kepler, 1.0, 1e-6);
}

// Two tangential burns to the circle at 250 km: the Hohmann total of Vallado's Algorithm 36
// (core/maneuvers/impulsive.hpp hohmann) within 1e-9 relative (the second burn at the perigee found
// by the r.v = 0 event to 1e-9 s); no decay in two-body: still in orbit at the span's end.
TEST(DeorbitTrade, HohmannToTheCircleMatchesAlgorithm36) {
  const DeorbitSetup s = setup();
  const double r = norm(s.start.r_km), rl = kRe + 250.0;
  const DeorbitRow row = fly_deorbit(s, {"hohmann", 250.0}, 20.0, 0.25, two_body());
  const double closed = hohmann(kMu, r, rl).total_km_s() * 1e3;
  std::printf("Hohmann to 250 km: %.12f m/s (Algorithm 36: %.12f), %s\n", row.dv_m_s, closed, row.outcome.c_str());
  EXPECT_NEAR(row.dv_m_s / closed, 1.0, 1e-9);
  EXPECT_FALSE(row.reentered);
  EXPECT_NEAR(row.manoeuvre_s, hohmann(kMu, r, rl).tof_s, 1e-3);  // half the ellipse's period, to 1 ms
}

// Bad plans name the field.
TEST(DeorbitTrade, BadPlansAreInputErrors) {
  const DeorbitSetup s = setup();
  EXPECT_THROW(fly_deorbit(s, {"single-burn", 900.0}, 20.0, 0.25, two_body()), InputError);
  EXPECT_THROW(fly_deorbit(s, {"aerobrake", 200.0}, 20.0, 0.25, two_body()), InputError);
  EXPECT_THROW(perigee_lowering_dv_km_s(kMu, 7000.0, 7.5, 7100.0), InputError);
}
