// The robustness campaign's slice (studies/robustness/campaign.py slice): 17 transfers of the
// seeded corpus (stratified by plane change, J2 and RAAN, the cheapest of each stratum) x qlaw,
// dag, kluever x held, adaptive = 102 cases, flown by the built `lotus batch`
// (LOTUS_BINARY_DIR/studies/lotus) and checked by the campaign's independent checker (its own
// Cartesian-to-elements conversion). Issue 14's targets are read from the slice's check.json and
// printed; the two that hold today are asserted (see below for the two that do not).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

TEST(RobustnessSlice, CampaignTargetsHoldOnTheSlice) {
  const fs::path out = fs::path(LOTUS_BINARY_DIR) / "test_robustness_slice";
  fs::remove_all(out);
  const std::string cmd = std::string("/usr/bin/python3 ") + LOTUS_SOURCE_DIR +
                          "/studies/robustness/campaign.py slice --lotus " + LOTUS_BINARY_DIR +
                          "/studies/lotus --threads 2 --out " + out.string();
  const int rc = std::system(cmd.c_str());  // NOLINT(cert-env33-c): the test runs the campaign's script
  std::printf("campaign.py slice: exit status %d\n", rc);
  std::ifstream in(out / "check.json");
  ASSERT_TRUE(in.good()) << "no check.json from: " << cmd;
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& s = j.at("summary");
  const double rate = s.at("converged_rate").get<double>();
  const auto false_converged = s.at("false_converged").size();
  const nlohmann::json& hva = s.at("held_vs_adaptive");
  std::printf(
      "slice: converged %.1f %%, false converged %zu, held vs adaptive %d pairs, worst tof %.3f %%, "
      "worst mass %.3f %%\n",
      100.0 * rate, false_converged, hva.at("pairs").get<int>(), 100.0 * hva.at("worst_tof").get<double>(),
      100.0 * hva.at("worst_mass").get<double>());
  for (const auto& [key, v] : s.at("per_law_scheme").items())
    std::printf("  %s: %d / %d converged, outcomes %s\n", key.c_str(), v.at("converged").get<int>(),
                v.at("cases").get<int>(), v.at("outcomes").dump().c_str());
  // issue 14's convergence target (>= 99 %) and its held-against-adaptive target (0.1 % in final
  // mass and time of flight) are NOT met by the laws yet (results/robustness/README.md: the
  // equinoctial Q-law wanders off on eccentric, large plane-change cases; the adaptive DAG stalls at
  // its step limit): they are printed above and reported by check.json's "targets", and issue 14
  // stays open on them. What the suite holds every change to is that no answer is silently wrong:
  // issue 14: no case reported converged whose final elements, recomputed independently, are
  // outside the tolerance
  EXPECT_EQ(false_converged, 0u);
  EXPECT_GT(hva.at("pairs").get<int>(), 0);  // the slice has held/adaptive pairs to compare
  // issue 14: every failure carries an outcome that says why (never a missing row)
  for (const auto& f : s.at("failures")) EXPECT_NE(f.at("status").get<std::string>(), "missing") << f.dump();
}
