#pragma once
// A spacecraft flown by a closed-loop guidance law (core/guidance/guidance.hpp), as an integrator
// System: state (r [km], v [km/s], m [kg]) in an inertial frame, time in s from the epoch.
//
// Thrust is on when three lane modes are all on: the law's coasting switch (effectivity or
// efficiency above its threshold), sunlight (when thrust is off in shadow) and the duty cycle.
// Each mode flips only at a located zero of a continuous switching function (restart events), so
// the equations of motion are smooth between events and the integrator's error control and dense
// output stay valid (DESIGN: "a discontinuity is an event, not an `if`").
//
// Events: 0 altitude floor (terminate), 1 propellant exhausted (terminate), 2 converged
// (terminate, Outcome::converged), 3 coasting switch, 4 shadow boundary, 5 duty-cycle switch
// (restart: the lane's mode toggles and integration goes on), 6 escaped (terminate,
// Outcome::escaped: the osculating energy reaches 0, or r reaches escape_radius_km).
#include <cmath>
#include <type_traits>
#include <utility>

#include "core/constants/constants.hpp"
#include "core/dynamics/force_model.hpp"
#include "core/dynamics/mee_rates.hpp"
#include "core/elements/elements.hpp"
#include "core/guidance/guidance.hpp"
#include "core/integrators/rk_engine.hpp"
#include "core/propulsion/thruster.hpp"

namespace lotus {

/// Thrust on for on_s, off for off_s, repeating from t = start_s (s from the epoch).
struct DutyCycle {
  double on_s = 0.0;  ///< 0: no duty cycle (always on)
  double off_s = 0.0;
  double start_s = 0.0;
  bool enabled() const { return on_s > 0.0 && off_s > 0.0; }
};

/// What a guided trajectory looks like at one instant (for sampled output).
struct GuidedSample {
  double t_s;
  CartesianState<double> state;
  Keplerian<double> elements;
  double mass_kg;
  double alpha_rad, beta_rad;  ///< in-plane and out-of-plane thrust angles (thruster.hpp convention)
  double throttle;             ///< 0 or 1: the product of the lane's modes
};

/// The state variables the integrator carries:
///  * cartesian: (x, y, z [km], vx, vy, vz [km/s], m [kg]) - for short high-fidelity arcs;
///  * mee: modified equinoctial (p [km], f, g, h, k, L [rad], m [kg]) with the Gauss variational
///    equations (Walker, Ireland & Owens 1985; Betts, Practical Methods for Optimal Control, 2nd
///    ed., eq. 6.37): the elements move slowly, so many-revolution transfers take far fewer steps.
enum class Formulation { cartesian, mee };

/// The law's per-lane parameters (Law::lane_params<T>(): QLawLane, DagLane), or an empty struct for
/// a law without them.
struct NoLaneParams {};
template <class Law, class T>
struct LawLaneParams {
  using type = NoLaneParams;
};
template <class Law, class T>
requires requires(const Law& law) { law.template lane_params<T>(); }
struct LawLaneParams<Law, T> {
  using type = decltype(std::declval<const Law&>().template lane_params<T>());
};

template <class T, class Law, Formulation F = Formulation::cartesian>
struct GuidedSystem {
  using lane_type = T;
  static constexpr Formulation formulation = F;
  static constexpr int dim = 7;
  static constexpr int n_events = 7;

  ForceModel forces{};
  Law law{};
  double epoch_tt_s = 0.0;
  double altitude_floor_km = 0.0;  ///< height above forces.gravity.model.re_km
  /// Outcome::escaped beyond this radius (km; 0: none; the held-control scheme takes its own from
  /// ode::Settings::escape_radius_km). A flight whose osculating energy reaches 0 ends escaped
  /// whatever it is.
  double escape_radius_km = 0.0;

  // Propulsion, per lane.
  T thrust_n = T(0.0);
  T mdot_kg_s = T(0.0);
  T dry_mass_kg = T(0.0);

