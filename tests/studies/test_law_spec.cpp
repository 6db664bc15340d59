// One law spec (studies/legs/law_spec.hpp) with one TOML reader (studies/scenario/law_tables.hpp)
// for the scenario's [phase.law] and the batch file's law tables.
//  * The shorthand's expansion (studies/legs/leg_laws.hpp leg_law_settings + aim_law) is the law
//    configuration the mission leg flew before the spec existed, field for field (exact
//    comparisons): reference, the formulas of guided_leg.hpp ("Law settings") written out here.
//  * A scenario's law table reaches the spec with the batch file's check: the same key, the same
//    value accepted or rejected with the same message; the leg's own keys (targets, tolerances)
//    are not taken from a scenario.
//  * Kluever and the classical Q-law are reachable from a scenario (method and compare).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "studies/batch/batch_file.hpp"
#include "studies/legs/leg_laws.hpp"
#include "studies/scenario/scenario_file.hpp"
#include "studies/scenario/toml_reader.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {

const std::string kScenario = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/debris_chase.toml";

std::string scenario_with_law(const std::string& method, const std::string& law_tables) {
  std::string text = toml_reader::read_text_file(kScenario);
  // the debris_chase transfer phase flies `method` and compares nothing; law_tables follow its [phase.law]
  const std::string m = "method = \"impulsive\"";
  text.replace(text.find(m), m.size(), "method = \"" + method + "\"");
  const std::string c = "compare = [\"optimal-split\", \"at-second-burn\", \"finite-burn\", \"dag\", \"qlaw\"]";
  text.replace(text.find(c), c.size(), "compare = []");
  const std::string l = "[phase.law]";
  const std::size_t at = text.find("\n[[phase]]", text.find(l));
  text.insert(at, "\n" + law_tables + "\n");
  return text;
}

std::string field_of(const std::string& text) {
  try {
    parse_scenario(text, "s.toml");
  } catch (const InputError& e) {
    std::printf("InputError: %s\n", e.what());
    return e.field();
  }
  return "no error";
}

}  // namespace

// The shorthand (w_a, w_e, w_i, eta_min, qlaw_k and the tolerances) expands to the Q-law and DAG
// configurations of guided_leg.hpp's "Law settings", exactly.
TEST(LawSpec, ShorthandExpandsToTheLegsLaws) {
  LawSpec law;
  law.a_tol_km = 1.5, law.e_tol = 4e-4, law.i_tol_deg = 0.02;
  law.w_a = 1.0, law.w_e = 0.7, law.w_i = 2.5, law.eta_min = 0.3, law.qlaw_k = 80.0;
  const double mu = 398600.4415, i_tol = 0.02 * rad_per_deg;
  const Keplerian<double> target{7046.14, 0.001, 98.3 * rad_per_deg, 0.0, 0.4, 0.0};
  const Keplerian<double> k0{6928.14, 0.00472, 95.0 * rad_per_deg, 2.45, 3.78, 2.1};
  const double raan_t = 2.4499;
  const LegAim aim{mu, k0, target, raan_t, true};

  // Q-law: target (a, f, g, h, k) with f + i g = e exp(i (raan + argp)), h + i k = tan(i/2) exp(i raan)
  QLawConfig q;
  q.mu_km3_s2 = mu;
  const double th = std::tan(0.5 * target.i), lp = raan_t + target.argp;
  q.target = {target.a_km,           target.e * std::cos(lp), target.e * std::sin(lp),
              th * std::cos(raan_t), th * std::sin(raan_t),   0.0};
  q.weights = {1.0, 0.7, 0.7, 2.5, 2.5};
  q.tolerances = {1.5, 4e-4, 4e-4, 0.5 * i_tol, 0.5 * i_tol};
  q.shaping.k = 80.0;
  q.coasting = {0.01, 0.3, 36};
  EXPECT_TRUE(std::get<QLawSpec>(aim_law(leg_law_settings(law, "qlaw"), aim)).config == q);

  // DAG: a, e, i (and the RAAN at raan_t with i's tolerance, weight and threshold, efficiency-
  // weighted blend at kBlendEtaMin when raan_on), initial elements the start
  DagParams p;
  p.mu_km3_s2 = mu;
  p.initial = k0;
  p.a_km = dag_target(target.a_km, 1.5, 1.0, 0.3);
  p.e = dag_target(target.e, 4e-4, 0.7, 0.3);
  p.i_rad = dag_target(target.i, i_tol, 2.5, 0.3);
  p.raan_rad = dag_target(raan_t, i_tol, 2.5, 0.3);
  p.blend = DagBlend::efficiency_weighted;
  p.blend_eta_min = kBlendEtaMin;
  EXPECT_TRUE(std::get<DagSpec>(aim_law(leg_law_settings(law, "dag"), aim)).params == p);
  // without raan_on: the published blend, no RAAN target
  LegAim free = aim;
  free.raan_on = false;
  p.raan_rad = {};
  p.blend = DagBlend::published;
  p.blend_eta_min = 0.0;
  EXPECT_TRUE(std::get<DagSpec>(aim_law(leg_law_settings(law, "dag"), free)).params == p);

  // Kluever: a, e, i at the tolerances and weights (no threshold)
  KlueverParams k;
  k.mu_km3_s2 = mu;
  k.a_km = kluever_target(target.a_km, 1.5, 1.0);
  k.e = kluever_target(target.e, 4e-4, 0.7);
  k.i_rad = kluever_target(target.i, i_tol, 2.5);
  EXPECT_TRUE(std::get<KlueverSpec>(aim_law(leg_law_settings(law, "kluever"), aim)).params == k);

  // A design over the spec sets what the shorthand sets: the same configuration as the shorthand
  LawSpec other = law;
  other.w_e = 1.9, other.w_i = 0.4, other.eta_min = 0.6;
  for (const char* name : {"qlaw", "dag"}) {
    LawSettings s = leg_law_settings(law, name);
    apply_design(s, 0.6, 1.0, 1.9, 0.4);
    const LawSettings a = aim_law(s, aim), b = aim_law(leg_law_settings(other, name), aim);
    if (std::holds_alternative<QLawSpec>(a)) {
      EXPECT_TRUE(std::get<QLawSpec>(a).config == std::get<QLawSpec>(b).config) << name;
    } else {
      EXPECT_TRUE(std::get<DagSpec>(a).params == std::get<DagSpec>(b).params) << name;
    }
  }
  EXPECT_THROW(leg_law_settings(law, "coast"), InputError);
  EXPECT_THROW(leg_law_settings(law, "bang-bang"), InputError);
}

