// Kluever's blended law reached from a batch file (`law = "kluever"`, studies/batch/batch_file.cpp):
// a case read from TOML flies bit for bit as the same law and system built in C++, both schemes
// reproduce REFERENCES case 10's a raise on a circle, and bad kluever tables are InputErrors that
// name the field and the value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/constants/constants.hpp"
#include "core/dynamics/guided_system.hpp"
#include "core/guidance/kluever.hpp"
#include "core/integrators/rk_engine.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "studies/batch/batch_command.hpp"
#include "studies/batch/batch_file.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {

// REFERENCES case 10: a = 24396 -> 42164 km on a circle, thrust 89 mN, Isp 1650 s, m0 = 367 kg
// (300 kg dry), two-body (mu = 398600.4418 km^3/s^2, Re = 6378.137 km): 21.3 kg (Edelbaum's
// tangential spiral, v0 - v1 = 0.96746 km/s).
const char* const kDefaults = R"(
[defaults]
law = "kluever"
duration_s = 8640000.0
keplerian = { a_km = 24396.0, e = 0.0, i_deg = 0.0 }
spacecraft = { mass_kg = 367.0, dry_mass_kg = 300.0 }
thruster = { thrust_n = 0.089, isp_s = 1650.0 }
forces = { mu_km3_s2 = 398600.4418, re_km = 6378.137 }
kluever = { a_km = { value = 42164.0, tol = 20.0 } }
)";

std::string file_of(const std::string& cases) { return std::string(kDefaults) + cases; }

const InputError& error_of(const std::string& case_text) {
  static BatchFile f;
  f = parse_batch_file(file_of("\n[[case]]\n" + case_text + "\n"), "bad.toml");
  if (!f.cases.at(0).error) throw std::runtime_error("the case has no error");
  return *f.cases.at(0).error;
}

}  // namespace

TEST(BatchKluever, AdaptiveCaseIsBitForBitTheCppSystem) {
  // The file's adaptive case (DOP853 on the Cartesian state, rtol = atol = 1e-10) against
  // GuidedSystem<double, Kluever> built here with the same values: equal to the last bit
  // (tolerance 0), and REFERENCES case 10's 21.3 +- 0.5 kg.
  const BatchFile bf = parse_batch_file(file_of("\n[[case]]\nname = \"adaptive\"\nscheme = \"adaptive\"\n"), "k.toml");
  ASSERT_TRUE(bf.cases.at(0).spec) << bf.cases.at(0).error->what();
  EXPECT_TRUE(std::holds_alternative<KlueverSpec>(bf.cases[0].spec->law));
  const BatchRunResult r = run_batch(bf, 1);
  const BatchCaseOutput& o = r.cases.at(0);

  GuidedSystem<double, Kluever> sys;
  sys.forces.gravity = {GravityModel{398600.4418, 6378.137, {}}, 0};
  KlueverParams p;
  p.mu_km3_s2 = 398600.4418;
  p.a_km = kluever_target(42164.0, 20.0);
  sys.law = Kluever(p);
  sys.thrust_n = 0.089;
  sys.mdot_kg_s = 0.089 / (1650.0 * g0_m_s2);
  sys.dry_mass_kg = 300.0;
  ode::Settings s;
  s.rtol = s.atol = 1e-10;
  ode::Engine<ode::Dop853, GuidedSystem<double, Kluever>, double> eng(sys, s);
  const CartesianState<double> x0 =
      keplerian_to_cartesian(Keplerian<double>{24396.0, 0.0, 0.0, 0.0, 0.0, 0.0}, p.mu_km3_s2);
  eng.start(0.0, {x0.r_km.x, x0.r_km.y, x0.r_km.z, x0.v_km_s.x, x0.v_km_s.y, x0.v_km_s.z, 367.0}, 8640000.0);
  eng.run();
  std::printf("batch file adaptive: %s after %.4f d, propellant %.4f kg (C++: %s after %.4f d, %.4f kg)\n",
              o.status.c_str(), o.result.t_s / 86400.0, o.result.propellant_kg,
              std::string(to_string(eng.outcome())).c_str(), eng.t() / 86400.0, 367.0 - eng.y()[6]);
  EXPECT_EQ(o.status, "converged");
  EXPECT_EQ(o.law, "kluever");
  EXPECT_EQ(o.result.t_s, eng.t());
  EXPECT_EQ(o.result.steps, eng.steps());
  for (int q = 0; q < 7; ++q) EXPECT_EQ(o.result.y[q], eng.y()[q]) << "y[" << q << "]";
  EXPECT_NEAR(o.result.propellant_kg, 21.3, 0.5);
}

