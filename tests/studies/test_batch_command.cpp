// `lotus batch FILE` (studies/batch/): the case file against the same system built in C++, the
// batch engine's determinism through the file layer, a coast against Kepler's period, the input
// errors, and the samples file with its RIC columns.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/batch/batch_runner.hpp"
#include "core/constants/constants.hpp"
#include "core/integrators/held_engine.hpp"
#include "studies/batch/batch_command.hpp"
#include "studies/batch/batch_file.hpp"
#include "studies/gto_geo/gto_geo_problem.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {

const std::string kExample = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/batch_gto_geo.toml";

const BatchCaseOutput& by_name(const BatchRunResult& r, const std::string& name) {
  const auto it =
      std::find_if(r.cases.begin(), r.cases.end(), [&](const BatchCaseOutput& o) { return o.name == name; });
  if (it == r.cases.end()) throw std::runtime_error("no case " + name);
  return *it;
}

// The gto-geo defaults of the example file, written out (canonical units, gto_geo_problem.hpp).
const char* const kGtoGeoDefaults = R"(
[defaults]
law = "qlaw"
duration_s = 400.0
altitude_floor_km = 0.05
keplerian = { a_km = 0.578004933118300, e = 0.730089040252759, i_deg = 23.000000000000014, raan_deg = 100.00000000000003, argp_deg = 270.0, ta_deg = 23.000000000000014 }
spacecraft = { mass_kg = 1.0, dry_mass_kg = 0.1 }
thruster = { thrust_n = 14.9, mdot_kg_s = 0.0031 }
forces = { mu_km3_s2 = 1.0 }
[defaults.qlaw]
target = { a_km = 1.0 }
weights = { a = 3.0 }
tolerances = { a_km = 1e-3, f = 1e-3, g = 1e-3, h = 1e-3, k = 1e-3 }
shaping = { rp_min_km = 0.1 }
coasting = { eta_abs = 0.2, eta_rel = 0.3 }
[defaults.dag]
a_km = { value = 1.0, tol = 1e-3 }
e = { value = 0.0, tol = 1e-3 }
i_deg = { value = 0.0, tol = 0.0572957795130823 }
)";

std::string file_of(const std::vector<std::string>& cases, const std::string& defaults = kGtoGeoDefaults) {
  std::string s = defaults;
  for (const auto& c : cases) s += "\n[[case]]\n" + c + "\n";
  return s;
}

void expect_same(const batch::CaseResult<7>& a, const batch::CaseResult<7>& b, const std::string& what) {
  EXPECT_EQ(a.outcome, b.outcome) << what;
  EXPECT_EQ(a.t_s, b.t_s) << what;
  for (int q = 0; q < 7; ++q) EXPECT_EQ(a.y[q], b.y[q]) << what << " y[" << q << "]";
  EXPECT_EQ(a.steps, b.steps) << what;
  EXPECT_EQ(a.rejected, b.rejected) << what;
  EXPECT_EQ(a.tof_s, b.tof_s) << what;
  EXPECT_EQ(a.propellant_kg, b.propellant_kg) << what;
  EXPECT_EQ(a.dv_m_s, b.dv_m_s) << what;
}

const InputError& error_of(const std::string& text, std::size_t k = 0) {
  static BatchFile f;
  f = parse_batch_file(text, "bad.toml");
  if (!f.cases.at(k).error) throw std::runtime_error("case " + std::to_string(k) + " has no error");
  return *f.cases.at(k).error;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

}  // namespace