// A scenario's law table goes through the batch file's reader: its values reach the spec over the
// shorthand, and a bad value is rejected with the batch file's message (the same check).
TEST(LawSpec, ScenarioLawTablesUseTheBatchFilesReader) {
  const Scenario s = parse_scenario(scenario_with_law("qlaw",
                                                      "[phase.law.qlaw]\nweights = { f = 2.0 }\n"
                                                      "shaping = { w_p = 0.0, m = 2.5 }\n"
                                                      "coasting = { eta_abs = 0.05, samples = 72 }\n"
                                                      "[phase.law.dag]\nblend = \"efficiency_weighted\"\n"
                                                      "i_deg = { weight = 3.0 }\n"
                                                      "[phase.law.kluever]\nhold_band = 2.0\n"
                                                      "e = { weight = 0.5 }\n"),
                                    "s.toml");
  const LawSpec& law = s.phases[0].law;
  ASSERT_TRUE(law.tables);
  const QLawConfig q = std::get<QLawSpec>(leg_law_settings(law, "qlaw")).config;
  // the table's values, and the shorthand's where it is silent
  EXPECT_EQ(q.weights[0], 1.0);
  EXPECT_EQ(q.weights[1], 2.0);
  EXPECT_EQ(q.weights[2], 1.0);
  EXPECT_EQ(q.shaping.w_p, 0.0);
  EXPECT_EQ(q.shaping.m, 2.5);
  EXPECT_EQ(q.shaping.k, 100.0);  // qlaw_k's default
  EXPECT_EQ(q.coasting.eta_abs, 0.05);
  EXPECT_EQ(q.coasting.eta_rel, 0.0);  // eta_min
  EXPECT_EQ(q.coasting.samples, 72);
  const DagParams d = std::get<DagSpec>(leg_law_settings(law, "dag")).params;
  EXPECT_EQ(d.blend, DagBlend::efficiency_weighted);
  EXPECT_EQ(d.i_rad.weight, 3.0);
  EXPECT_EQ(d.i_rad.tol, 0.01 * rad_per_deg);  // the leg's i_tol_deg
  EXPECT_EQ(d.a_km.weight, 1.0);
  const KlueverParams k = std::get<KlueverSpec>(leg_law_settings(law, "kluever")).params;
  EXPECT_EQ(k.hold_band, 2.0);
  EXPECT_EQ(k.e.weight, 0.5);
  EXPECT_EQ(k.e.tol, 5e-4);  // the leg's e_tol
  // no table: the shorthand (the classical Q-law here)
  const QLawKeplerianConfig c = std::get<QLawKeplerianSpec>(leg_law_settings(law, "qlaw-keplerian")).config;
  EXPECT_EQ(c.weights[2], 1.0);
  EXPECT_EQ(c.weights[4], 0.0);

  // The same bad value in both files: the same message (the batch file's reader checks both).
  const std::string bad_scenario = field_of(scenario_with_law("qlaw", "[phase.law.qlaw]\nshaping = { k = 400.0 }\n"));
  EXPECT_EQ(bad_scenario, "phase[0].law.qlaw.shaping.k");
  std::string batch_msg, scenario_msg;
  try {
    parse_scenario(scenario_with_law("qlaw", "[phase.law.qlaw]\nshaping = { k = 400.0 }\n"), "s.toml");
  } catch (const InputError& e) {
    scenario_msg = e.valid();
  }
  const BatchFile bf = parse_batch_file(
      "[[case]]\nlaw = \"qlaw\"\nkeplerian = { a_km = 7000.0, e = 0.001, i_deg = 98.0 }\n"
      "spacecraft = { mass_kg = 20.0, dry_mass_kg = 15.0 }\nthruster = { thrust_n = 0.1, isp_s = 220.0 }\n"
      "forces = { preset = \"two-body\" }\nduration_s = 1000.0\n"
      "qlaw = { target = { a_km = 7100.0 }, shaping = { k = 400.0 } }\n",
      "b.toml");
  ASSERT_TRUE(bf.cases[0].error);
  batch_msg = bf.cases[0].error->valid();
  EXPECT_EQ(bf.cases[0].error->field(), "case[0].qlaw.shaping.k");
  std::printf("scenario: %s\nbatch:    %s\n", scenario_msg.c_str(), batch_msg.c_str());
  // the valid text up to the notes (phase / case name and line) is the same
  EXPECT_EQ(scenario_msg.substr(0, scenario_msg.find(" (")), batch_msg.substr(0, batch_msg.find(" (")));

  // The leg's own settings are not taken from a scenario's table (its targets and tolerances are
  // the target orbit's and [phase.law]'s), nor is a typo.
  EXPECT_EQ(field_of(scenario_with_law("dag", "[phase.law.dag]\na_km = { value = 7000.0 }\n")),
            "phase[0].law.dag.a_km.value");
  EXPECT_EQ(field_of(scenario_with_law("qlaw", "[phase.law.qlaw]\ntarget = { a_km = 7000.0 }\n")),
            "phase[0].law.qlaw.target");
  EXPECT_EQ(field_of(scenario_with_law("qlaw", "[phase.law.qlaw]\nweights = { x = 1.0 }\n")),
            "phase[0].law.qlaw.weights.x");
  EXPECT_EQ(field_of(scenario_with_law("kluever", "[phase.law.kluever]\ne = { weight = 0.0 }\n")),
            "phase[0].law.kluever.e.weight");
  EXPECT_EQ(field_of(scenario_with_law("kluever", "kluever = 3\n")), "phase[0].law.kluever");
}