  bool coasting = true;  ///< obey the law's coasting switch (false: thrust whenever allowed)
  /// Hysteresis half-width on the coasting switch (in the switch's own units: effectivity for the
  /// Q-law, efficiency for the DAG). Where thrusting makes the switch fall and coasting makes it
  /// rise, the exact solution slides along the switching surface (Filippov) and a plain restart
  /// event toggles the mode at the same instant for ever (measured: 50 million steps at
  /// t = 53.4175 TU in gto-geo-qlaw). With the band, thrust stops when the switch falls below
  /// -band and resumes when it rises above +band: consecutive switches are a finite time apart,
  /// and a sliding arc becomes a fast finite chatter with the Filippov mean thrust fraction.
  /// 1e-3 moves the GTO-GEO Q-law flight by < 0.02 % against 1e-4 (core/guidance/README_qlaw.md).
  double coast_band = 1e-3;
  DutyCycle duty{};
  /// Thrust off in shadow: none (thrust also in shadow), cylindrical (off in the cylindrical
  /// umbra) or conical (off as soon as any of the solar disk is hidden: the penumbra boundary,
  /// as for solar-electric propulsion). Sun from core/ephemeris/sun_moon.hpp.
  ShadowModel thrust_shadow = ShadowModel::none;

  // Lane modes, 1 = on (set by on_start, toggled by restart events).
  T law_on = T(1.0), sun_on = T(1.0), duty_on = T(1.0);

  /// Per-lane law parameters (weights, thresholds, ... : Law::lane_params), so that cases with
  /// different law settings share a SIMD pack. Unused (the law's own values on every lane) until
  /// set_law_lane is called.
  using LaneParams = typename LawLaneParams<Law, T>::type;
  static constexpr bool has_lane_params = !std::is_same_v<LaneParams, NoLaneParams>;
  LaneParams law_lanes{};
  bool law_lanes_on = false;

  /// Lane l flies with the parameters of `lane_law`, which may differ from `law` only in the
  /// values the law lets vary per lane (InputError otherwise, from Law::set_lane_params). The
  /// lane's flight is then bit for bit that of a system whose law is `lane_law`.
  void set_law_lane(int l, const Law& lane_law) requires has_lane_params {
    if (!law_lanes_on) {
      law_lanes = law.template lane_params<T>();
      law_lanes_on = true;
    }
    law.set_lane_params(law_lanes, l, lane_law);
  }

  /// The law's command with this system's per-lane parameters when set.
  GuidanceCommand<T> law_command(const CartesianState<T>& s, const T& mass_kg, const T& accel_km_s2) const {
    if constexpr (has_lane_params) {
      if (law_lanes_on) return law.command(s, mass_kg, accel_km_s2, law_lanes);
    }
    return law.command(s, mass_kg, accel_km_s2);
  }

  /// The law's convergence test with this system's per-lane parameters when set and the law's
  /// test takes them (MeanConvergence: each lane's mean-RAAN target).
  T law_convergence(const CartesianState<T>& s) const {
    if constexpr (has_lane_params) {
      if constexpr (requires { law.convergence(s, law_lanes); }) {
        if (law_lanes_on) return law.convergence(s, law_lanes);
      }
    }
    return law.convergence(s);
  }

  T throttle() const { return law_on * sun_on * duty_on; }

  /// The Cartesian state of y (either formulation).
  CartesianState<T> cartesian(const ode::Vec<T, dim>& y) const {
    if constexpr (F == Formulation::cartesian) {
      return {{y[0], y[1], y[2]}, {y[3], y[4], y[5]}};
    } else {
      return mee_to_cartesian(ModifiedEquinoctial<T>{y[0], y[1], y[2], y[3], y[4], y[5]},
                              forces.gravity.model.mu_km3_s2);
    }
  }

  /// Initial state vector of this formulation from a Cartesian state and a mass.
  std::array<double, dim> initial_state(const CartesianState<double>& s, double mass_kg) const {
    if constexpr (F == Formulation::cartesian) {
      return {s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z, mass_kg};
    } else {
      const ModifiedEquinoctial<double> m = cartesian_to_mee(s, forces.gravity.model.mu_km3_s2);
      return {m.p_km, m.f, m.g, m.h, m.k, m.L, mass_kg};
    }
  }

  void rhs(const T& t, const ode::Vec<T, dim>& y, ode::Vec<T, dim>& dy) const {
    const CartesianState<T> s = cartesian(y);
    const T accel_km_s2 = thrust_n * 1e-3 / y[6];
    rates(t, y, s, law_direction(s, y[6], accel_km_s2), throttle(), dy);
  }

