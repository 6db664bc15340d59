#pragma once
// The mission's guided transfer leg (DAG or Q-law, studies/mission/guided_leg.hpp) as cases of the
// batch engine (core/batch/batch_runner.hpp): one set-up, many designs, flown on SIMD lanes.
//
//   make_transfer_leg  the leg's set-up from the scenario, one for every command: the epoch, the
//                      force preset for the chaser's body and the debris's, the chaser's start
//                      (mean start with semi_major_axis = "mean", after the phase's
//                      coast_before_s; studies/mission/leg_setup.hpp), the start mass dry +
//                      propellant, the debris at the start, the target's a, e, i and the epoch's
//                      RAAN, the thruster, and the scenario's [propagator] rtol, atol for the leg.
//   fly_legs           a list of designs (law weights and threshold, thrust level, start delay)
//                      flown as one leg each, results by index. The flights are those of
//                      fly_transfer_leg for "dag" / "qlaw" (the same law objects, leg_laws.hpp;
//                      the same DOP853 settings), bit for bit (tests/studies/
//                      test_transfer_leg.cpp): a SIMD lane flies as its law alone.
//
// How the designs reach the lanes: each case's law differs from its pack's only in what the law
// lets vary per lane (GuidedSystem::set_law_lane): weights, thresholds, DAG initial elements, the
// Q-law's target plane (f, g, h, k) and the mean stop's RAAN; thrust, mass flow and dry mass are
// lane values of the system, the start time a lane value of the engine. Cases that cannot share a
// pack (another structure, e.g. the DAG aiming at a RAAN of its own; with a duty cycle, another
// start time) fly in groups of their own, one batch-engine call per group.
//
// The moving node (moving_node = true: the target's node drifts at its secular J2 rate,
// fly_transfer_leg's target_raan_rate_rad_s): the fixed-point iteration on the arrival time is
// run as ROUNDS over the whole population: round 0 flies every case as without the node; round k
// (k = 1..6) re-flies, in one batch call, every case whose previous flight converged and whose stop
// has not settled, aiming at the node at its previous stop and also requiring the (mean) RAAN
// there within i_tol_deg; a case settles when its stop moves by < 60 s. Each case's sequence of
// flights is exactly fly_transfer_leg's, so the result is too.
//
// Start delays: the chaser and the debris coast (free flight under the leg's forces, flight.hpp
// coast_to, the scenario's tolerances) from the nominal start to start + delay, case by case in
// parallel (a coast, not a leg; one coast per distinct delay).
#include <string>
#include <vector>

#include "core/dynamics/force_model.hpp"
#include "core/elements/elements.hpp"
#include "core/integrators/outcome.hpp"
#include "studies/legs/law_spec.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/guided_leg.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/mission/scenario.hpp"

namespace lotus::studies {

/// Everything a transfer leg needs, fixed for a study.
struct TransferLeg {
  PhaseSpec phase;           ///< the scenario's transfer phase (law settings, coast_before_s)
  ForceModel forces;         ///< the chaser's
  ForceModel target_forces;  ///< the same preset with the debris's body
  FlightContext fc;          ///< epoch and the scenario's tolerances (set-up coasts)
  double epoch_tt_s = 0.0;
  ThrusterSpec thruster;       ///< the scenario's (rated thrust)
  LegStart start;              ///< the nominal start
  Body debris_at_start;        ///< the debris at the nominal start
  Keplerian<double> target{};  ///< a, e, i and the epoch's RAAN
  double mu = 0.0, re_km = 0.0, j2 = 0.0;
  bool has_j2 = false;                           ///< the forces have J2 (the node moves)
  double chaser_a_km = 0.0, chaser_i_rad = 0.0;  ///< the scenario's chaser a, i (bounds)
  LegTolerances tol;                             ///< the scenario's [propagator] rtol, atol
};

/// The leg of the scenario's phase `phase_index` (which must be a transfer) under the force preset
/// `forces` (named in errors as `forces_where`).
TransferLeg make_transfer_leg(const Scenario& sc, std::size_t phase_index, const std::string& forces,
                              const std::string& forces_where);

/// One design of the leg: the law's settings that vary, the thrust level and the start delay.
struct LegDesign {
  double eta_min = 0.0, w_a = 1.0, w_e = 1.0, w_i = 1.0;
  double thrust_n = 0.0;       ///< > 0, the mass flow follows at the thruster's Isp
  double start_delay_s = 0.0;  ///< >= 0
};

/// One flown design.
struct LegFlight {
  Outcome outcome = Outcome::running;  ///< of the last flight
  std::string failure;                 ///< non-empty: the case could not be flown (message)
  LegStart start;                      ///< the case's start (after its delay)
  NodeTarget node;                     ///< the debris's node at the start and its J2 rate
  double t_end_s = 0.0;
  CartesianState<double> final_state{};
  double mass_end_kg = 0.0, propellant_kg = 0.0, dv_m_s = 0.0;
  long steps = 0;                  ///< of the last flight
  int reflights = 0;               ///< moving node: re-flights flown
  bool settled = true;             ///< moving node: the stop time settled
  double raan_targeted_rad = 0.0;  ///< the RAAN the last flight aimed at
  bool converged() const { return failure.empty() && outcome == Outcome::converged; }
};

/// Flies every design with the law spec `law` (a leg law: dag, qlaw, qlaw-keplerian, kluever;
/// each design's eta_min and weights over it, leg_laws.hpp apply_design); moving_node: aim at the
/// debris's moving node (see above; without J2 the node does not move and the flag changes
/// nothing). Results by index, bit-identical whatever the thread count (the batch engine's rule).
/// Bad input is an InputError; a case that cannot be flown otherwise gets `failure`. A law
/// without per-lane values (qlaw-keplerian, kluever) flies each case in a pack of its own.
std::vector<LegFlight> fly_legs(const TransferLeg& leg, const LawSettings& law, bool moving_node,
                                const std::vector<LegDesign>& designs);
/// The same with the phase's law named `method` (leg_laws.hpp leg_law_settings).
std::vector<LegFlight> fly_legs(const TransferLeg& leg, const std::string& method, bool moving_node,
                                const std::vector<LegDesign>& designs);

}  // namespace lotus::studies