TEST(BatchCommand, GtoGeoNominalIsBitForBitTheCppSystem) {
  // Source: studies/gto_geo/gto_geo_problem.hpp's system flown through batch::run with the
  // held-control scheme at 2.5 deg (the settings of lotus gto-geo-front): the example file's
  // nominal Q-law case must give exactly (==, every bit) the same outcome, time, state, segment
  // count and propellant, on SIMD lanes (dvec) and on scalar lanes. Against the published case:
  // pyqlaw examples/test_GTO2GEO.py (Y. Shimane; the same held scheme with 5-deg eccentric-anomaly
  // steps) reaches GEO in 107.82 TU with final mass 0.82246; the Q-law issue's acceptance is 2 %
  // in time of flight and 0.3 % in final mass (tests/core/test_qlaw.cpp's tolerances).
  const BatchFile bf = load_batch_file(kExample);
  const BatchRunResult r = run_batch(bf, 2);
  const BatchCaseOutput& nominal = by_name(r, "qlaw-nominal");
  ASSERT_FALSE(nominal.error);

  ode::Settings st;
  st.hold_step_rad = 2.5 * rad_per_deg;
  st.max_steps = 2'000'000;
  const QLaw law(gto_geo::qlaw_config());
  auto fly = [&](auto proto) {
    using Sys = decltype(proto);
    const auto y0 = proto.initial_state(keplerian_to_cartesian(gto_geo::kStart, 1.0), 1.0);
    std::vector<batch::CaseResult<7>> out;
    batch::run<ode::HeldLongitude<ode::Rk4>>(1, proto,
                                             [&](Sys&, int, std::size_t) {
                                               return batch::CaseStart<7>{0.0, y0, 400.0, 0.0};
                                             },
                                             st, out, {1, 0});
    return out[0];
  };
  batch::CaseResult<7> simd = fly(gto_geo::system<dvec, QLaw, Formulation::mee>(law));
  batch::CaseResult<7> scalar = fly(gto_geo::system<double, QLaw, Formulation::mee>(law));
  // the file gives the exhaust speed (14.9 / 0.0031), gto-geo-front none: compare dv apart
  const double c_m_s = 14.9 / 0.0031;
  EXPECT_EQ(nominal.result.dv_m_s, c_m_s * std::log(1.0 / nominal.result.y[6]));
  simd.dv_m_s = scalar.dv_m_s = nominal.result.dv_m_s;
  expect_same(nominal.result, simd, "file vs C++ (dvec)");
  expect_same(nominal.result, scalar, "file vs C++ (double)");
  std::printf("qlaw-nominal: %s, tof %.4f TU, final mass %.6f, %ld segments (C++: %.4f TU, %.6f)\n",
              nominal.status.c_str(), nominal.result.tof_s, nominal.result.y[6], nominal.result.steps, simd.tof_s,
              simd.y[6]);
  RecordProperty("tof_TU", std::to_string(nominal.result.tof_s));
  EXPECT_EQ(nominal.status, "converged");
  EXPECT_NEAR(nominal.result.tof_s / 107.82, 1.0, 0.02);   // pyqlaw, issue: 2 %
  EXPECT_NEAR(nominal.result.y[6] / 0.82246, 1.0, 0.003);  // pyqlaw, issue: 0.3 %

  // Recording changes nothing of the flight (same prototype but for the samples, its own group).
  const BatchCaseOutput& rec = by_name(r, "qlaw-nominal-recorded");
  expect_same(nominal.result, rec.result, "recorded twin");
  EXPECT_NE(rec.group, nominal.group);
  EXPECT_GT(rec.samples.size(), 400u);  // 108 TU / 0.25 TU
  // The +-10 % thrust cases share the nominal's group (one batch::run call) and differ from it.
  for (const char* n : {"qlaw-thrust-minus10", "qlaw-thrust-plus10"}) {
    EXPECT_EQ(by_name(r, n).group, nominal.group) << n;
    EXPECT_NE(by_name(r, n).result.tof_s, nominal.result.tof_s) << n;
  }
  EXPECT_EQ(by_name(r, "dag-nominal").group, by_name(r, "dag-thrust-plus10").group);
  EXPECT_EQ(r.groups, 3u);
  // Other Q-law weights and thresholds are set per lane (GuidedSystem::set_law_lane): same group,
  // and exactly the flight of a system whose law has those weights, flown alone.
  const BatchCaseOutput& fw = by_name(r, "qlaw-front-weights");
  EXPECT_EQ(fw.group, nominal.group);
  batch::CaseResult<7> own = fly(gto_geo::system<double, QLaw, Formulation::mee>(
      QLaw(gto_geo::qlaw_config({1.5, 3.0, 3.0, 2.0, 2.0}, 0.35, 0.1))));
  own.dv_m_s = fw.result.dv_m_s;
  expect_same(fw.result, own, "front weights vs their own law alone");
  EXPECT_NE(fw.result.tof_s, nominal.result.tof_s);
  for (const auto& o : r.cases)
    std::printf("  %-22s %-20s tof %8.3f TU  mass %.5f  group %zu\n", o.name.c_str(), o.status.c_str(), o.result.tof_s,
                o.result.y[6], o.group);
}

