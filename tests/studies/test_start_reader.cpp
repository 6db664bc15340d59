// The one start reader (studies/start/start_reader.hpp) through every file that takes a start:
// the scenario file (lotus run, pareto, sweep, fidelity, optimize and ocp all read their orbits with
// load_scenario and fly them from initial_state), the batch file (a case's start = {...}) and
// `lotus propagate --start FILE`. Each form gives the same start:
//   - a Cartesian start written from the closed-form perifocal conversion of a set of elements
//     (Vallado, 4th ed., algorithm 10: r = p / (1 + e cos nu) (cos nu P + sin nu Q), v = sqrt(mu/p)
//     (-sin nu P + (e + cos nu) Q), rotated by R3(-RAAN) R1(-i) R3(-argp)) equals the elements start
//     within 1e-9 km and 1e-12 km/s (a few ulp of 7000 km and 7 km/s: two roundings of the same
//     closed form);
//   - a TLE start of satellite 00005 at its epoch equals the Cartesian TEME start of the state
//     Vallado et al. (2006, "Revisiting Spacetrack Report #3", AIAA 2006-6753) publish for it at
//     t = 0: r = (7022.46529266, -1400.08296755, 0.03995155) km, v = (1.893841015, 6.405893759,
//     4.534807250) km/s TEME, both rotated to GCRF by the same IAU-76/FK5 chain; tolerance 2e-8 km
//     and 2e-9 km/s on the norm of the difference (tests/core/test_sgp4.cpp's 1e-8 km and 1e-9
//     km/s per component of the same verification set, over three components).
// And the checks: exactly one form, errors naming the file, the field, the value and what is valid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/frames/earth_orientation.hpp"
#include "core/time/time.hpp"
#include "studies/batch/batch_file.hpp"
#include "studies/forces/presets.hpp"
#include "studies/legs/transfer_leg.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/propagate/propagate_command.hpp"
#include "studies/scenario/scenario_file.hpp"

using namespace lotus;
using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {

constexpr double kMu = 398600.4415;  // GGM05S / EGM96 GM, the j2 preset's (studies/forces/README.md)
constexpr double kA = 7000.0, kE = 0.01, kI = 51.6, kRaan = 30.0, kArgp = 40.0, kTa = 50.0;

// Closed-form elements -> state (Vallado algorithm 10), written out here rather than calling
// core's keplerian_to_cartesian, so that the test compares two codings of the formula.
CartesianState<double> closed_form(double mu) {
  const double d = pi / 180.0;
  const double p = kA * (1.0 - kE * kE), nu = kTa * d;
  const double rr = p / (1.0 + kE * std::cos(nu));
  const double xp = rr * std::cos(nu), yp = rr * std::sin(nu);
  const double vxp = -std::sqrt(mu / p) * std::sin(nu), vyp = std::sqrt(mu / p) * (kE + std::cos(nu));
  const double cO = std::cos(kRaan * d), sO = std::sin(kRaan * d), ci = std::cos(kI * d), si = std::sin(kI * d),
               cw = std::cos(kArgp * d), sw = std::sin(kArgp * d);
  // columns P and Q of R3(-RAAN) R1(-i) R3(-argp)
  const Vec3<double> P{cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si};
  const Vec3<double> Q{-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si};
  return {xp * P + yp * Q, vxp * P + vyp * Q};
}

std::string num(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}
std::string vec_text(const Vec3<double>& v) { return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]"; }

const std::string kElements =
    "a_km = 7000.0\ne = 0.01\ni_deg = 51.6\nraan_deg = 30.0\nargp_deg = 40.0\nta_deg = 50.0\n";
std::string cartesian_text(const std::string& frame = "") {
  const CartesianState<double> c = closed_form(kMu);
  return "r_km = " + vec_text(c.r_km) + "\nv_km_s = " + vec_text(c.v_km_s) + "\n" +
         (frame.empty() ? "" : "frame = \"" + frame + "\"\n");
}

// Satellite 00005 (SGP4 verification set) and its epoch, 2000 day 179.78495062 (18:50:19.733568 UTC).
const std::string kTle1 = "1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753";
const std::string kTle2 = "2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667";
const std::string kTleEpoch = "2000-06-27T18:50:19.733568";
const std::string kTleText = "tle_line1 = \"" + kTle1 + "\"\ntle_line2 = \"" + kTle2 + "\"\n";
const std::string kVallado00005 =
    "r_km = [7022.46529266, -1400.08296755, 0.03995155]\nv_km_s = [1.893841015, 6.405893759, 4.534807250]\n"
    "frame = \"teme\"\n";

// A transfer to a target orbit (no target body): the scenario a start is tried in.
std::string scenario(const std::string& chaser_orbit, const std::string& epoch = "2022-01-20T06:15:00") {
  return "[scenario]\nname = \"start\"\nepoch_utc = \"" + epoch +
         "\"\n[propagator]\nforces = \"j2\"\n[chaser]\ndry_mass_kg = 10.0\npropellant_kg = 2.0\n[chaser.orbit]\n" +
         chaser_orbit +
         "[thruster]\nthrust_n = 1.0\nisp_s = 220.0\ntotal_impulse_n_s = 5000.0\n[target.orbit]\na_km = 7100.0\n"
         "e = 0.0\ni_deg = 51.6\n[[phase]]\nname = \"raise\"\nkind = \"transfer\"\nmethod = \"impulsive\"\n";
}

CartesianState<double> scenario_start(const std::string& orbit, const std::string& epoch = "2022-01-20T06:15:00") {
  const Scenario sc = parse_scenario(scenario(orbit, epoch), "start.toml");
  return initial_state(sc, sc.chaser.orbit, "chaser.orbit", iso8601_to_tt_s(sc.epoch_utc), kMu);
}

double dist(const Vec3<double>& a, const Vec3<double>& b) { return norm(a - b); }

InputError error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.toml");
  } catch (const InputError& e) {
    std::printf("  %s\n", e.what());
    return e;
  }
  ADD_FAILURE() << "no error";
  return InputError("", "", "", "");
}

}  // namespace

