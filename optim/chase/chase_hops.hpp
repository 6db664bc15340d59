#pragma once
// The chase's hop problem: from a hold point on the approach axis to 1 m from the debris in a
// sequence of two-impulse hops, least propellant (sum |dv|) for a bound on the time, with passive
// abort safety and an approach corridor, every accepted plan flown and checked in the nonlinear
// force model (optim/chase/pair_flight.hpp). optim/chase/README.md has the formulation, the
// defaults and their sources.
//
// Geometry (debris RIC frame, metres): the approach axis e is -I (V-bar from behind), +I (V-bar
// from ahead) or -R (R-bar from below). Hold points s_0 > s_1 > ... > s_N on the axis: s_0 the
// start (the chaser at rest there in the rotating frame), s_N the final point (1 m); hop k flies
// from s_{k-1} e to s_k e in tau_k. The first `hops_outside` hops end at or outside the keep-out
// sphere (radius R), the others inside it.
//
// Decision vector: ln s_1 ... ln s_{N-1}, then tau_1 ... tau_N in orbits of the debris.
// Smooth problem (Ipopt, central differences): each hop's burns from the Clohessy-Wiltshire
// two-impulse solution (core/relative/cw.hpp; Vallado 4th ed. sec. 6.8), objective the sum of the
// burn magnitudes (the final one stops the chaser), constraints
//   - holds decreasing by at least min_ratio;
//   - sum tau <= max_time_s (the epsilon constraint of the propellant/time front);
//   - abort safety, hops ending outside the sphere: the free drift from just after the hop's
//     first burn (the burn at its end fails) over tau_k + abort_horizon_s stays at least R from
//     the debris (CW closed form, sampled 256 times per orbit and refined by golden section);
//   - corridor, hops ending inside the sphere: the nominal path stays in the cone of half-angle
//     corridor_half_angle_deg about the axis (off-axis <= tan(angle) x along-axis).
// Then the nonlinear step: each hop's first burn re-targeted by Newton iterations on the pair
// flight (the CW matrix Phi_rv as the Jacobian) so that the chaser arrives at the hold point to
// 0.1 mm; the final stop burn zeroes the relative velocity; the abort drift of every outside hop
// flown for tau_k + abort_horizon_s and its least distance found (samples every nl_sample_s,
// parabolic refinement); the corridor sampled on the flown path. Where the nonlinear flight
// violates a constraint, that constraint of the CW problem is tightened by the shortfall plus
// margin_m and the problem solved again (at most max_corrections times). A plan is accepted only
// when Ipopt converged and the nonlinear flight meets the final box, abort safety and corridor.
#include <string>
#include <string_view>
#include <vector>

#include "core/math/vec3.hpp"
#include "optim/chase/pair_flight.hpp"
#include "optim/ipopt/ipopt_solver.hpp"
#include "optim/problem/problem.hpp"

