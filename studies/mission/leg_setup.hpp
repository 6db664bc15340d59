#pragma once
// The set-up a scenario's transfer leg shares between `lotus run` (studies/mission/
// mission_runner.cpp), `lotus pareto` (studies/pareto/) and `lotus optimize` (studies/optimize/):
// the orbits' states at the epoch, the orbit-averaged ("mean") semi-major axis, the mean start
// of scenario elements, and the moving node of the target's plane under J2.
//
//   initial_state      the one start reader's conversion (studies/start/start_reader.hpp
//                      start_state): TLE: SGP4 to the epoch, TEME -> GCRF (core/sgp4/tle_gcrf.hpp,
//                      the project's EOP table); Cartesian: as given (TEME -> GCRF); elements:
//                      osculating Keplerian at mu.
//   orbit_mean_a_km    the orbit average of the osculating a over the next revolution of free flight
//                      (256 samples evenly spaced in time): the mean a to first order in J2 (the
//                      short-period terms average to zero over a revolution: Brouwer 1959, Kozai
//                      1959), in any force model; two-body: the osculating a (to rounding).
//   mean_start         with semi_major_axis = "mean" the osculating a at the epoch is chosen so that
//                      the orbit's mean a is the scenario's a_km: three fixed-point corrections
//                      a <- a + (a_km - mean_a(a)) (the map is the identity plus a short-period offset
//                      of a few km); a TLE or a Cartesian state is taken as it is.
//   has_j2             the force model has the J2 zonal term (zonal n_max >= 2, or a full field).
//   moving_node_target the transfer target aimed at the target's moving node: under J2 its RAAN is
//                      the target's osculating RAAN at the leg's start and the rate is the secular
//                      J2 nodal rate of the target's (a, e, i), -3/2 n J2 (Re/p)^2 cos i (Brouwer
//                      1959; Vallado, 4th ed., eq. 9-41; core/elements/mean_elements.hpp
//                      j2_node_rate_rad_s), for fly_transfer_leg's target_raan_rate_rad_s; without
//                      J2 the node does not move: the RAAN given, rate NaN (the leg as without it).
// These are the exact operations mission_runner.cpp did inline (same order, same arithmetic): `lotus
// run`'s results do not move.
#include <string>

#include "core/dynamics/force_model.hpp"
#include "core/elements/elements.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/scenario.hpp"

namespace lotus::studies {

/// The orbit `o` (scenario field `field`, e.g. "chaser.orbit") at the epoch in GCRF. A TLE that
/// SGP4 cannot propagate to the epoch is an InputError naming `field`.tle_line1.
CartesianState<double> initial_state(const Scenario& sc, const OrbitSpec& o, const std::string& field,
                                     double epoch_tt_s, double mu_km3_s2);

/// The orbit average of the osculating semi-major axis [km] over the next revolution of free
/// flight of b under fm (256 samples).
double orbit_mean_a_km(const FlightContext& fc, const ForceModel& fm, const Body& b, double mu_km3_s2);

/// s0 with its osculating a corrected so that the mean a is o.a_km (three corrections), when
/// mean_planning and `o` is not a TLE; otherwise s0.
CartesianState<double> mean_start(const OrbitSpec& o, const CartesianState<double>& s0, const FlightContext& fc,
                                  const ForceModel& fm, double mu_km3_s2, bool mean_planning);

/// True when fm has J2 (zonal n_max >= 2, or a full field).
bool has_j2(const ForceModel& fm);

struct NodeTarget {
  Keplerian<double> target{};    ///< a, e, i of the target; raan at the leg's start
  double raan_rate_rad_s = 0.0;  ///< secular J2 nodal rate; NaN without J2
};

/// The target for fly_transfer_leg aimed at the moving node: `elements` gives a_km, e, i (rad) and
/// the RAAN to use without J2; `target_at_start` is the target's state at the leg's start (its
/// osculating RAAN is used under J2). fm: the forces of the leg (J2, Re, mu of its gravity model).
NodeTarget moving_node_target(const Keplerian<double>& elements, const CartesianState<double>& target_at_start,
                              const ForceModel& fm);

}  // namespace lotus::studies