TEST(BatchCommand, SameResultsOnOneAndTwoThreadsAndInReverseOrder) {
  // Source: the batch engine's determinism (core/batch/batch_runner.hpp: a lane's arithmetic does
  // not depend on the other lanes), which the grouping must keep: a mixed list (Q-law and DAG at
  // several thrusts, held and adaptive, coasts) flown on 1 and 2 threads and with the cases in
  // reverse order gives identical results (==, every bit) case by case.
  const std::vector<std::string> cases = {
      "name = \"q0\"",
      "name = \"q1\"\nthruster = { thrust_n = 13.41 }",
      "name = \"q2\"\nthruster = { thrust_n = 16.39 }",
      "name = \"q3\"\nthruster = { thrust_n = 15.2 }",
      "name = \"q4\"\nthruster = { thrust_n = 14.0 }",
      "name = \"q5\"\nthruster = { thrust_n = 15.9 }",
      "name = \"d0\"\nlaw = \"dag\"",
      "name = \"d1\"\nlaw = \"dag\"\nthruster = { thrust_n = 16.39 }",
      "name = \"qa\"\nscheme = \"adaptive\"\nthruster = { thrust_n = 16.39 }",
      "name = \"c0\"\nlaw = \"coast\"\nduration_s = 30.0",
      "name = \"c1\"\nlaw = \"coast\"\nscheme = \"adaptive\"\nduration_s = 30.0",
  };
  std::vector<std::string> reversed(cases.rbegin(), cases.rend());
  const BatchRunResult one = run_batch(parse_batch_file(file_of(cases), "forward.toml"), 1);
  const BatchRunResult two = run_batch(parse_batch_file(file_of(cases), "forward.toml"), 2);
  const BatchRunResult rev = run_batch(parse_batch_file(file_of(reversed), "reversed.toml"), 2);
  ASSERT_EQ(one.cases.size(), cases.size());
  for (const BatchCaseOutput& o : one.cases) {
    ASSERT_FALSE(o.error) << o.name << ": " << o.status;
    expect_same(o.result, by_name(two, o.name).result, o.name + " 1 vs 2 threads");
    expect_same(o.result, by_name(rev, o.name).result, o.name + " forward vs reversed");
    std::printf("  %-3s %-18s tof %9.4f  mass %.6f  steps %ld\n", o.name.c_str(), o.status.c_str(), o.result.tof_s,
                o.result.y[6], o.result.steps);
  }
  EXPECT_EQ(by_name(one, "q0").status, "converged");
  EXPECT_EQ(by_name(one, "c0").status, "time_limit");
  EXPECT_EQ(one.groups, 5u);  // Q-law held, DAG held, Q-law adaptive, coast held, coast adaptive
}

TEST(BatchCommand, CoastReturnsToItsStartAfterOneKeplerPeriod) {
  // Source: the two-body closed form, period T = 2 pi sqrt(a^3 / mu): after T the state is the
  // start's. a = 8000 km, e = 0.1 about mu = 398600.4418 km^3/s^2, flown for T by both schemes.
  // Tolerances: the time limit is met to 1e-12 T (the held scheme shortens its last segment to it);
  // position within 1e-6 km and velocity within 1e-9 km/s of the start (the integrators' error
  // over one revolution: RK4 on 2.5 deg segments of true longitude, measured 8e-11 km, and DOP853
  // at 1e-12, measured 3.5e-8 km), mass and propellant exactly unchanged.
  const double a = 8000.0, mu = 398600.4418;
  const double period = two_pi * std::sqrt(a * a * a / mu);
  const std::string defaults = fmt::format(R"(
[defaults]
law = "coast"
keplerian = {{ a_km = 8000.0, e = 0.1, i_deg = 30.0, raan_deg = 40.0, argp_deg = 50.0, ta_deg = 60.0 }}
spacecraft = {{ mass_kg = 10.0 }}
forces = {{ mu_km3_s2 = 398600.4418, re_km = 6378.137 }}
duration_s = {:.17g}
rtol = 1e-12
atol = 1e-12
)",
                                           period);
  const BatchFile bf = parse_batch_file(
      file_of({"name = \"held\"", "name = \"adaptive\"\nscheme = \"adaptive\""}, defaults), "coast.toml");
  const BatchRunResult r = run_batch(bf, 1);
  const CartesianState<double> start = keplerian_to_cartesian(
      Keplerian<double>{a, 0.1, 30.0 * rad_per_deg, 40.0 * rad_per_deg, 50.0 * rad_per_deg, 60.0 * rad_per_deg}, mu);
  for (const BatchCaseOutput& o : r.cases) {
    ASSERT_FALSE(o.error) << o.status;
    EXPECT_EQ(o.status, "time_limit") << o.name;
    const double dr = norm(o.final_state.r_km - start.r_km), dv = norm(o.final_state.v_km_s - start.v_km_s);
    std::printf("%s: after T = %.6f s: |dr| = %.3e km, |dv| = %.3e km/s, t error %.3e s, %ld steps\n", o.name.c_str(),
                period, dr, dv, o.result.tof_s - period, o.result.steps);
    RecordProperty(o.name + "_dr_km", std::to_string(dr));
    EXPECT_NEAR(o.result.tof_s, period, 1e-12 * period) << o.name;
    EXPECT_LT(dr, 1e-6) << o.name;
    EXPECT_LT(dv, 1e-9) << o.name;
    EXPECT_EQ(o.result.y[6], 10.0) << o.name;
    EXPECT_EQ(o.result.propellant_kg, 0.0) << o.name;
    EXPECT_EQ(o.result.dv_m_s, 0.0) << o.name;
  }
}