namespace lotus::optim {

enum class Approach { vbar_behind, vbar_ahead, rbar_below };
/// "vbar-behind", "vbar-ahead", "rbar-below".
std::string_view to_string(Approach a);
/// The inverse of to_string; anything else is an InputError naming `where`.
Approach parse_approach(std::string_view name, const std::string& where);
/// The approach axis in the debris's RIC frame (unit vector).
Vec3<double> approach_axis(Approach a);

struct ChaseSettings {
  double start_m = 1000.0;  ///< first hold point (the chaser at rest there): the mission's V-bar point
  double final_m = 1.0;     ///< last point (the mission's capture distance)
  /// Keep-out sphere radius: the ISS keep-out sphere, 200 m (Fehse, "Automated Rendezvous and
  /// Docking of Spacecraft", Cambridge 2003, sec. 5.3). 0: no sphere (no abort or corridor check).
  double keep_out_m = 200.0;
  /// Approach-corridor half-angle about the axis inside the sphere: the ISS approach cone, 10 deg
  /// (Fehse 2003, sec. 5.3).
  double corridor_half_angle_deg = 10.0;
  double abort_horizon_s = 86400.0;                     ///< how long a failed burn's free drift must stay outside
  double min_hop_orbits = 0.02, max_hop_orbits = 0.95;  ///< tau bounds (CW is singular at 1 orbit)
  double max_time_s = 1e12;                             ///< bound on sum tau (epsilon constraint)
  double min_ratio = 1.05;                              ///< s_{k-1} / s_k at least this
  int cw_samples_per_orbit = 256;
  double nl_sample_s = 5.0;  ///< sampling of the nonlinear abort drift and corridor
  double margin_m = 1.0;     ///< added to a tightened abort constraint
  int max_corrections = 4;
  /// The final box (the mission's: Table 3's acceptance): along-axis distance final_m within
  /// box_axis_tol_m, off-axis within box_off_axis_m, relative speed below box_speed_m_s.
  double box_axis_tol_m = 0.01, box_off_axis_m = 0.01, box_speed_m_s = 1e-3;
  int max_iter = 300;   ///< Ipopt iterations per solve
  int print_level = 0;  ///< Ipopt's (0: silent)
  /// An extra starting point tried after the kStarts ones (a decision vector, decision_vector of
  /// an earlier plan: e.g. the optimum without the time bound when the bound is tightened).
  std::vector<double> warm_start{};
};

/// The discrete choices.
struct ChaseConfig {
  Approach approach = Approach::vbar_behind;
  int hops_outside = 2;  ///< hops that end at or outside the keep-out sphere (>= 1)
  int hops_inside = 2;   ///< hops that end inside it (>= 0; 0 when keep_out_m is 0)
  int hops() const { return hops_outside + hops_inside; }
};

/// Where the chase starts: the debris's state, both masses, the forces (the scenario's) and mu.
struct ChaseStart {
  PairFlight flight{};
  double t_s = 0.0;  ///< s from flight.epoch_tt_s
  CartesianState<double> target{};
  double target_mass_kg = 0.0, chaser_mass_kg = 0.0;
  double mu_km3_s2 = 0.0;
};

struct HopRecord {
  double t_start_s = 0.0, duration_s = 0.0;
  double from_m = 0.0, to_m = 0.0;
  Vec3<double> dv_ric_m_s{};  ///< the hop's first burn, debris RIC (nonlinear, re-targeted)
  double dv_m_s = 0.0;
  bool inside = false;       ///< ends inside the keep-out sphere (corridor, not abort, applies)
  double abort_min_m = 0.0;  ///< least distance of the free drift, nonlinear (outside hops)
  double abort_min_cw_m = 0.0;
  double corridor = 0.0;  ///< max (off-axis - tan(angle) along) / from_m on the flown path (inside hops; <= 0 met)
  double arrival_miss_m = 0.0;
  int newton_iterations = 0;
};

struct ChasePlan {
  ChaseConfig config{};
  ChaseSettings settings{};
  std::vector<double> hold_m;      ///< s_0 ... s_N
  std::vector<double> duration_s;  ///< tau_1 ... tau_N
  std::vector<HopRecord> hops;
  double stop_dv_m_s = 0.0;                     ///< the final stop burn
  double dv_cw_m_s = 0.0;                       ///< objective of the CW problem
  double dv_m_s = 0.0;                          ///< flown: every burn's magnitude summed
  double time_s = 0.0;                          ///< sum tau
  Vec3<double> final_pos_m{}, final_vel_m_s{};  ///< debris RIC after the stop burn
  bool box_met = false, abort_safe = false, corridor_met = false;
  IpoptStatus status = IpoptStatus::internal_error;
  std::size_t iterations = 0;    ///< Ipopt iterations, all solves
  int corrections = 0;           ///< CW problems re-solved after a nonlinear violation
  double period_s = 0.0;         ///< the debris's orbit (2 pi / n)
  double f_in_track_m_s2 = 0.0;  ///< differential in-track acceleration (differential_in_track_m_s2)
  bool accepted() const { return converged(status) && box_met && abort_safe && corridor_met; }
  std::string message;
};

/// The CW problem of a configuration with the constraint offsets of the nonlinear step
/// (abort_offset_m per outside hop, corridor_offset per inside hop; empty: 0). n_rad_s: the
/// debris's mean motion; f_in_track_m_s2 the differential in-track acceleration of the abort
/// drifts. Fitness [sum |dv| (m/s), monotone holds..., time, abort..., corridor...]; the abort
/// rows take the soft minimum of the sampled distances (rho = 50 / R: a smooth lower bound, at
/// most ln(samples near the minimum) R / 50 below it), the corridor rows the soft maximum.
Problem chase_cw_problem(const ChaseConfig& config, const ChaseSettings& settings, double n_rad_s,
                         double f_in_track_m_s2 = 0.0, const std::vector<double>& abort_offset_m = {},
                         const std::vector<double>& corridor_offset = {});

/// Starting points solve_chase tries.
inline constexpr int kStarts = 3;
/// Starting point `variant` (0 ... kStarts - 1) of the decision vector: geometric holds; hops of
/// 0.5, 0.35 or 0.7 orbits outside the sphere and 0.1, 0.06 or 0.15 inside.
std::vector<double> chase_initial_guess(const ChaseConfig& config, const ChaseSettings& settings, int variant = 0);

/// Least distance (m) of the CW free drift from relative state (r0_m, v0_m_s) over [0, span_s],
/// with a constant in-track relative acceleration f_m_s2 (the differential drag).
double cw_min_distance_m(const Vec3<double>& r0_m, const Vec3<double>& v0_m_s, double n_rad_s, double span_s,
                         int samples_per_orbit = 256, double f_m_s2 = 0.0);

/// The chaser's in-track acceleration relative to the debris's (m/s^2) from the surface forces
/// (drag, SRP: each body's forces and mass at the debris's start state; gravity cancels): the
/// constant forcing of the CW abort drift.
double differential_in_track_m_s2(const ChaseStart& start);

/// The decision vector of a plan (ln of the intermediate holds, durations in orbits).
std::vector<double> decision_vector(const ChasePlan& plan);

/// The plan for hold points and durations flown in the nonlinear model (no optimisation):
/// burns re-targeted, abort drifts and corridor measured, the box checked.
ChasePlan fly_chase_plan(const ChaseStart& start, const ChaseConfig& config, const ChaseSettings& settings,
                         const std::vector<double>& hold_m, const std::vector<double>& duration_s);

/// Ipopt on the CW problem, then the nonlinear step and its corrections (header comment), from
/// each of the kStarts starting points; the accepted plan of least flown delta-v is returned (the
/// first start's plan when none is accepted; `iterations` counts all solves).
/// Deterministic: the same input gives the same bits. Bad settings are InputErrors.
ChasePlan solve_chase(const ChaseStart& start, const ChaseConfig& config, const ChaseSettings& settings);

/// The chaser's state at rest in the debris's rotating RIC frame at pos_m (metres, RIC).
CartesianState<double> at_rest_relative(const CartesianState<double>& target, const Vec3<double>& pos_m);

}  // namespace lotus::optim