TEST(StartReader, ScenarioCartesianEqualsTheElementsConverted) {
  const CartesianState<double> ref = closed_form(kMu);
  const CartesianState<double> el = scenario_start(kElements);
  const CartesianState<double> ca = scenario_start(cartesian_text());
  const CartesianState<double> gc = scenario_start(cartesian_text("gcrf"));
  const double dr = dist(el.r_km, ca.r_km), dv = dist(el.v_km_s, ca.v_km_s);
  std::printf("scenario: elements - Cartesian start: %.3e km, %.3e km/s\n", dr, dv);
  EXPECT_LE(dr, 1e-9);                         // closed-form conversion (Vallado alg. 10), 1e-9 km
  EXPECT_LE(dv, 1e-12);                        // 1e-12 km/s
  EXPECT_EQ(dist(ca.r_km, ref.r_km), 0.0);     // a GCRF state is taken as written (%.17g round-trips)
  EXPECT_EQ(dist(gc.v_km_s, ca.v_km_s), 0.0);  // frame = "gcrf" is the default
}

TEST(StartReader, TransferLegOfParetoAndOptimizeStartsThere) {
  // lotus pareto and lotus optimize fly the leg make_transfer_leg sets up from the scenario: its
  // start is the reader's, whichever form the file gives (osculating planning; with
  // semi_major_axis = "mean" an elements start is adjusted, a Cartesian one is taken as it is).
  const Scenario el = parse_scenario(scenario(kElements), "start.toml");
  const Scenario ca = parse_scenario(scenario(cartesian_text()), "start.toml");
  const TransferLeg le = make_transfer_leg(el, 0, "j2", "test"), lc = make_transfer_leg(ca, 0, "j2", "test");
  const double dr = dist(le.start.state.r_km, lc.start.state.r_km),
               dv = dist(le.start.state.v_km_s, lc.start.state.v_km_s);
  std::printf("transfer leg: elements - Cartesian start: %.3e km, %.3e km/s; chaser a %.9f / %.9f km\n", dr, dv,
              le.chaser_a_km, lc.chaser_a_km);
  EXPECT_LE(dr, 1e-9);  // closed form, as above
  EXPECT_LE(dv, 1e-12);
  EXPECT_NEAR(lc.chaser_a_km, kA, 1e-9 * kA);  // the osculating a of the Cartesian start: the elements' a
}

TEST(StartReader, ScenarioTleEqualsValladosPublishedTemeState) {
  const CartesianState<double> tle = scenario_start(kTleText, kTleEpoch);
  const CartesianState<double> teme = scenario_start(kVallado00005, kTleEpoch);
  const double dr = dist(tle.r_km, teme.r_km), dv = dist(tle.v_km_s, teme.v_km_s);
  std::printf("scenario: TLE 00005 at its epoch - Vallado et al. (2006) t = 0 state: %.3e km, %.3e km/s\n", dr, dv);
  EXPECT_LE(dr, 2e-8);  // Vallado et al. 2006, 8 decimals; test_sgp4's 1e-8 km per component
  EXPECT_LE(dv, 2e-9);  // 9 decimals; 1e-9 km/s per component
  // The TEME state is rotated (not taken as GCRF): at 2000-06-27 precession since J2000 and nutation
  // turn it by ~0.0065 deg, ~0.8 km at 7150 km: far above the tolerance.
  const CartesianState<double> as_gcrf = scenario_start(
      "r_km = [7022.46529266, -1400.08296755, 0.03995155]\nv_km_s = [1.893841015, 6.405893759, "
      "4.534807250]\n",
      kTleEpoch);
  std::printf("  TEME vs the same numbers read as GCRF: %.3f km\n", dist(as_gcrf.r_km, teme.r_km));
  EXPECT_GT(dist(as_gcrf.r_km, teme.r_km), 1e-3);
}

