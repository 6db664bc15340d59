#include "studies/deorbit/deorbit_trade.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/propulsion/thruster.hpp"
#include "studies/forces/presets.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/guided_leg.hpp"

namespace lotus::studies {

double perigee_lowering_dv_km_s(double mu_km3_s2, double r_km, double v_km_s, double r_p_km) {
  require_positive("perigee_lowering_dv_km_s", "mu_km3_s2", mu_km3_s2);
  require_positive("perigee_lowering_dv_km_s", "r_p_km", r_p_km);
  if (!(r_p_km < r_km))
    throw InputError("perigee_lowering_dv_km_s", "r_p_km", to_text(r_p_km), "below the burn radius " + to_text(r_km));
  return v_km_s - std::sqrt(mu_km3_s2 * (2.0 / r_km - 2.0 / (r_km + r_p_km)));
}

ForceModel stack_forces(const DeorbitSetup& setup, double debris_area_m2) {
  const Scenario& sc = setup.scenario;
  const double ad = sc.chaser.drag_area_m2 + debris_area_m2;
  const double as = sc.chaser.srp_area_m2 + debris_area_m2;
  const BodyProperties body{
      ad > 0 ? (sc.chaser.cd * sc.chaser.drag_area_m2 + sc.target.cd * debris_area_m2) / ad : sc.chaser.cd, ad,
      as > 0 ? (sc.chaser.cr * sc.chaser.srp_area_m2 + sc.target.cr * debris_area_m2) / as : sc.chaser.cr, as};
  ForceModel fm =
      force_preset(setup.forces, setup.epoch_tt_s, body, sc.file + ": propagator.forces", sc.propagator.hpop_degree);
  if (!fm.field) {
    if (sc.propagator.mu_km3_s2 > 0.0) fm.gravity.model.mu_km3_s2 = sc.propagator.mu_km3_s2;
    if (sc.propagator.re_km > 0.0) fm.gravity.model.re_km = sc.propagator.re_km;
  }
  return fm;
}

namespace {

/// Applies a tangential burn of signed size dv (km/s) along the velocity; returns the propellant.
double tangential(Body& b, double dv_km_s, double exhaust_m_s) {
  return apply_impulse(b, dv_km_s * unit(b.s.v_km_s), exhaust_m_s);
}

}  // namespace

DeorbitRow fly_deorbit(const DeorbitSetup& setup, const DeorbitPlan& plan, double debris_mass_kg, double debris_area_m2,
                       const ForceModel& fm) {
  const Scenario& sc = setup.scenario;
  DeorbitRow row;
  row.plan = plan;
  row.debris_mass_kg = debris_mass_kg;
  row.debris_area_m2 = debris_area_m2;
  const double mu = fm.gravity.model.mu_km3_s2, re = fm.gravity.model.re_km;
  const double exhaust_m_s = sc.thruster.isp_s * g0_m_s2;
  require_positive("fly_deorbit", "thruster.isp_s", sc.thruster.isp_s);
  Body b{0.0, setup.start, setup.chaser_mass_kg + debris_mass_kg};
  const double r0 = norm(b.s.r_km);
  const double r_low = re + plan.altitude_km;
  if (!(plan.altitude_km > 0.0 && r_low < r0))
    throw InputError("fly_deorbit", "altitude_km", to_text(plan.altitude_km),
                     fmt::format("in (0, {:.1f}) km (below the stack's orbit)", r0 - re));
  FlightContext fc;
  fc.epoch_tt_s = setup.epoch_tt_s;
  fc.settings.rtol = sc.propagator.rtol;
  fc.settings.atol = sc.propagator.atol;
  const double m0 = b.mass_kg;
  try {
    if (plan.method == "single-burn" || plan.method == "hohmann") {
      const double v = norm(b.s.v_km_s);
      row.dv_m_s = std::abs(perigee_lowering_dv_km_s(mu, r0, v, r_low)) * 1e3;
      tangential(b, -row.dv_m_s * 1e-3, exhaust_m_s);
      if (plan.method == "hohmann" && plan.altitude_km > setup.entry_altitude_km) {
        // To the perigee (r.v crosses zero upwards), then circularise: the speed of the circle
        // through the point along the local horizontal.
        const StopFunction rv = [](double, const CartesianState<double>& s) { return dot(s.r_km, s.v_km_s); };
        const double period = two_pi * std::sqrt(std::pow(0.5 * (r0 + r_low), 3) / mu);
        Body c = coast(fc, fm, b, b.t_s + 1.0, {}, 0.0).end;
        const CoastResult cr = coast(fc, fm, c, c.t_s + period, {}, 0.0, rv, setup.entry_altitude_km);
        if (cr.outcome != Outcome::event)
          throw std::runtime_error("perigee not reached: " + std::string(to_string(cr.outcome)));
        b = cr.end;
        const Vec3<double> rh = unit(b.s.r_km), hh = unit(cross(b.s.r_km, b.s.v_km_s));
        const Vec3<double> dv2 = std::sqrt(mu / norm(b.s.r_km)) * cross(hh, rh) - b.s.v_km_s;
        row.dv_m_s += norm(dv2) * 1e3;
        apply_impulse(b, dv2, exhaust_m_s);
      }
      row.propellant_kg = m0 - b.mass_kg;
      row.leg_outcome = "impulsive";
    } else if (plan.method == "dag" || plan.method == "qlaw") {
      PhaseSpec ph;
      for (const PhaseSpec& p : sc.phases)
        if (p.kind == "transfer") {
          ph = p;
          break;
        }
      ph.kind = "deorbit";
      const Keplerian<double> k0 = cartesian_to_keplerian(b.s, mu);
      const Keplerian<double> tgt{r_low, 0.0, k0.i, k0.raan, 0.0, 0.0};
      const LegOutput leg =
          fly_transfer_leg(plan.method, ph, fm, setup.epoch_tt_s, sc.thruster, {b.t_s, b.s, b.mass_kg}, tgt, {}, 3600.0,
                           30.0, std::numeric_limits<double>::quiet_NaN(), {sc.propagator.rtol, sc.propagator.atol});
      row.leg_outcome = leg.result.outcome;
      row.dv_m_s = leg.result.dv_m_s;
      row.propellant_kg = leg.result.propellant_kg;
      b = {leg.result.t_end_s, leg.result.final_state, leg.result.mass_end_kg};
      if (leg.result.outcome != "completed") throw std::runtime_error("leg: " + leg.result.outcome);
    } else {
      throw InputError("fly_deorbit", "method", plan.method, "single-burn, hohmann, dag or qlaw");
    }
    row.manoeuvre_s = b.t_s;
    FlightContext dc = fc;
    dc.settings.rtol = setup.decay_rtol;
    dc.settings.atol = setup.decay_rtol;
    const CoastResult d = coast(dc, fm, b, setup.decay_span_s, {}, 0.0, {}, setup.entry_altitude_km);
    row.reentry_s = d.end.t_s;
    row.reentered = d.outcome == Outcome::altitude_floor;
    row.outcome = row.reentered
                      ? "re-entered"
                      : fmt::format("still in orbit after {:.0f} d ({})", d.end.t_s / 86400.0, to_string(d.outcome));
  } catch (const std::runtime_error& e) {
    row.outcome = std::string("failed: ") + e.what();
  }
  return row;
}

}  // namespace lotus::studies
