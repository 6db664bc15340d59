#pragma once
// The de-orbit trade (issue 15): the stack (chaser + captured debris) from the debris's orbit
// down to re-entry, by
//   single-burn  one tangential burn lowering the perigee to altitude_km (vis-viva:
//                dv = v - sqrt(mu (2/r - 2/(r + r_p))); from a circle Vallado's Algorithm 36
//                first burn, Curtis eq. 6.2-6.3),
//   hohmann      two tangential burns to a circle at altitude_km (the second at the perigee),
//   dag, qlaw    low thrust with the guidance law to a circle at altitude_km (e, a within the
//                transfer phase's law tolerances), flown by the mission's leg machinery
//                (studies/mission/guided_leg.hpp fly_transfer_leg),
// then free decay under the scenario's forces (the hpop preset: NRLMSISE-00 driven by the CSSI
// space weather) until the entry altitude (the scenario's decay end_altitude_km, 120 km) or the
// decay span. Objectives: propellant (rocket equation at the thruster's Isp from the stack's
// mass) and time from the de-orbit's start to re-entry; the disposal rules (re-entry within 5 or
// 25 years) are checked per row: met, violated, or unknown when the decay span ended first.
#include <optional>
#include <string>
#include <vector>

#include "core/dynamics/force_model.hpp"
#include "core/elements/elements.hpp"
#include "studies/mission/scenario.hpp"

namespace lotus::studies {

/// v - sqrt(mu (2/r - 2/(r + r_p))): the tangential burn at radius r_km and speed v_km_s (a
/// point of zero flight-path angle: an apse or a circle) that puts the perigee at r_p_km.
double perigee_lowering_dv_km_s(double mu_km3_s2, double r_km, double v_km_s, double r_p_km);

struct DeorbitPlan {
  std::string method;        ///< single-burn | hohmann | dag | qlaw
  double altitude_km = 0.0;  ///< perigee (single-burn) or circle (the others) above Re
};

struct DeorbitRow {
  DeorbitPlan plan;
  double debris_mass_kg = 0.0, debris_area_m2 = 0.0;
  double dv_m_s = 0.0, propellant_kg = 0.0;
  double manoeuvre_s = 0.0;  ///< from the start to the end of the last burn or of the leg
  double reentry_s = 0.0;    ///< from the start to the entry altitude (or to the span's end)
  bool reentered = false;
  std::string outcome;  ///< "re-entered", "still in orbit after ... d", "failed: ..."
  std::string leg_outcome;
};

/// Where the trade starts and how it is flown.
struct DeorbitSetup {
  Scenario scenario;             ///< masses, areas, thruster, law settings, forces
  std::string forces;            ///< preset name
  double epoch_tt_s = 0.0;       ///< TT s past J2000 of t = 0
  CartesianState<double> start;  ///< the stack's state at t = 0 (the debris's orbit)
  double chaser_mass_kg = 0.0;   ///< the chaser's mass at capture
  double entry_altitude_km = 120.0;
  double decay_span_s = 365 * 86400.0;
  double decay_rtol = 1e-9;  ///< decay flights (minutes of re-entry time; the scenario's rtol for burns)
};

/// Flies one plan for one debris (mass, area; `stack` = stack_forces(setup, area), built before
/// any parallel loop: the presets read data files); never throws for a flight that fails (the row
/// says so); bad plans (unknown method, altitude at or above the orbit) are InputErrors.
DeorbitRow fly_deorbit(const DeorbitSetup& setup, const DeorbitPlan& plan, double debris_mass_kg, double debris_area_m2,
                       const ForceModel& stack);

/// The forces on the joined stack: areas add, drag and SRP coefficients area-weighted (as lotus
/// run's capture).
ForceModel stack_forces(const DeorbitSetup& setup, double debris_area_m2);

}  // namespace lotus::studies