  /// dy/dt with the thrust direction `dir` (unit, RIC) and throttle `on` given rather than taken
  /// from the law: rhs() passes the law's direction of this instant, the held-control scheme
  /// (core/integrators/held_engine.hpp) the direction it holds over a segment. s is the
  /// Cartesian state of y.
  void rates(const T& t, const ode::Vec<T, dim>& y, const CartesianState<T>& s, const Vec3<T>& dir, const T& on,
             ode::Vec<T, dim>& dy) const {
    Vec3<T> a = accel_forces(forces, T(epoch_tt_s) + t, s.r_km, s.v_km_s, y[6], field_ws.get());
    dy[6] = -on * mdot_kg_s;
    if constexpr (F == Formulation::cartesian) {
      a += thrust_acceleration_km_s2(thrust_n, s.r_km, s.v_km_s, dir, on, y[6]);
      dy[0] = y[3];
      dy[1] = y[4];
      dy[2] = y[5];
      dy[3] = a.x;
      dy[4] = a.y;
      dy[5] = a.z;
    } else {
      // Perturbing acceleration in RIC: everything but the central term, plus the thrust (whose
      // RIC components are the law's direction times F/m).
      const T mu = T(forces.gravity.model.mu_km3_s2);
      const T r2 = norm2(s.r_km);
      const T mu_r3 = mu / (r2 * lm::sqrt(r2));
      const Vec3<T> central = (-mu_r3) * s.r_km;
      const RicBasis<T> b = ric_basis(s.r_km, s.v_km_s);
      const T accel_km_s2 = thrust_n * 1e-3 / y[6];
      const Vec3<T> pert = inertial_to_ric(b, a - central) + (on * accel_km_s2) * dir;
      mee_rates_of(y, lm::cos(y[5]), lm::sin(y[5]), pert, dy);
    }
  }

  /// The element rates of the mee formulation under a perturbation pert_ric (km/s^2) already
  /// summed (the mass rate dy[6] is left to the caller).
  void mee_rates_of(const ode::Vec<T, dim>& y, const T& cos_l, const T& sin_l, const Vec3<T>& pert_ric,
                    ode::Vec<T, dim>& dy) const requires(F == Formulation::mee) {
    const std::array<T, 6> d =
        mee_gauss_rates(y[0], y[1], y[2], y[3], y[4], cos_l, sin_l, pert_ric, T(forces.gravity.model.mu_km3_s2));
    for (int q = 0; q < 6; ++q) dy[q] = d[q];
  }

  /// What the held-control scheme holds over one segment: the law's direction and the lane
  /// modes, each decided from the state at the segment's start. The switching functions are kept
  /// so that the scheme can locate a mode change inside the segment (held_engine.hpp).
  struct Hold {
    Vec3<T> dir_ric;
    T on;                   ///< product of the three modes (0 or 1)
    std::array<T, 3> sw;    ///< coasting, shadow, duty-cycle switching functions (>= 0: on)
    std::array<T, 3> mode;  ///< their modes
  };
  /// The command to hold from (t, y) with (cos L, sin L) given, and the terminal switching
  /// functions there (altitude floor, propellant, converged; see terminal()).
  Hold hold(const T& t, const ode::Vec<T, dim>& y, const T& cos_l, const T& sin_l, ode::Vec<T, 3>& g) const
      requires(F == Formulation::mee) {
    const CartesianState<T> s = mee_to_cartesian(ModifiedEquinoctial<T>{y[0], y[1], y[2], y[3], y[4], y[5]}, cos_l,
                                                 sin_l, forces.gravity.model.mu_km3_s2);
    g[0] = norm(s.r_km) - T(forces.gravity.model.re_km + altitude_floor_km);
    g[1] = y[6] - dry_mass_kg;
    g[2] = law_convergence(s);
    return hold_at(t, y, s);
  }
  Hold hold(const T& t, const ode::Vec<T, dim>& y) const { return hold_at(t, y, cartesian(y)); }
  /// The lane modes of a held command, so that throttle() (sampled output) reports the modes
  /// of the segment about to be flown.
  void set_modes(const mask_t<T>& lanes, const Hold& u) {
    law_on = select(lanes, u.mode[0], law_on);
    sun_on = select(lanes, u.mode[1], sun_on);
    duty_on = select(lanes, u.mode[2], duty_on);
  }
  /// terminal() with (cos L, sin L) given.
  void terminal_cs(const T&, const ode::Vec<T, dim>& y, const T& cos_l, const T& sin_l, ode::Vec<T, 3>& g) const
      requires(F == Formulation::mee) {
    const CartesianState<T> s = mee_to_cartesian(ModifiedEquinoctial<T>{y[0], y[1], y[2], y[3], y[4], y[5]}, cos_l,
                                                 sin_l, forces.gravity.model.mu_km3_s2);
    g[0] = norm(s.r_km) - T(forces.gravity.model.re_km + altitude_floor_km);
    g[1] = y[6] - dry_mass_kg;
    g[2] = law_convergence(s);
  }
  Hold hold_at(const T& t, const ode::Vec<T, dim>& y, const CartesianState<T>& s) const {
    const GuidanceCommand<T> c = law_command(s, y[6], thrust_n * 1e-3 / y[6]);
    Hold u;
    u.dir_ric = c.dir_ric;
    u.sw = {coasting ? c.coast_switch : T(1.0), shadow_switch(t, s.r_km), duty_switch(t)};
    for (int j = 0; j < 3; ++j) u.mode[j] = select(u.sw[j] >= T(0.0), T(1.0), T(0.0));
    u.on = u.mode[0] * u.mode[1] * u.mode[2];
    return u;
  }