// Kluever and the classical Q-law are transfer methods of a scenario (and alternatives to compare).
TEST(LawSpec, KlueverAndClassicalQlawAreScenarioMethods) {
  for (const char* m : {"kluever", "qlaw-keplerian"}) {
    const Scenario s = parse_scenario(scenario_with_law(m, ""), "s.toml");
    EXPECT_EQ(s.phases[0].method, m);
  }
  std::string text = toml_reader::read_text_file(kScenario);
  const std::string c = "compare = [\"optimal-split\", \"at-second-burn\", \"finite-burn\", \"dag\", \"qlaw\"]";
  text.replace(text.find(c), c.size(), "compare = [\"kluever\", \"qlaw-keplerian\"]");
  const Scenario s = parse_scenario(text, "s.toml");
  ASSERT_EQ(s.phases[0].compare.size(), 2u);
  EXPECT_EQ(s.phases[0].compare[0], "kluever");
}

// The batch file's classical Q-law table (new with the shared reader): its values in the spec.
TEST(LawSpec, BatchFileTakesTheClassicalQlaw) {
  const BatchFile bf = parse_batch_file(
      "[[case]]\nlaw = \"qlaw-keplerian\"\nkeplerian = { a_km = 7000.0, e = 0.001, i_deg = 98.0 }\n"
      "spacecraft = { mass_kg = 20.0, dry_mass_kg = 15.0 }\nthruster = { thrust_n = 0.1, isp_s = 220.0 }\n"
      "forces = { preset = \"two-body\" }\nduration_s = 1000.0\n"
      "[case.qlaw-keplerian]\ntarget = { a_km = 7100.0, e = 0.01, i_deg = 97.0 }\n"
      "weights = { a = 1.0, e = 1.0, i = 2.0 }\ntolerances = { i_deg = 0.05 }\ne_floor = 1e-3\n",
      "b.toml");
  ASSERT_FALSE(bf.cases[0].error) << bf.cases[0].error->what();
  const QLawKeplerianConfig& c = std::get<QLawKeplerianSpec>(bf.cases[0].spec->law).config;
  EXPECT_EQ(c.target.a_km, 7100.0);
  EXPECT_EQ(c.target.i, 97.0 * rad_per_deg);
  EXPECT_EQ(c.weights[2], 2.0);
  EXPECT_EQ(c.tolerances[2], 0.05 * rad_per_deg);
  EXPECT_EQ(c.tolerances[0], 10.0);  // the law's default
  EXPECT_EQ(c.e_floor, 1e-3);
  EXPECT_EQ(law_name(bf.cases[0].spec->law), "qlaw-keplerian");
}
