// The mission study's verdicts on guided legs and its de-orbit to any perigee
// (studies/mission/mission_runner.cpp): a low-thrust transfer whose propellant and total impulse
// fit is feasible (the "not an impulse" test is for impulsive burns only), and a de-orbit burn to
// a perigee from the surface up, with its time to re-entry, against the closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/constants/constants.hpp"
#include "studies/mission/mission_runner.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {
/// A chaser and a debris on coplanar circles (two-body), the chaser 118 km below (the radii of
/// studies/scenarios/debris_chase.toml), with an electric thruster: 0.1 N, Isp 1500 s, 2 kg of
/// propellant and 30,000 N s, far more than the ~60 m/s of the transfer needs.
Scenario two_circles() {
  Scenario s;
  s.file = "test";
  s.name = "test_mission_guidance";
  s.epoch_utc = "2022-01-20T06:15:00";
  s.propagator.forces = "two-body";
  s.propagator.rtol = s.propagator.atol = 1e-11;
  s.chaser = {23.5, 2.0, 2.2, 0.06, 1.3, 0.06, {6928.14, 0.0, 95.0, 140.372, 0.0, 120.0, {}, {}, {}, {}}};
  s.thruster = {0.1, 1500.0, 30000.0, 0.001, 0.0, 0.0};
  s.target = {"debris", 20.0, 2.2, 0.25, 1.3, 0.25, {7046.14, 0.0, 95.0, 140.372, 0.0, 30.0, {}, {}, {}, {}}};
  s.output.sample_s = 600.0;
  return s;
}

PhaseSpec transfer(const std::string& method) {
  PhaseSpec t;
  t.name = "transfer";
  t.kind = "transfer";
  t.method = method;
  return t;
}