TEST(BatchCommand, BadInputsNameTheFieldAndTheValue) {
  // Source: the error convention of DEVELOPERS.md and studies/batch/batch_file.hpp: each error
  // names the file, the TOML path, the value found and what is valid, with the line.
  const std::string good = "name = \"ok\"";
  {
    const InputError& e = error_of(file_of({"thruster = { thrust_n = 14.9, mdot_kg_s = 0.0031, thrust_nn = 2 }"}));
    EXPECT_EQ(e.where(), "bad.toml");
    EXPECT_EQ(e.field(), "case[0].thruster.thrust_nn");
    EXPECT_EQ(e.value(), "2");
    EXPECT_NE(e.valid().find("which takes: thrust_n, isp_s, mdot_kg_s"), std::string::npos) << e.what();
    EXPECT_NE(e.valid().find("(line "), std::string::npos) << e.what();
  }
  {
    const InputError& e = error_of(file_of({"thruster = { thrust_n = -1.0 }"}));
    EXPECT_EQ(e.field(), "case[0].thruster.thrust_n");
    EXPECT_EQ(e.value(), "-1");
    EXPECT_NE(e.valid().find("> 0"), std::string::npos) << e.what();
    std::printf("%s\n", e.what());
  }
  {
    // a bad value taken from [defaults] names the defaults' path (and the case)
    std::string d = kGtoGeoDefaults;
    d.replace(d.find("thrust_n = 14.9"), 15, "thrust_n = -14.9");
    const InputError& e = error_of(file_of({good}, d));
    EXPECT_EQ(e.field(), "defaults.thruster.thrust_n");
    EXPECT_EQ(e.value(), "-14.9");
    EXPECT_NE(e.valid().find("case 'ok'"), std::string::npos) << e.what();
  }
  {
    const InputError& e = error_of(file_of({"keplerian = { a_km = 0.6, e = 1.0, i_deg = 10.0 }"}));
    EXPECT_EQ(e.field(), "case[0].keplerian.e");
    EXPECT_EQ(e.value(), "1");
    EXPECT_NE(e.valid().find("[0, 1)"), std::string::npos) << e.what();
    std::printf("%s\n", e.what());
  }
  {
    std::string d = kGtoGeoDefaults;
    d.erase(d.find("keplerian = "), d.find("spacecraft = ") - d.find("keplerian = "));
    const InputError& e = error_of(file_of({good}, d));
    EXPECT_EQ(e.field(), "case[0].keplerian");
    EXPECT_EQ(e.value(), "missing");
    EXPECT_NE(e.valid().find("cartesian_km_km_s"), std::string::npos) << e.what();
    std::printf("%s\n", e.what());
  }
  {
    const InputError& e =
        error_of(file_of({"keplerian = { a_km = 0.6, e = 0.1, i_deg = 10.0 }\nmee = { p_km = 0.6 }"}));
    EXPECT_EQ(e.field(), "case[0].mee");
    EXPECT_EQ(e.value(), "a table");
    EXPECT_NE(e.valid().find("not both keplerian and mee"), std::string::npos) << e.what();
    std::printf("%s\n", e.what());
  }
  {
    const InputError& e = error_of(file_of({"law = \"coast\"\ncartesian_km_km_s = [1.0, 0.0, 0.0, 0.0, 2.0, 0.0]"}));
    EXPECT_EQ(e.field(), "case[0].cartesian_km_km_s");  // hyperbolic: v > sqrt(2 mu / r)
    EXPECT_NE(e.valid().find("ellipse"), std::string::npos) << e.what();
  }
  {
    const InputError& e = error_of(file_of({good, "name = \"ok\""}), 1);
    EXPECT_EQ(e.field(), "case[1].name");
    EXPECT_NE(e.valid().find("unique"), std::string::npos) << e.what();
  }
  {
    const InputError& e = error_of(file_of({"record_every_s = 1.0\nreference = \"nobody\""}));
    EXPECT_EQ(e.field(), "case[0].reference");
    EXPECT_EQ(e.value(), "\"nobody\"");
  }
  // file-level errors are fatal: syntax, an unknown top-level or [defaults] key, no cases
  EXPECT_THROW(parse_batch_file("[[case]]\nname = \n", "syntax.toml"), InputError);
  try {
    parse_batch_file(file_of({good}) + "\n[output]\nx = 1\n", "top.toml");
    ADD_FAILURE() << "no error for [output]";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "output");
  }
  try {
    std::string d = kGtoGeoDefaults;
    d.replace(d.find("duration_s"), 10, "duraton_s");
    parse_batch_file(file_of({good}, d), "defaults.toml");
    ADD_FAILURE() << "no error for defaults.duraton_s";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "defaults.duraton_s");
  }
  EXPECT_THROW(parse_batch_file(kGtoGeoDefaults, "nocase.toml"), InputError);

  // A bad case among good ones: a status row; the others are flown.
  const BatchFile bf = parse_batch_file(
      file_of({"name = \"a\"\nlaw = \"coast\"\nduration_s = 10.0", "name = \"b\"\nthruster = { thrust_n = -1.0 }",
               "name = \"c\"\nlaw = \"coast\"\nduration_s = 20.0"}),
      "mixed.toml");
  const BatchRunResult r = run_batch(bf, 2);
  ASSERT_EQ(r.cases.size(), 3u);
  EXPECT_EQ(r.cases[0].status, "time_limit");
  EXPECT_EQ(r.cases[2].status, "time_limit");
  EXPECT_NEAR(r.cases[2].result.tof_s, 20.0, 1e-12 * 20.0);  // the held scheme meets the time limit to 1e-12
  EXPECT_EQ(r.cases[1].status.rfind("input_error: ", 0), 0u) << r.cases[1].status;
  EXPECT_NE(r.cases[1].status.find("case[1].thruster.thrust_n = -1"), std::string::npos) << r.cases[1].status;
}