  /// dy/dt under a held control, for the held-control scheme. With the central term alone
  /// (forces.point_mass_only()) the mee rates need only (cos L, sin L), given by the scheme.
  /// held_direction false: only the modes are held and the direction is the law's at each stage.
  void held_rates(const T& t, const ode::Vec<T, dim>& y, const T& cos_l, const T& sin_l, const Hold& u,
                  bool held_direction, ode::Vec<T, dim>& dy) const requires(F == Formulation::mee) {
    if (point_mass_ && held_direction) {
      const T accel_km_s2 = thrust_n * 1e-3 / y[6];
      mee_rates_of(y, cos_l, sin_l, (u.on * accel_km_s2) * u.dir_ric, dy);
      dy[6] = -u.on * mdot_kg_s;
      return;
    }
    const CartesianState<T> s = mee_to_cartesian(ModifiedEquinoctial<T>{y[0], y[1], y[2], y[3], y[4], y[5]}, cos_l,
                                                 sin_l, forces.gravity.model.mu_km3_s2);
    const Vec3<T> dir = held_direction ? u.dir_ric : law_direction(s, y[6], thrust_n * 1e-3 / y[6]);
    if (point_mass_) {
      const T accel_km_s2 = thrust_n * 1e-3 / y[6];
      mee_rates_of(y, cos_l, sin_l, (u.on * accel_km_s2) * dir, dy);
      dy[6] = -u.on * mdot_kg_s;
    } else {
      rates(t, y, s, dir, u.on, dy);
    }
  }

  /// The terminal switching functions alone (events 0-2: altitude floor, propellant, converged),
  /// without the coasting switch's law evaluation.
  void terminal(const T&, const ode::Vec<T, dim>& y, ode::Vec<T, 3>& g) const {
    const CartesianState<T> s = cartesian(y);
    g[0] = norm(s.r_km) - T(forces.gravity.model.re_km + altitude_floor_km);
    g[1] = y[6] - dry_mass_kg;
    g[2] = law_convergence(s);
  }

  /// The law's thrust direction: its direction() when it has one (cheaper), else command()'s.
  Vec3<T> law_direction(const CartesianState<T>& s, const T& mass_kg, const T& accel_km_s2) const {
    if constexpr (requires { law.direction(s, mass_kg, accel_km_s2); }) {
      if constexpr (has_lane_params) {
        if (law_lanes_on) return law.direction(s, mass_kg, accel_km_s2, law_lanes);
      }
      return law.direction(s, mass_kg, accel_km_s2);
    } else {
      return law_command(s, mass_kg, accel_km_s2).dir_ric;
    }
  }

  void events(const T& t, const ode::Vec<T, dim>& y, ode::Vec<T, n_events>& g) const {
    const CartesianState<T> s = cartesian(y);
    g[0] = norm(s.r_km) - T(forces.gravity.model.re_km + altitude_floor_km);
    g[1] = y[6] - dry_mass_kg;
    g[2] = law_convergence(s);
    g[3] = coasting ? law_command(s, y[6], thrust_n * 1e-3 / y[6]).coast_switch +
                          select(law_on > T(0.5), T(coast_band), T(-coast_band))
                    : T(1.0);
    g[4] = shadow_switch(t, s.r_km);
    g[5] = duty_switch(t);
    g[6] = escape_switch(s);
  }

