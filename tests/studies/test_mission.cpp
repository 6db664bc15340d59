// The debris-chaser mission study (studies/mission/): each phase against its closed form or the
// paper's tables (Sah et al. 2021, Tables 2 and 3), flown in the nonlinear propagator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/constants/constants.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "studies/mission/mission_runner.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

/// The mission of studies/scenarios/debris_chase.toml, built in code (the parser has its own
/// tests), without the long alternative flights.
Scenario mission(const std::string& forces, double chaser_e) {
  Scenario s;
  s.file = "test";
  s.name = "test_mission";
  s.epoch_utc = "2022-01-20T06:15:00";
  s.propagator.forces = forces;
  s.propagator.rtol = s.propagator.atol = 1e-11;
  s.chaser = {23.5, 0.48, 2.2, 0.06, 1.3, 0.06, {6928.14, chaser_e, 95.0, 140.372, 216.9, 120.0, {}, {}, {}, {}}};
  s.thruster = {0.1, 220.0, 1036.0, 0.001, 0.0, 0.0};
  s.target = {"debris", 20.0, 2.2, 0.25, 1.3, 0.25, {7046.14, 0.0, 98.3, 140.372, 0.0, 30.0, {}, {}, {}, {}}};
  PhaseSpec transfer;
  transfer.name = "transfer";
  transfer.kind = "transfer";
  transfer.method = "impulsive";
  PhaseSpec chase;
  chase.name = "chase";
  chase.kind = "chase";
  chase.method = "cw-vbar";
  chase.hops_in_track_m = {-1000.0, -100.0, -10.0, -1.0};
  chase.hop_duration_s = 2400.0;
  chase.phasing_max_revs = 8;
  chase.hold_s = 600.0;
  PhaseSpec capture;
  capture.name = "capture";
  capture.kind = "capture";
  capture.method = "hold";
  capture.hold_s = 1200.0;
  PhaseSpec deorbit;
  deorbit.name = "deorbit";
  deorbit.kind = "deorbit";
  deorbit.method = "hohmann";
  deorbit.compare = {"single-burn"};
  s.phases = {transfer, chase, capture, deorbit};
  s.output.sample_s = 60.0;
  return s;
}

const BurnRecord* find_burn(const MissionResult& r, const std::string& prefix) {
  for (const PhaseResult& p : r.phases)
    for (const BurnRecord& b : p.burns)
      if (b.label.rfind(prefix, 0) == 0) return &b;
  return nullptr;
}
}  // namespace

TEST(Mission, TwoBodyReproducesTheImpulsiveRowsOfTable2) {
  // Sah et al. 2021, Table 2, rows 1-3 and 6-7 (REFERENCES case 6): 31.9573, 31.8226, 433.119
  // (2 v sin(di/2) = 433.136 at 7046.14 km), 115.849, 117.634 m/s. The paper treats the start
  // as a circle of radius a = 6928.14 km; with that start (e = 0) and two-body forces, the flown
  // burns must match within 0.05 m/s (issue acceptance). Row 3 is compared with the closed form
  // 433.136 (the paper's 433.119 is 0.017 below it, inside the same tolerance).
  const MissionResult r = run_mission(mission("two-body", 0.0), {});
  ASSERT_EQ(r.status, "completed");
  const struct {
    const char* label;
    double paper_m_s;
  } rows[] = {
      {"paper:1", 31.9573}, {"paper:2", 31.8226}, {"paper:3", 433.119}, {"paper:6", 115.849}, {"paper:7", 117.634}};
  for (const auto& row : rows) {
    const BurnRecord* b = find_burn(r, row.label);
    ASSERT_NE(b, nullptr) << row.label;
    std::printf("%-28s lotus %.4f m/s  paper %.4f  diff %+.4f; VNC (%.4f, %.4f, %.4f)\n", b->label.c_str(), b->dv_m_s,
                row.paper_m_s, b->dv_m_s - row.paper_m_s, b->dv_vnc_m_s.x, b->dv_vnc_m_s.y, b->dv_vnc_m_s.z);
    EXPECT_NEAR(b->dv_m_s, row.paper_m_s, 0.05) << row.label;
  }
  // Tangent burns are pure V in the paper's VNC frame (two-body, circular orbits: exactly).
  EXPECT_NEAR(find_burn(r, "paper:1")->dv_vnc_m_s.x, 31.9573, 0.05);
  EXPECT_LT(std::hypot(find_burn(r, "paper:1")->dv_vnc_m_s.y, find_burn(r, "paper:1")->dv_vnc_m_s.z), 1e-6);
  // The single-burn de-orbit alternative: one burn of the Hohmann's first, 115.849 m/s.
  ASSERT_FALSE(r.transfer_alternatives.empty());
  EXPECT_NEAR(r.transfer_alternatives.back().dv_m_s, 115.849, 0.05);
}

TEST(Mission, FullFidelityReproducesTable2WithinOneMetrePerSecond) {
  // The same rows at full fidelity (GGM05S 20x20, NRLMSISE-00, Sun, Moon, SRP) with Table 1's a
  // read as mean values (semi_major_axis = "mean": orbit-averaged, which is what a circle means
  // when J2 swings the osculating a by +-9 km): within 1 m/s of the paper (issue acceptance).
  // What remains is physics the closed forms leave out: the plane change rotates the actual
  // velocity, which J2's short-period terms make ~0.1 % faster than circular at the node.
  Scenario s = mission("hpop", 0.0);
  s.propagator.hpop_degree = 20;
  s.propagator.semi_major_axis = "mean";
  const MissionResult r = run_mission(s, {});
  ASSERT_EQ(r.status, "completed");
  const struct {
    const char* label;
    double paper_m_s;
  } rows[] = {
      {"paper:1", 31.9573}, {"paper:2", 31.8226}, {"paper:3", 433.119}, {"paper:6", 115.849}, {"paper:7", 117.634}};
  for (const auto& row : rows) {
    const BurnRecord* b = find_burn(r, row.label);
    ASSERT_NE(b, nullptr) << row.label;
    std::printf("hpop %-28s lotus %.4f m/s  paper %.4f  diff %+.4f\n", b->label.c_str(), b->dv_m_s, row.paper_m_s,
                b->dv_m_s - row.paper_m_s);
    EXPECT_NEAR(b->dv_m_s, row.paper_m_s, 1.0) << row.label;
  }
}