TEST(BatchCommand, SamplesFileColumnsAndRicAgainstTheReference) {
  // Source: core/frames/ric.hpp's relative_ric: a case against itself is exactly 0 (r_d - r_c = 0),
  // and a deputy delta = 0.1 deg behind on the same circular orbit starts at
  // (-a (1 - cos delta), -a sin delta, 0) in the chief's RIC frame (geometry; tolerance 1e-9 km).
  // The samples file has the columns of batch::sample_rows with units, one row per
  // record_every_s from t = 0 and one at the end (600 s at 60 s: 11 rows).
  const std::string dir = std::string(LOTUS_BINARY_DIR) + "/test_batch_command/samples";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/leo.toml";
  std::ofstream(file) << R"(
[defaults]
law = "coast"
spacecraft = { mass_kg = 10.0 }
forces = { preset = "two-body" }
keplerian = { a_km = 6878.137, e = 0.0, i_deg = 51.6, raan_deg = 30.0 }
duration_s = 600.0
record_every_s = 60.0
[[case]]
name = "chief"
reference = "chief"
[[case]]
name = "deputy"
keplerian = { a_km = 6878.137, e = 0.0, i_deg = 51.6, raan_deg = 30.0, ta_deg = -0.1 }
reference = "chief"
[[case]]
name = "plain"
[[case]]
name = "twin"
record_every_s = 30.0
reference = "chief"
)";
  BatchCommandOptions opt;
  opt.file = file;
  opt.out_dir = dir + "/out";
  opt.overwrite = true;  // a rerun replaces its own earlier files (studies/output/README.md)
  opt.threads = 1;
  std::ostringstream out, err;
  EXPECT_EQ(batch_command(opt, out, err), 0) << err.str();
  auto read = [](const std::string& path) {
    std::ifstream f(path);
    std::vector<std::vector<std::string>> rows;
    for (std::string line; std::getline(f, line);) rows.push_back(split(line));
    return rows;
  };
  const std::string header =
      "t_s,x_km,y_km,z_km,vx_km_s,vy_km_s,vz_km_s,a_km,e,i_deg,raan_deg,argp_deg,ta_deg,mass_kg,alpha_deg,beta_deg,"
      "throttle";
  const std::string ric = ",ric_r_km,ric_i_km,ric_c_km,ric_vr_km_s,ric_vi_km_s,ric_vc_km_s";
  const auto chief = read(opt.out_dir + "/samples/chief.csv");
  const auto deputy = read(opt.out_dir + "/samples/deputy.csv");
  const auto plain = read(opt.out_dir + "/samples/plain.csv");
  ASSERT_EQ(chief.size(), 12u);  // header + 11 rows
  ASSERT_EQ(deputy.size(), 12u);
  ASSERT_EQ(plain.size(), 12u);
  EXPECT_EQ(chief[0], split(header + ric));
  EXPECT_EQ(plain[0], split(header));
  for (std::size_t i = 1; i < chief.size(); ++i) {
    ASSERT_EQ(chief[i].size(), 23u);
    for (std::size_t j = 17; j < 23; ++j)
      EXPECT_EQ(std::stod(chief[i][j]), 0.0) << "row " << i << " column " << chief[0][j];
  }
  EXPECT_EQ(std::stod(chief.back()[0]), 600.0);
  const double a = 6878.137, delta = 0.1 * rad_per_deg;
  const double r0 = std::stod(deputy[1][17]), i0 = std::stod(deputy[1][18]), c0 = std::stod(deputy[1][19]);
  std::printf("deputy at t = 0: RIC (%.9f, %.9f, %.3e) km; closed form (%.9f, %.9f, 0)\n", r0, i0, c0,
              -a * (1 - std::cos(delta)), -a * std::sin(delta));
  EXPECT_NEAR(r0, -a * (1.0 - std::cos(delta)), 1e-9);
  EXPECT_NEAR(i0, -a * std::sin(delta), 1e-9);
  EXPECT_NEAR(c0, 0.0, 1e-9);
  // The chief's twin (the same start) sampled every 30 s: between the chief's 60 s samples the
  // chief's state is cubic Hermite, whose position error is at most h^4 / 384 max |d4r/dt4| =
  // h^4 n^4 a / 384 on a circle (h = 60 s: 0.35 m); tolerance 1e-3 km on the RIC position at the
  // midpoints, exactly 0 at the chief's own sample times.
  const auto twin = read(opt.out_dir + "/samples/twin.csv");
  ASSERT_EQ(twin.size(), 22u);  // header + 0, 30, ..., 570 s + the end
  double worst_mid = 0.0;
  for (std::size_t i = 1; i < twin.size(); ++i) {
    const double d = std::hypot(std::stod(twin[i][17]), std::stod(twin[i][18]), std::stod(twin[i][19]));
    if (i % 2 == 1 || i + 1 == twin.size())
      EXPECT_EQ(d, 0.0) << "t = " << twin[i][0];
    else
      worst_mid = std::max(worst_mid, d);
  }
  std::printf("twin against the chief between its samples: %.3e km at worst\n", worst_mid);
  EXPECT_LT(worst_mid, 1e-3);
  EXPECT_GT(worst_mid, 0.0);  // the midpoints are interpolated, not looked up
  // cases.csv: one row per case with the documented columns
  const auto cases = read(opt.out_dir + "/cases.csv");
  ASSERT_EQ(cases.size(), 5u);
  EXPECT_EQ(cases[0].size(), 24u);
  EXPECT_EQ(cases[0][3], "law");
  EXPECT_EQ(cases[2][1], "deputy");
  EXPECT_EQ(cases[2][2], "time_limit");
  EXPECT_TRUE(std::filesystem::exists(opt.out_dir + "/summary.json"));
}
