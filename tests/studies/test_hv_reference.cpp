// The hypervolume reference of `lotus pareto` derived from the problem (studies/pareto/
// pareto_command.hpp): tof = the largest start delay + the leg's time limit, propellant = min(the
// mass flow at the largest thrust F / (Isp g0) (the rocket mass-flow relation, Sutton & Biblarz,
// 9th ed., eq. 2-5 with c = Isp g0) over the time limit, the start mass). Checked on the debris case
// (studies/scenarios/debris_chase.toml) and the 6U raise (studies/scenarios/cubesat_6u_raise.toml)
// against those closed forms (1e-12 relative: the same three products), a given reference is used
// as given, and a small seeded run keeps every converged leg inside the derived reference (the
// bound the rule claims) and names it in summary.json.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/constants/constants.hpp"
#include "studies/pareto/pareto_command.hpp"

using namespace lotus;
using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {
const std::string kDebris = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/debris_chase.toml";
const std::string k6U = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/cubesat_6u_raise.toml";

ParetoOptions options(const std::string& file) {
  ParetoOptions o;
  o.file = file;
  o.quiet = true;
  return o;
}
}  // namespace

TEST(HvReference, DerivedFromTheDebrisCase) {
  // debris_chase.toml: max_duration_s 30 d, thrust 0.1 N, Isp 220 s, start mass 23.5 + 0.48 kg.
  std::string source;
  const std::array<double, 2> r = hv_reference_of(options(kDebris), &source);
  const double burn_kg = 0.1 / (220.0 * g0_m_s2) * 2592000.0;  // 120.1 kg: more than the spacecraft
  std::printf("debris: reference %.6f d, %.6f kg (thrusting the whole limit: %.3f kg); %s\n", r[0], r[1], burn_kg,
              source.c_str());
  EXPECT_NEAR(r[0], 30.0, 1e-12 * 30.0);
  EXPECT_NEAR(r[1], 23.98, 1e-12 * 23.98);  // the start mass bounds it
  EXPECT_EQ(source.rfind("derived: ", 0), 0u) << source;
  // a start delay range adds its upper end to the time
  ParetoOptions d = options(kDebris);
  d.start_delay_days = "0:2";
  EXPECT_NEAR(hv_reference_of(d)[0], 32.0, 1e-12 * 32.0);
  // given: used as given
  ParetoOptions g = options(kDebris);
  g.hv_reference = {8.0, 8.0};
  EXPECT_EQ(hv_reference_of(g, &source), (std::array<double, 2>{8.0, 8.0}));
  EXPECT_EQ(source, "given: --hv-reference");
}

TEST(HvReference, DerivedFromThe6UCase) {
  // cubesat_6u_raise.toml: max_duration_s 5 d, thrust 0.1 N, Isp 220 s, start mass 10.5 + 1.5 kg.
  const std::array<double, 2> r = hv_reference_of(options(k6U));
  std::printf("6U: reference %.6f d, %.6f kg\n", r[0], r[1]);
  EXPECT_NEAR(r[0], 5.0, 1e-12 * 5.0);
  EXPECT_NEAR(r[1], 12.0, 1e-12 * 12.0);  // 20.0 kg at full thrust: the start mass bounds it
  // at a tenth of the thrust the mass flow over the limit is the bound: 0.01 / (220 g0) x 432000 s
  ParetoOptions t = options(k6U);
  t.thrust_n = "0.01";
  const double expected = 0.01 / (220.0 * g0_m_s2) * 432000.0;
  const std::array<double, 2> rt = hv_reference_of(t);
  std::printf("6U at 0.01 N: reference %.6f kg (mdot t = %.6f kg)\n", rt[1], expected);
  EXPECT_NEAR(rt[1], expected, 1e-12 * expected);
}

TEST(HvReference, EveryConvergedLegOfASmallRunLiesInside) {
  // 6U raise, Q-law, population 4, one generation, no refinement: 8 legs.
  ParetoOptions o = options(k6U);
  o.laws = {"qlaw"};
  o.population = 4;
  o.generations = 1;
  o.eps_points = 0;
  o.seed = 3;
  o.out_dir = (fs::path(LOTUS_BINARY_DIR) / "test_hv_reference").string();
  o.overwrite = true;
  const ParetoResult res = run_pareto(o);
  ASSERT_EQ(res.laws.size(), 1u);
  std::printf("6U run: %zu legs flown, %zu converged, front %zu, hypervolume %.6f d kg against (%.3f d, %.3f kg)\n",
              res.laws[0].evaluations, res.laws[0].converged, res.laws[0].front.size(), res.laws[0].hypervolume,
              res.hv_reference[0], res.hv_reference[1]);
  EXPECT_EQ(res.hv_reference, hv_reference_of(options(k6U)));
  for (const ParetoLeg& l : res.laws[0].front) {
    EXPECT_LT(l.tof_days, res.hv_reference[0]);  // the rule's claim: no converged leg beyond it
    EXPECT_LT(l.propellant_kg, res.hv_reference[1]);
  }
  std::ifstream in(fs::path(o.out_dir) / "summary.json");
  std::stringstream s;
  s << in.rdbuf();
  const auto j = nlohmann::json::parse(s.str());
  EXPECT_EQ(j["hv_reference"]["tof_days"].get<double>(), res.hv_reference[0]);
  EXPECT_EQ(j["hv_reference"]["propellant_kg"].get<double>(), res.hv_reference[1]);
  EXPECT_EQ(j["hv_reference"]["source"].get<std::string>().rfind("derived: ", 0), 0u);
}