TEST(Mission, EccentricStartCostsTheSameTotalButSplitsItDifferently) {
  // Table 1's start has e = 0.00472: a Hohmann from its perigee (6895.44 km) to 7046.14 km takes
  // 23.060 + 40.761 m/s (vis-viva, computed by hand: 63.821 m/s), not the paper's 31.957 +
  // 31.823 m/s (63.780) of a circle at a. Two-body, tolerance 0.01 m/s.
  const MissionResult r = run_mission(mission("two-body", 0.00472), {});
  ASSERT_EQ(r.status, "completed");
  const double mu = ggm05s.mu_km3_s2, rp = 6928.14 * (1 - 0.00472), ra = 7046.14;
  const double dv1 = std::sqrt(mu * (2 / rp - 2 / (rp + ra))) - std::sqrt(mu * (2 / rp - 1 / 6928.14));
  const double dv2 = std::sqrt(mu / ra) - std::sqrt(mu * (2 / ra - 2 / (rp + ra)));
  std::printf("eccentric start: dV1 %.4f (closed form %.4f), dV2 %.4f (%.4f) m/s\n", find_burn(r, "paper:1")->dv_m_s,
              dv1 * 1e3, find_burn(r, "paper:2")->dv_m_s, dv2 * 1e3);
  EXPECT_NEAR(find_burn(r, "paper:1")->dv_m_s, dv1 * 1e3, 0.01);
  EXPECT_NEAR(find_burn(r, "paper:2")->dv_m_s, dv2 * 1e3, 0.01);
}

TEST(Mission, ChaseEndsAtOneMetreOnVbarAsTable3Asks) {
  // Table 3 acceptance (issue): in-track 1 m +- 1 cm, radial and cross-track under 5 cm, relative
  // speed under 1 mm/s, measured in the nonlinear propagation (J2 and drag with different
  // ballistic coefficients for chaser and debris), after the hold.
  Scenario s = mission("j2-drag", 0.00472);
  PhaseSpec decay;
  decay.name = "decay";
  decay.kind = "decay";
  decay.method = "drag";
  decay.end_altitude_km = 120.0;
  decay.max_duration_s = 365 * 86400.0;
  s.phases.push_back(decay);
  const MissionResult r = run_mission(s, {});
  ASSERT_EQ(r.status, "completed");
  const PhaseResult& chase = r.phases.at(1);
  ASSERT_TRUE(chase.final_relative.has_value());
  const RelativeState<double>& rel = *chase.final_relative;
  std::printf("chase end RIC (%.5f, %.5f, %.5f) m, speed %.5f mm/s; chase dv %.3f m/s\n", rel.pos_ric.x, rel.pos_ric.y,
              rel.pos_ric.z, norm(rel.vel_ric) * 1e3, chase.dv_m_s);
  for (const std::string& n : chase.notes) std::printf("  %s\n", n.c_str());
  EXPECT_NEAR(rel.pos_ric.y, -1.0, 0.01);
  EXPECT_LT(std::abs(rel.pos_ric.x), 0.05);
  EXPECT_LT(std::abs(rel.pos_ric.z), 0.05);
  EXPECT_LT(norm(rel.vel_ric), 1e-3);
  // Capture: the joined body carries both masses (momentum conserved).
  const PhaseResult& capture = r.phases.at(2);
  EXPECT_NEAR(capture.mass_end_kg, r.phases.at(1).mass_end_kg - capture.propellant_kg + 20.0, 1e-9);
  // Decay from the 250 km circle ends at 120 km (the altitude-floor event), within the year.
  const PhaseResult& dec = r.phases.at(4);
  for (const std::string& n : dec.notes) std::printf("  decay: %s\n", n.c_str());
  EXPECT_NEAR(std::sqrt(norm2(dec.final_state.r_km)) - ggm05s.re_km, 120.0, 1e-3);
  EXPECT_LT(dec.t_end_s - dec.t_start_s, 365 * 86400.0);
}

TEST(Mission, BudgetAndFeasibilityAreConsistent) {
  // Total impulse = propellant x Isp g0 (rocket equation per burn); the paper's 1,036 N s cannot
  // deliver this mission (the verdict names the shortfall).
  const MissionResult r = run_mission(mission("two-body", 0.0), {});
  double prop = 0.0;
  for (const PhaseResult& p : r.phases) prop += p.propellant_kg;
  EXPECT_NEAR(r.propellant_kg, prop, 1e-12);
  EXPECT_NEAR(r.total_impulse_n_s, prop * 220.0 * g0_m_s2, 1e-9);
  EXPECT_FALSE(r.feasible);
  ASSERT_FALSE(r.infeasible_reasons.empty());
  EXPECT_NE(r.infeasible_reasons.front().find("1036 N s"), std::string::npos) << r.infeasible_reasons.front();
  std::printf("budget: dv %.2f m/s, %.3f kg, %.0f N s\n", r.dv_m_s, r.propellant_kg, r.total_impulse_n_s);
  for (const std::string& w : r.infeasible_reasons) std::printf("  - %s\n", w.c_str());
}