TEST(StartReader, BatchCaseStartFormsGiveTheSameState) {
  auto case_state = [](const std::string& start, const std::string& epoch = "2022-01-20T06:15:00") {
    std::string inline_start;  // the table's lines as an inline table
    std::istringstream in(start);
    for (std::string line; std::getline(in, line);) inline_start += (inline_start.empty() ? "" : ", ") + line;
    const std::string text = "[[case]]\nname = \"c\"\nepoch_utc = \"" + epoch +
                             "\"\nforces = { preset = \"j2\" }\nlaw = \"coast\"\nspacecraft = { mass_kg = 12.0 }\n"
                             "duration_s = 60.0\nstart = { " +
                             inline_start + " }\n";
    const BatchFile f = parse_batch_file(text, "cases.toml");
    EXPECT_EQ(f.cases.size(), 1u);
    if (f.cases[0].error) ADD_FAILURE() << f.cases[0].error->what();
    return f.cases[0].spec ? f.cases[0].spec->state : CartesianState<double>{};
  };
  const CartesianState<double> el = case_state(kElements), ca = case_state(cartesian_text());
  std::printf("batch: elements - Cartesian start: %.3e km, %.3e km/s\n", dist(el.r_km, ca.r_km),
              dist(el.v_km_s, ca.v_km_s));
  EXPECT_LE(dist(el.r_km, ca.r_km), 1e-9);  // closed form, as above
  EXPECT_LE(dist(el.v_km_s, ca.v_km_s), 1e-12);
  // the batch's own keplerian form and start's elements: the same conversion, bit for bit
  const BatchFile k = parse_batch_file(
      "[[case]]\nname = \"k\"\nepoch_utc = \"2022-01-20T06:15:00\"\nforces = { preset = \"j2\" }\nlaw = \"coast\"\n"
      "spacecraft = { mass_kg = 12.0 }\nduration_s = 60.0\nkeplerian = { a_km = 7000.0, e = 0.01, i_deg = 51.6, "
      "raan_deg = 30.0, argp_deg = 40.0, ta_deg = 50.0 }\n",
      "cases.toml");
  ASSERT_TRUE(k.cases[0].spec.has_value());
  EXPECT_EQ(dist(k.cases[0].spec->state.r_km, el.r_km), 0.0);
  const CartesianState<double> tle = case_state(kTleText, kTleEpoch), teme = case_state(kVallado00005, kTleEpoch);
  std::printf("batch: TLE 00005 - Vallado's TEME state: %.3e km, %.3e km/s\n", dist(tle.r_km, teme.r_km),
              dist(tle.v_km_s, teme.v_km_s));
  EXPECT_LE(dist(tle.r_km, teme.r_km), 2e-8);  // Vallado et al. 2006, as above
  EXPECT_LE(dist(tle.v_km_s, teme.v_km_s), 2e-9);
  // the scenario reader and the batch reader give the same state for the same TLE
  EXPECT_EQ(dist(tle.r_km, scenario_start(kTleText, kTleEpoch).r_km), 0.0);
}