  /// > 0 while bound and inside escape_radius_km: 1 - r v^2 / (2 mu) (energy v^2/2 - mu/r < 0
  /// exactly when it is > 0) and 1 - r / r_escape.
  T escape_switch(const CartesianState<T>& s) const {
    const T r = norm(s.r_km);
    T g = T(1.0) - r * norm2(s.v_km_s) * (0.5 / forces.gravity.model.mu_km3_s2);
    if (escape_radius_km > 0.0) g = lm::min(g, T(1.0) - r * (1.0 / escape_radius_km));
    return g;
  }

  ode::EventSpec event_spec(int e) const {
    switch (e) {
      case 0: return {ode::EventAction::terminate, -1, Outcome::altitude_floor};
      case 1: return {ode::EventAction::terminate, -1, Outcome::propellant_exhausted};
      case 2: return {ode::EventAction::terminate, -1, Outcome::converged};
      case 6: return {ode::EventAction::terminate, -1, Outcome::escaped};
      default: return {ode::EventAction::restart, 0, Outcome::event};
    }
  }

  /// Scratch of the full gravity field (allocated at set-up by on_start, never in a step).
  mutable FieldWorkspace<T> field_ws;
  bool point_mass_ = false;  ///< forces.point_mass_only(), cached by on_start

  /// Modes from the signs of the switching functions at the start.
  void on_start(const mask_t<T>& lanes, const T& t, const ode::Vec<T, dim>& y) {
    if (forces.field && !field_ws) field_ws = FieldWorkspace<T>(forces.field->gravity->degree());
    point_mass_ = forces.point_mass_only();
    // the coasting mode starts on (then off only below -coast_band), whatever case this lane flew
    // before: a lane's start does not depend on the batch engine's order
    law_on = select(lanes, T(1.0), law_on);
    ode::Vec<T, n_events> g;
    events(t, y, g);
    law_on = select(lanes, select(g[3] >= T(0.0), T(1.0), T(0.0)), law_on);
    sun_on = select(lanes, select(g[4] >= T(0.0), T(1.0), T(0.0)), sun_on);
    duty_on = select(lanes, select(g[5] >= T(0.0), T(1.0), T(0.0)), duty_on);
  }

  /// A zero crossing toggles its mode (the engine keeps each event's sign consistent across
  /// the crossing, so toggling cannot drift).
  void on_event(int e, const mask_t<T>& lanes, const T&, ode::Vec<T, dim>&) {
    if (e == 3) law_on = select(lanes, T(1.0) - law_on, law_on);
    if (e == 4) sun_on = select(lanes, T(1.0) - sun_on, sun_on);
    if (e == 5) duty_on = select(lanes, T(1.0) - duty_on, duty_on);
  }

  /// The sample at (t, y) for a scalar system (modes as they are in this object).
  GuidedSample sample(double t, const ode::Vec<double, dim>& y) const requires std::is_same_v<T, double> {
    const CartesianState<double> s = cartesian(y);
    const GuidanceCommand<double> c = law_command(s, y[6], thrust_n * 1e-3 / y[6]);
    const ThrustAngles<double> ang = angles_from_ric_direction(c.dir_ric);
    return {t,         s, cartesian_to_keplerian(s, forces.gravity.model.mu_km3_s2), y[6], ang.alpha_rad, ang.beta_rad,
            throttle()};
  }

  /// > 0 in sunlight, < 0 in shadow (the switching functions of core/forces/srp.hpp).
  T shadow_switch(const T& t, const Vec3<T>& r_km) const {
    if (thrust_shadow == ShadowModel::none) return T(1.0);
    const Vec3<T> sun = sun_position_eme2000_km(T(epoch_tt_s) + t);
    const double re = forces.gravity.model.re_km;
    return thrust_shadow == ShadowModel::cylindrical ? umbra_switch_cylindrical(r_km, sun, re)
                                                     : penumbra_switch_conical(r_km, sun, re);
  }

  /// Continuous and periodic, > 0 during the on windows: cos(2 pi (t - t0 - on/2) / P) -
  /// cos(pi on / P), P = on + off; its zeros are exactly the switch times.
  T duty_switch(const T& t) const {
    if (!duty.enabled()) return T(1.0);
    const double period = duty.on_s + duty.off_s;
    const double w = 2.0 * std::numbers::pi / period;
    return lm::cos((t - (duty.start_s + 0.5 * duty.on_s)) * w) - T(std::cos(std::numbers::pi * duty.on_s / period));
  }
};

}  // namespace lotus
