// The batch leg path (studies/legs/transfer_leg.hpp): the mission's transfer leg flown for many
// designs on SIMD lanes equals, bit for bit, the same leg flown alone by the scalar
// fly_transfer_leg (studies/mission/guided_leg.hpp) with the same settings: DAG and Q-law, two-body
// (osculating stop) and J2 (mean steering and stop), the Q-law aiming at the debris's moving node
// (re-flight rounds against fly_transfer_leg's own fixed-point loop), different weights, thresholds,
// thrust levels and start delays in one call. Reference: the scalar leg, i.e. the claim that a lane
// flies as its law alone (core/batch/batch_runner.hpp; tests/core/test_held_engine.cpp for the
// laws on the held scheme). Bad input is an InputError naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "studies/legs/transfer_leg.hpp"
#include "studies/mission/guided_leg.hpp"
#include "studies/scenario/scenario_file.hpp"

using namespace lotus;
using namespace lotus::studies;

namespace {

const std::string kScenario = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/debris_chase.toml";

std::vector<LegDesign> designs() {
  // eta_min, w_a, w_e, w_i, thrust_n, start_delay_s
  return {{0.0, 1.0, 1.0, 1.0, 0.1, 0.0},     {0.3, 1.0, 0.5, 2.0, 0.1, 0.0},       {0.6, 1.0, 2.5, 0.4, 0.08, 0.0},
          {0.2, 1.0, 1.0, 1.0, 0.1, 43200.0}, {0.45, 1.0, 1.7, 1.2, 0.06, 43200.0}, {0.1, 1.0, 0.8, 2.9, 0.1, 86400.0}};
}

/// The same design flown alone by fly_transfer_leg, set up as fly_legs documents it.
LegOutput scalar_leg(const TransferLeg& leg, const std::string& method, bool moving, const LegDesign& d) {
  LegStart start = leg.start;
  Body debris = leg.debris_at_start;
  if (d.start_delay_s > 0.0) {
    const double t1 = leg.start.t_s + d.start_delay_s;
    const Body c = coast_to(leg.fc, leg.forces, Body{leg.start.t_s, leg.start.state, leg.start.mass_kg}, t1);
    start = {c.t_s, c.s, c.mass_kg};
    debris = coast_to(leg.fc, leg.target_forces, debris, t1);
  }
  const NodeTarget nt = moving_node_target(leg.target, debris.s, leg.forces);
  PhaseSpec ph = leg.phase;
  ph.law.eta_min = d.eta_min;
  ph.law.w_a = d.w_a;
  ph.law.w_e = d.w_e;
  ph.law.w_i = d.w_i;
  ThrusterSpec th = leg.thruster;
  th.thrust_n = d.thrust_n;
  const bool mv = moving && leg.has_j2;
  return fly_transfer_leg(method, ph, leg.forces, leg.epoch_tt_s, th, start, mv ? nt.target : leg.target, {}, 1e9, 30.0,
                          mv ? nt.raan_rate_rad_s : std::numeric_limits<double>::quiet_NaN(), leg.tol);
}

void expect_same_as_scalar(const std::string& forces, const std::string& method, bool moving) {
  const Scenario sc = load_scenario(kScenario);
  const TransferLeg leg = make_transfer_leg(sc, 0, forces, "test");
  const std::vector<LegDesign> ds = designs();
  const std::vector<LegFlight> fl = fly_legs(leg, method, moving, ds);
  ASSERT_EQ(fl.size(), ds.size());
  int converged = 0;
  for (std::size_t k = 0; k < ds.size(); ++k) {
    const LegOutput ref = scalar_leg(leg, method, moving, ds[k]);
    const LegFlight& f = fl[k];
    ASSERT_TRUE(f.failure.empty()) << f.failure;
    const std::string outcome = f.outcome == Outcome::converged ? "completed" : std::string(to_string(f.outcome));
    std::printf("%s %s%s design %zu: batch %s %.6f d %.9f kg (%d re-flights%s) | scalar %s %.6f d %.9f kg\n",
                forces.c_str(), method.c_str(), moving ? " moving" : "", k, outcome.c_str(),
                (f.t_end_s - f.start.t_s) / 86400.0, f.propellant_kg, f.reflights, f.settled ? ", settled" : "",
                ref.result.outcome.c_str(), (ref.result.t_end_s - ref.result.t_start_s) / 86400.0,
                ref.result.propellant_kg);
    EXPECT_EQ(outcome, ref.result.outcome) << k;
    EXPECT_EQ(f.start.t_s, ref.result.t_start_s) << k;
    EXPECT_EQ(f.t_end_s, ref.result.t_end_s) << k;
    EXPECT_EQ(f.mass_end_kg, ref.result.mass_end_kg) << k;
    EXPECT_EQ(f.propellant_kg, ref.result.propellant_kg) << k;
    EXPECT_EQ(f.dv_m_s, ref.result.dv_m_s) << k;
    EXPECT_EQ(f.final_state.r_km.x, ref.result.final_state.r_km.x) << k;
    EXPECT_EQ(f.final_state.r_km.z, ref.result.final_state.r_km.z) << k;
    EXPECT_EQ(f.final_state.v_km_s.y, ref.result.final_state.v_km_s.y) << k;
    converged += f.converged();
  }
  // The comparison must be of flown legs, not of failures alike.
  EXPECT_GE(converged, 4) << "most designs converge on this leg";
}

}  // namespace