TEST(BatchKluever, HeldSchemeReproducesTheTangentialSpiral) {
  // The default scheme (held control in modified equinoctial elements, 2.5 deg segments) for the
  // same case: REFERENCES case 10's 21.3 +- 0.5 kg, and dv within 0.1 % of Edelbaum's for the a
  // reached (as the adaptive flight, tests/core/test_kluever.cpp: the spiral is quasi-circular).
  const BatchFile bf = parse_batch_file(file_of("\n[[case]]\nname = \"held\"\n"), "k.toml");
  ASSERT_TRUE(bf.cases.at(0).spec) << bf.cases.at(0).error->what();
  const BatchRunResult r = run_batch(bf, 1);
  const BatchCaseOutput& o = r.cases.at(0);
  const double edel = edelbaum_dv(398600.4418, 24396.0, o.final_elements.a_km, 0.0) * 1e3;
  std::printf("batch file held: %s after %.4f d, propellant %.4f kg, dv %.3f m/s vs Edelbaum %.3f m/s (a = %.3f km)\n",
              o.status.c_str(), o.result.t_s / 86400.0, o.result.propellant_kg, o.result.dv_m_s, edel,
              o.final_elements.a_km);
  EXPECT_EQ(o.status, "converged");
  EXPECT_NEAR(o.result.propellant_kg, 21.3, 0.5);
  EXPECT_NEAR(o.result.dv_m_s / edel, 1.0, 1e-3);
}

TEST(BatchKluever, CasesThatDifferInWeightsFlyInTheirOwnGroups) {
  // The law has no per-lane parameters: cases with other weights need their own batch-engine
  // call (prototype_key differs), cases with the same configuration share one.
  const BatchFile bf =
      parse_batch_file(file_of("\n[[case]]\nname = \"a\"\n[[case]]\nname = \"b\"\n[[case]]\nname = \"c\"\n"
                               "kluever = { a_km = { value = 42164.0, tol = 20.0, weight = 2.0 } }\n"),
                       "k.toml");
  for (const auto& c : bf.cases) ASSERT_TRUE(c.spec) << c.error->what();
  EXPECT_EQ(prototype_key(*bf.cases[0].spec), prototype_key(*bf.cases[1].spec));
  EXPECT_NE(prototype_key(*bf.cases[0].spec), prototype_key(*bf.cases[2].spec));
}

TEST(BatchKluever, BadTablesNameTheFieldAndTheValue) {
  // DEVELOPERS.md: an InputError names the file, the field (its TOML path), the value and what
  // would be valid.
  {
    const InputError& e = error_of("kluever = { i_deg = { value = 200.0, tol = 0.1 } }");
    std::printf("%s\n", e.what());
    EXPECT_EQ(e.where(), "bad.toml");
    EXPECT_EQ(e.field(), "case[0].kluever.i_deg.value");
    EXPECT_EQ(e.value(), "200");
  }
  {
    const InputError& e = error_of("kluever = { a_km = { value = 42164.0, tol = 20.0, weight = 0.0 } }");
    std::printf("%s\n", e.what());
    EXPECT_EQ(e.field(), "case[0].kluever.a_km.weight");
  }
  {
    const InputError& e = error_of("kluever = { a_km = { value = 42164.0, tol = 20.0, on = false } }");
    std::printf("%s\n", e.what());
    EXPECT_EQ(e.field(), "case[0].kluever.a_km");
  }
  {
    const InputError& e = error_of("kluever = { a_km = { value = 42164.0, tol = 20.0 }, raan_deg = { value = 1.0 } }");
    std::printf("%s\n", e.what());
    EXPECT_EQ(e.field(), "case[0].kluever.raan_deg");
  }
  {
    const InputError& e = error_of("law = \"dag\"");  // a kluever table of the defaults is fine, a dag one is missing
    std::printf("%s\n", e.what());
    EXPECT_EQ(e.field(), "case[0].dag");
  }
  {
    const InputError& e = error_of(
        "law = \"qlaw\"\nqlaw = { target = { a_km = 42164.0 } }\nkluever = { e = { value = 0.1, tol = 1e-3 } }");
    std::printf("%s\n", e.what());
    EXPECT_EQ(e.field(), "case[0].kluever");
  }
}