TEST(StartReader, PropagateStartFileGivesTheElementsStart) {
  const fs::path dir = fs::path(LOTUS_BINARY_DIR) / "test_start_reader";
  fs::create_directories(dir);
  auto final_r = [&](const std::optional<std::string>& start_text) {
    PropagateOptions o;
    o.forces = "two-body";
    o.gravity = "ggm05s";  // mu = 398600.4415
    o.duration_s = 0.0;    // the start itself
    o.json = true;
    if (start_text) {
      std::ofstream(dir / "start.toml") << "[start]\n" << *start_text;
      o.start_file = (dir / "start.toml").string();
    } else {
      o.elements = std::array<double, 6>{kA, kE, kI, kRaan, kArgp, kTa};
    }
    std::ostringstream out;
    run_propagate(o, out);
    const auto j = nlohmann::json::parse(out.str());
    return Vec3<double>{j["r_km"][0].get<double>(), j["r_km"][1].get<double>(), j["r_km"][2].get<double>()};
  };
  const Vec3<double> el = final_r(std::nullopt), st_el = final_r(kElements), st_ca = final_r(cartesian_text());
  std::printf("propagate: --elements - --start (elements) %.3e km, - --start (Cartesian) %.3e km\n", dist(el, st_el),
              dist(el, st_ca));
  EXPECT_EQ(dist(el, st_el), 0.0);   // the same conversion
  EXPECT_LE(dist(el, st_ca), 1e-9);  // closed form, as above
  // a TLE start file at the TLE's epoch: Vallado's state (rotated to GCRF)
  auto tle_r = [&](const std::string& text) {
    PropagateOptions o;
    o.forces = "two-body";
    o.gravity = "egm96";
    o.duration_s = 0.0;
    o.json = true;
    o.epoch_utc = kTleEpoch;
    std::ofstream(dir / "start.toml") << "[start]\n" << text;
    o.start_file = (dir / "start.toml").string();
    std::ostringstream out;
    run_propagate(o, out);
    const auto j = nlohmann::json::parse(out.str());
    return Vec3<double>{j["r_km"][0].get<double>(), j["r_km"][1].get<double>(), j["r_km"][2].get<double>()};
  };
  const double d = dist(tle_r(kTleText), tle_r(kVallado00005));
  std::printf("propagate: TLE 00005 - Vallado's TEME state: %.3e km\n", d);
  EXPECT_LE(d, 2e-8);  // Vallado et al. 2006, as above
  // errors name the file and the key
  std::ofstream(dir / "start.toml") << "[start]\n" << kElements << kTleText;
  PropagateOptions bad;
  bad.start_file = (dir / "start.toml").string();
  std::ostringstream out;
  try {
    run_propagate(bad, out);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    std::printf("  %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("start.toml"), std::string::npos);
    EXPECT_EQ(e.field(), "start.a_km");
    EXPECT_NE(e.valid().find("exactly one of"), std::string::npos);
  }
}

TEST(StartReader, ExactlyOneFormAndClearErrors) {
  // elements and a Cartesian state
  InputError e = error_of(scenario(kElements + cartesian_text()));
  EXPECT_EQ(e.where(), "bad.toml");
  EXPECT_EQ(e.field(), "chaser.orbit.a_km");
  EXPECT_NE(e.valid().find("exactly one of"), std::string::npos);
  EXPECT_NE(e.valid().find("not both a_km and r_km"), std::string::npos);
  // a Cartesian state and a TLE
  e = error_of(scenario(cartesian_text() + kTleText));
  EXPECT_EQ(e.field(), "chaser.orbit.r_km");
  EXPECT_NE(e.valid().find("not both r_km and tle_line1"), std::string::npos);
  // nothing
  e = error_of(scenario(""));
  EXPECT_EQ(e.field(), "chaser.orbit.a_km");
  EXPECT_EQ(e.value(), "missing");
  // half a Cartesian state, a wrong length, a bad frame, inside the Earth, hyperbolic
  e = error_of(scenario("r_km = [7000.0, 0.0, 0.0]\n"));
  EXPECT_EQ(e.field(), "chaser.orbit.v_km_s");
  EXPECT_EQ(e.value(), "missing");
  e = error_of(scenario("r_km = [7000.0, 0.0]\nv_km_s = [0.0, 7.5, 0.0]\n"));
  EXPECT_EQ(e.field(), "chaser.orbit.r_km");
  EXPECT_NE(e.valid().find("3 finite numbers"), std::string::npos);
  e = error_of(scenario("r_km = [7000.0, 0.0, 0.0]\nv_km_s = [0.0, 7.5, 0.0]\nframe = \"itrf\"\n"));
  EXPECT_EQ(e.field(), "chaser.orbit.frame");
  EXPECT_NE(e.valid().find("gcrf"), std::string::npos);
  e = error_of(scenario("r_km = [6000.0, 0.0, 0.0]\nv_km_s = [0.0, 7.5, 0.0]\n"));
  EXPECT_EQ(e.field(), "chaser.orbit.r_km");
  EXPECT_NE(e.valid().find("6378.137"), std::string::npos);
  e = error_of(scenario("r_km = [7000.0, 0.0, 0.0]\nv_km_s = [0.0, 11.0, 0.0]\n"));
  EXPECT_EQ(e.field(), "chaser.orbit.v_km_s");
  EXPECT_NE(e.valid().find("escape speed"), std::string::npos);
  // a TLE SGP4 cannot reach from its epoch is named when the start is computed (the leg set-up):
  // a bad checksum at once
  e = error_of(scenario("tle_line1 = \"" + kTle1.substr(0, 68) + "5\"\ntle_line2 = \"" + kTle2 + "\"\n"));
  EXPECT_EQ(e.field(), "chaser.orbit.tle_line1");
  EXPECT_NE(e.valid().find("checksum"), std::string::npos);
}