bool mentions(const MissionResult& r, const std::string& what) {
  for (const std::string& w : r.infeasible_reasons)
    if (w.find(what) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(MissionGuidance, GuidedLegIsFeasibleWhenItsPropellantAndImpulseFit) {
  // The DAG flies the 118 km raise with 0.1 N on 25.5 kg (3.9e-3 m/s^2): the thrust lasts many
  // times a tenth of an orbit, which the impulsive model's test would call "not an impulse"; a
  // guided leg is finite by construction, so the verdict is feasible. Checks: feasible, no such
  // reason, the budget consistent (total impulse = propellant x Isp g0, the rocket equation's
  // exhaust velocity; 1e-9 relative), and the leg's delta-v at least Edelbaum's coplanar
  // minimum for a continuous-thrust spiral between the circles, v0 - v1 = 63.78 m/s (Edelbaum
  // 1961; 0.01 m/s for rounding; measured 118.3 m/s: the DAG with unit weights also works on e).
  Scenario s = two_circles();
  s.phases = {transfer("dag")};
  const MissionResult r = run_mission(s, {});
  for (const std::string& w : r.infeasible_reasons) std::printf("  - %s\n", w.c_str());
  ASSERT_EQ(r.status, "completed");
  const PhaseResult& leg = r.phases.at(0);
  ASSERT_FALSE(leg.burns.empty());
  const double mu = ggm05s.mu_km3_s2;
  const double period = two_pi * std::sqrt(std::pow(7046.14, 3) / mu);
  const double edelbaum = (std::sqrt(mu / 6928.14) - std::sqrt(mu / 7046.14)) * 1e3;
  std::printf("DAG leg: dv %.3f m/s (Edelbaum %.3f), %.1f kg, thrust %.0f s (%.1f orbits), feasible %d\n", leg.dv_m_s,
              edelbaum, leg.propellant_kg, leg.burns.front().burn_s, leg.burns.front().burn_s / period, r.feasible);
  EXPECT_GT(leg.burns.front().burn_s, 0.1 * period);  // what the impulsive test would have flagged
  EXPECT_TRUE(r.feasible);
  EXPECT_FALSE(mentions(r, "not an impulse"));
  EXPECT_NEAR(r.total_impulse_n_s / (r.propellant_kg * 1500.0 * g0_m_s2), 1.0, 1e-9);
  EXPECT_GE(leg.dv_m_s, edelbaum - 0.01);
}

TEST(MissionGuidance, ImpulsiveBurnsLongerThanATenthOfAnOrbitStayInfeasible) {
  // The same raise planned as impulses with a 1 mN thruster: each ~32 m/s Hohmann burn takes
  // 25.5 kg x 32 m/s / 1 mN ~ 8e5 s, far beyond a tenth of the 98-minute orbit: the impulsive
  // model does not hold and the verdict says so (the test kept for impulsive burns).
  Scenario s = two_circles();
  s.thruster.thrust_n = 0.001;
  s.phases = {transfer("impulsive")};
  const MissionResult r = run_mission(s, {});
  for (const std::string& w : r.infeasible_reasons) std::printf("  - %s\n", w.c_str());
  EXPECT_FALSE(r.feasible);
  EXPECT_TRUE(mentions(r, "not an impulse"));
}

TEST(MissionGuidance, DeorbitToAPerigeeFromTheSurfaceUpWithTheTimeToReentry) {
  // De-orbit from the 7046.14 km circle (two-body) to perigees of 0, 50 and 250 km. The burn is
  // the first burn of a Hohmann transfer to r_p = Re + h (Vallado 4th ed., Algorithm 36,
  // eq. 6-2..6-4): dv = v_c - v_a, v_c = sqrt(mu / r), v_a = sqrt(mu (2/r - 2/(r + r_p)));
  // tolerance 1e-6 m/s. Below the 120 km entry interface the spacecraft re-enters on the way
  // down: the time from the burn (apoapsis) to r = Re + 120 km on the ellipse by Kepler's
  // equation (true anomaly -> eccentric anomaly -> mean anomaly, Vallado Algorithm 5 and eq. 2-4),
  // within 1 s of the flight, and the circularising burn is not flown. At 250 km (above the
  // interface) the Hohmann de-orbit flies both burns: total = Vallado's two-burn Hohmann.
  for (const double h_km : {0.0, 50.0, 250.0}) {
    Scenario s = two_circles();
    s.chaser.orbit.a_km = 7046.14;
    s.chaser.propellant_kg = 5.0;
    s.thruster = {10.0, 220.0, 1e6, 0.001, 0.0, 0.0};
    PhaseSpec d;
    d.name = "deorbit";
    d.kind = "deorbit";
    d.method = "hohmann";
    d.target_altitude_km = h_km;
    s.phases = {d};
    const MissionResult r = run_mission(s, {});
    ASSERT_EQ(r.status, "completed") << h_km;
    const PhaseResult& p = r.phases.at(0);
    for (const std::string& n : p.notes) std::printf("  %.0f km: %s\n", h_km, n.c_str());
    const double mu = ggm05s.mu_km3_s2, re = ggm05s.re_km, r1 = 7046.14, rp = re + h_km;
    const double dv1 = (std::sqrt(mu / r1) - std::sqrt(mu * (2.0 / r1 - 2.0 / (r1 + rp)))) * 1e3;
    ASSERT_FALSE(p.burns.empty());
    std::printf("perigee %.0f km: burn %.6f m/s (Vallado %.6f), %zu burns, re-entry %.1f s\n", h_km,
                p.burns.front().dv_m_s, dv1, p.burns.size(), p.reentry_s);
    EXPECT_NEAR(p.burns.front().dv_m_s, dv1, 1e-6) << h_km;
    if (h_km < 120.0) {
      EXPECT_EQ(p.burns.size(), 1u) << h_km;
      const double a = 0.5 * (r1 + rp), e = (r1 - rp) / (r1 + rp);
      const double r_e = re + 120.0;
      // true anomaly at r_e, then E and M (measured from periapsis); the descent from apoapsis
      // ends at M_e: t = (pi - M_e) / n
      const double nu = std::acos((a * (1.0 - e * e) / r_e - 1.0) / e);
      const double ecc = 2.0 * std::atan(std::sqrt((1.0 - e) / (1.0 + e)) * std::tan(0.5 * nu));
      const double m_e = ecc - e * std::sin(ecc);
      const double t_ref = (pi - m_e) / std::sqrt(mu / (a * a * a));
      std::printf("  time to re-entry %.2f s (Kepler %.2f s)\n", p.reentry_s, t_ref);
      EXPECT_NEAR(p.reentry_s, t_ref, 1.0) << h_km;
    } else {
      // the circularising burn at perigee: v_p - v_c(r_p), retrograde
      const double dv2 = (std::sqrt(mu * (2.0 / rp - 2.0 / (r1 + rp))) - std::sqrt(mu / rp)) * 1e3;
      EXPECT_EQ(p.burns.size(), 2u);
      EXPECT_TRUE(std::isnan(p.reentry_s));
      EXPECT_NEAR(p.dv_m_s, dv1 + dv2, 1e-3);
    }
  }
}

TEST(MissionGuidance, ScenarioGmAndRadiusReachTheFlight) {
  // propagator.mu_km3_s2 / re_km replace the preset's constants (GGM05S: 398600.4415, 6378.1363)
  // in every flight of the mission: the de-orbit burn from 7046.14 km to a 250 km perigee equals
  // the Hohmann first burn (Vallado 4th ed., eq. 6-2..6-4) with WGS-84's GM 398600.4418 and
  // a = 6378.137 km to 1e-6 m/s, and differs from the GGM05S value by more than that.
  Scenario s = two_circles();
  s.chaser.orbit.a_km = 7046.14;
  s.chaser.propellant_kg = 5.0;
  s.thruster = {10.0, 220.0, 1e6, 0.001, 0.0, 0.0};
  s.propagator.mu_km3_s2 = 398600.4418;
  s.propagator.re_km = 6378.137;
  PhaseSpec d;
  d.name = "deorbit";
  d.kind = "deorbit";
  d.method = "single-burn";
  d.target_altitude_km = 250.0;
  s.phases = {d};
  const MissionResult r = run_mission(s, {});
  ASSERT_EQ(r.status, "completed");
  auto first_burn = [](double mu, double re) {
    const double r1 = 7046.14, rp = re + 250.0;
    return (std::sqrt(mu / r1) - std::sqrt(mu * (2.0 / r1 - 2.0 / (r1 + rp)))) * 1e3;
  };
  const double wgs84 = first_burn(398600.4418, 6378.137), ggm = first_burn(ggm05s.mu_km3_s2, ggm05s.re_km);
  const double dv = r.phases.at(0).burns.at(0).dv_m_s;
  std::printf("burn %.9f m/s: WGS-84 closed form %.9f, GGM05S %.9f\n", dv, wgs84, ggm);
  EXPECT_NEAR(dv, wgs84, 1e-6);
  EXPECT_GT(std::abs(wgs84 - ggm), 1e-6);
}
