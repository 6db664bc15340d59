#include "studies/mission/leg_setup.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "core/constants/constants.hpp"
#include "core/elements/mean_elements.hpp"
#include "core/errors/input_error.hpp"
#include "studies/forces/presets.hpp"
#include "studies/start/start_reader.hpp"

namespace lotus::studies {

CartesianState<double> initial_state(const Scenario& sc, const OrbitSpec& o, const std::string& field,
                                     double epoch_tt_s, double mu_km3_s2) {
  return start_state(o, sc.file, field, epoch_tt_s, mu_km3_s2);  // studies/start/start_reader.hpp
}

double orbit_mean_a_km(const FlightContext& fc, const ForceModel& fm, const Body& b, double mu_km3_s2) {
  const double a_osc = cartesian_to_keplerian(b.s, mu_km3_s2).a_km;
  const double period = two_pi * std::sqrt(a_osc * a_osc * a_osc / mu_km3_s2);
  double sum = 0.0;
  int n = 0;
  coast(
      fc, fm, b, b.t_s + period,
      [&](const Body& s) {
        sum += cartesian_to_keplerian(s.s, mu_km3_s2).a_km;
        ++n;
      },
      period / 256.0);
  return n > 0 ? sum / n : a_osc;
}

CartesianState<double> mean_start(const OrbitSpec& o, const CartesianState<double>& s0, const FlightContext& fc,
                                  const ForceModel& fm, double mu_km3_s2, bool mean_planning) {
  if (!mean_planning || !o.is_elements()) return s0;
  Keplerian<double> k{
      o.a_km, o.e, o.i_deg * rad_per_deg, o.raan_deg * rad_per_deg, o.argp_deg * rad_per_deg, o.ta_deg * rad_per_deg};
  CartesianState<double> s = s0;
  for (int it = 0; it < 3; ++it) {
    k.a_km += o.a_km - orbit_mean_a_km(fc, fm, Body{0.0, s, 1.0}, mu_km3_s2);
    s = keplerian_to_cartesian(k, mu_km3_s2);
  }
  return s;
}

bool has_j2(const ForceModel& fm) { return fm.field ? true : fm.gravity.n_max >= 2; }

NodeTarget moving_node_target(const Keplerian<double>& elements, const CartesianState<double>& target_at_start,
                              const ForceModel& fm) {
  const double mu = fm.gravity.model.mu_km3_s2, re = fm.gravity.model.re_km;
  const bool j2_on = has_j2(fm);
  const Keplerian<double> kt = cartesian_to_keplerian(target_at_start, mu);
  NodeTarget nt;
  nt.target = {elements.a_km, elements.e, elements.i, j2_on ? kt.raan : elements.raan, 0.0, 0.0};
  // Secular J2 nodal rate, -3/2 n J2 (Re/p)^2 cos i (Vallado eq. 9-41), of the target's a, e, i.
  nt.raan_rate_rad_s = j2_on ? j2_node_rate_rad_s(mu, re, fm.gravity.model.j[2], elements.a_km, elements.e, elements.i)
                             : std::numeric_limits<double>::quiet_NaN();
  return nt;
}

}  // namespace lotus::studies