TEST(TransferLeg, TwoBodyDagEqualsTheScalarLeg) { expect_same_as_scalar("two-body", "dag", false); }
TEST(TransferLeg, TwoBodyQlawEqualsTheScalarLeg) { expect_same_as_scalar("two-body", "qlaw", false); }
TEST(TransferLeg, J2DagEqualsTheScalarLeg) { expect_same_as_scalar("j2", "dag", false); }
// The moving node: the re-flight rounds over the population against fly_transfer_leg's own loop.
TEST(TransferLeg, J2QlawMovingNodeEqualsTheScalarLeg) { expect_same_as_scalar("j2", "qlaw", true); }
// Kluever's law (per-lane weights, core/guidance/kluever.hpp) and the classical-element Q-law (a
// pack per case: no per-lane values), through the same leg path.
TEST(TransferLeg, TwoBodyKlueverEqualsTheScalarLeg) { expect_same_as_scalar("two-body", "kluever", false); }
TEST(TransferLeg, J2KlueverEqualsTheScalarLeg) { expect_same_as_scalar("j2", "kluever", false); }
TEST(TransferLeg, J2ClassicalQlawMovingNodeEqualsTheScalarLeg) { expect_same_as_scalar("j2", "qlaw-keplerian", true); }

TEST(TransferLeg, BadInputIsAnInputError) {
  const Scenario sc = load_scenario(kScenario);
  const TransferLeg leg = make_transfer_leg(sc, 0, "two-body", "test");
  auto field_of = [&](const std::string& method, const std::vector<LegDesign>& ds) -> std::string {
    try {
      fly_legs(leg, method, false, ds);
    } catch (const InputError& e) {
      std::printf("  InputError: %s\n", e.what());
      return e.field();
    }
    return "(no InputError)";
  };
  EXPECT_EQ(field_of("bang-bang", {{}}), "method");
  EXPECT_EQ(field_of("dag", {{0.0, 1.0, 1.0, 1.0, 0.0, 0.0}}), "designs[0].thrust_n");
  EXPECT_EQ(field_of("dag", {{0.0, 1.0, 1.0, 1.0, 0.1, -1.0}}), "designs[0].start_delay_s");
  try {
    make_transfer_leg(sc, 1, "two-body", "test");
    ADD_FAILURE() << "phase 1 is not a transfer";
  } catch (const InputError& e) {
    std::printf("  InputError: %s\n", e.what());
    EXPECT_EQ(e.field(), "phase[1].kind");
  }
}
