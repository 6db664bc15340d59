// A transfer to a target orbit without a target body (studies/scenario/scenario_file.hpp: [target]
// with its orbit only), raan = "free", and the phases a scenario without a body may have. The
// transfer is checked against the closed form in two-body: a Hohmann transfer between the circles
// r1 and r2 followed by a pure plane change on the final circle costs
//   dv = sqrt(mu/r1) (sqrt(2 r2/(r1 + r2)) - 1) + sqrt(mu/r2) (1 - sqrt(2 r1/(r1 + r2)))
//        + 2 sqrt(mu/r2) sin(theta/2)
// (Vallado, 4th ed., algorithms 36 and 39), theta the angle between the planes, cos theta = cos i1
// cos i2 + sin i1 sin i2 cos(dRAAN) (spherical trigonometry; Vallado eq. 6-26): with raan = "free"
// dRAAN = 0 and theta = |i2 - i1|, the least for the given inclinations. Tolerance 1e-6 km/s: the
// burns are computed from the flown state at apses and nodes located on the dense output (to
// ~1e-9 of an orbit), far below a mm/s.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "studies/mission/mission_runner.hpp"
#include "studies/scenario/scenario_file.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {

constexpr double kMu = 398600.4415;  // the two-body preset's GM (GGM05S; studies/forces/README.md)
constexpr double kR1 = 6778.137, kR2 = 7078.137, kI1 = 51.6, kI2 = 52.6;

std::string scenario(const std::string& target_extra, const std::string& chaser_raan = "",
                     const std::string& phases = "") {
  return "[scenario]\nname = \"orbit\"\nepoch_utc = \"2026-03-20T12:00:00\"\n[propagator]\nforces = \"two-body\"\n"
         "[chaser]\ndry_mass_kg = 10.5\npropellant_kg = 1.5\n[chaser.orbit]\na_km = 6778.137\ne = 0.0\ni_deg = 51.6\n" +
         chaser_raan +
         "[thruster]\nthrust_n = 0.1\nisp_s = 220.0\ntotal_impulse_n_s = 3236.0\n[target.orbit]\na_km = 7078.137\n"
         "e = 0.0\ni_deg = 52.6\n" +
         target_extra +
         (phases.empty() ? "[[phase]]\nname = \"raise\"\nkind = \"transfer\"\nmethod = \"impulsive\"\nplane_change = "
                           "\"separate\"\n"
                         : phases);
}

double closed_form_dv_m_s(double theta_rad) {
  const double dv1 = std::sqrt(kMu / kR1) * (std::sqrt(2.0 * kR2 / (kR1 + kR2)) - 1.0);
  const double dv2 = std::sqrt(kMu / kR2) * (1.0 - std::sqrt(2.0 * kR1 / (kR1 + kR2)));
  return (dv1 + dv2 + 2.0 * std::sqrt(kMu / kR2) * std::sin(theta_rad / 2.0)) * 1e3;
}

InputError error_of(const std::string& text) {
  try {
    parse_scenario(text, "orbit.toml");
  } catch (const InputError& e) {
    std::printf("  %s\n", e.what());
    return e;
  }
  ADD_FAILURE() << "no error";
  return InputError("", "", "", "");
}

}  // namespace

TEST(TargetOrbit, ATargetWithoutABodyIsAnOrbit) {
  const Scenario s = parse_scenario(scenario(""), "orbit.toml");
  EXPECT_FALSE(s.target.has_body);
  EXPECT_EQ(s.target.drag_area_m2, 0.0);
  EXPECT_EQ(s.target.srp_area_m2, 0.0);
  EXPECT_EQ(s.target.orbit.raan, "moving");
  // a body is a mass_kg; surfaces without it are a mistake
  const std::string with_body =
      scenario("").replace(scenario("").find("[target.orbit]"), 0, "[target]\nmass_kg = 20.0\ndrag_area_m2 = 0.25\n");
  EXPECT_TRUE(parse_scenario(with_body, "orbit.toml").target.has_body);
  InputError e = error_of(scenario("").replace(scenario("").find("[target.orbit]"), 0, "[target]\ncd = 2.2\n"));
  EXPECT_EQ(e.field(), "target.cd");
  EXPECT_NE(e.valid().find("mass_kg"), std::string::npos);
  // a chase or a capture needs the body
  e = error_of(scenario("", "",
                        "[[phase]]\nname = \"raise\"\nkind = \"transfer\"\nmethod = \"impulsive\"\n[[phase]]\nname = "
                        "\"chase\"\nkind = \"chase\"\nhops_in_track_m = [-100.0]\n"));
  EXPECT_EQ(e.field(), "phase[1].kind");
  EXPECT_NE(e.valid().find("needs a target body"), std::string::npos);
  // a transfer and a de-orbit are fine without it
  EXPECT_NO_THROW(parse_scenario(scenario("", "",
                                          "[[phase]]\nname = \"raise\"\nkind = \"transfer\"\nmethod = \"impulsive\"\n"
                                          "[[phase]]\nname = \"down\"\nkind = \"deorbit\"\nmethod = \"hohmann\"\n"),
                                 "orbit.toml"));
  // raan = "free" with a node given, or on a target that is not elements
  e = error_of(scenario("raan = \"free\"\nraan_deg = 10.0\n"));
  EXPECT_EQ(e.field(), "target.orbit.raan_deg");
  e = error_of(scenario("raan = \"fixed\"\n"));
  EXPECT_EQ(e.field(), "target.orbit.raan");
  EXPECT_NE(e.valid().find("moving | free"), std::string::npos);
}

TEST(TargetOrbit, FreeNodeIsTheChasersAndTheTransferIsHohmannPlusThePureInclinationChange) {
  const Scenario s = parse_scenario(scenario("raan = \"free\"\n", "raan_deg = 123.4\n"), "orbit.toml");
  EXPECT_EQ(s.target.orbit.raan_deg, 123.4);  // the chaser's node
  RunOptions o;
  o.alternatives = false;
  const MissionResult r = run_mission(s, o);
  ASSERT_EQ(r.status, "completed");
  const double expected = closed_form_dv_m_s(std::abs(kI2 - kI1) * rad_per_deg);
  std::printf("raan free: dv %.6f m/s, closed form (Hohmann + 2 v2 sin(di/2)) %.6f m/s\n", r.dv_m_s, expected);
  EXPECT_NEAR(r.dv_m_s, expected, 1e-3);  // 1e-6 km/s (see the header)

  // A node 20 deg away: the plane angle from spherical trigonometry, a larger plane change.
  const Scenario m = parse_scenario(scenario("raan_deg = 20.0\n"), "orbit.toml");
  const MissionResult rm = run_mission(m, o);
  ASSERT_EQ(rm.status, "completed");
  const double i1 = kI1 * rad_per_deg, i2 = kI2 * rad_per_deg, dO = 20.0 * rad_per_deg;
  const double theta = std::acos(std::cos(i1) * std::cos(i2) + std::sin(i1) * std::sin(i2) * std::cos(dO));
  const double expected_m = closed_form_dv_m_s(theta);
  std::printf("raan 20 deg off: plane angle %.6f deg, dv %.6f m/s, closed form %.6f m/s\n", theta * deg_per_rad,
              rm.dv_m_s, expected_m);
  EXPECT_NEAR(rm.dv_m_s, expected_m, 1e-3);  // 1e-6 km/s
  EXPECT_GT(rm.dv_m_s, r.dv_m_s + 100.0);    // theta ~ 15.7 deg against 1 deg
}
