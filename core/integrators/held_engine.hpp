#pragma once
// The held-control scheme for many-revolution guided transfers: the guidance law is evaluated
// once per segment of true longitude and its command (thrust direction in RIC, throttle) is held
// over the segment, which is integrated with a fixed-step explicit Runge-Kutta method in the
// modified equinoctial elements with the true longitude L as the independent variable.
//
// Why: with the law at every stage of an adaptive Cartesian DOP853 (rk_engine.hpp), a
// GTO-to-GEO Q-law transfer costs ~24,000 step attempts, most of them spent on coasting switches
// that chatter along sliding arcs (results/bench/README.md), and each attempt evaluates the law
// 12 times. Holding the command over fixed segments is how the published Q-law tools fly it
// (pyqlaw: the control held over 5 deg steps; Petropoulos 2004 and Varga & Perez 2016 hold it
// over sub-arcs too): one law evaluation per segment, no sliding mode (a mode changes only at a
// segment boundary), and the dynamics within a segment are smooth, so a fixed-step method is
// exact to its order. With L as the independent variable (a regularisation: Betts, Practical
// Methods for Optimal Control, 2nd ed., sec. 6.3) every revolution gets the same number of
// segments whatever the eccentricity, and the elements are slow: dz/dL = (dz/dt) / (dL/dt),
// dt/dL = 1 / (dL/dt), z = (p, f, g, h, k, t, m).
//
// The price is a discretisation of the control: switching instants are known to one segment and
// the trajectory is that of a piecewise-constant control, a different (and slightly worse)
// control than the continuous law. Its effect on a transfer is measured against the adaptive
// scheme and against smaller segments in tests/core/test_held_engine.cpp and
// results/bench/README.md.
//
// Interface: the same as ode::Engine (load_lane / prime / step / outcome / ...; the state y is
// the system's, (p, f, g, h, k, L, m), and t() is time), so the batch engine (core/batch) runs it
// through ode::EngineFor. System concept (GuidedSystem<T, Law, Formulation::mee>):
//   Hold hold(t, y): the command to hold, decided at the segment's start;
//   held_rates(t, y, cos L, sin L, hold, dy): dy/dt under the held command;
//   terminal(t, y, g[3]), terminal_cs(t, y, cos L, sin L, g[3]): altitude floor, propellant,
//   convergence (each ends the lane at its located zero);
//   thrust_n, forces.gravity.model.mu_km3_s2 (optional: the error control's estimate);
//   on_start(lanes, t, y).
// Error control (Settings::hold_tol, 1e-6 recommended; 0, the default, = fixed segments): each
// segment's length is chosen per lane so that the velocity error of holding the command,
// estimated from the command's change over the segment (hold_error), stays below hold_tol times
// the circular speed;
// a segment over it is flown again shorter (at most hold_step_rad, at least hold_min_step_rad).
// Under the error control the scheme is also second order in the segment length: the accepted
// segment is flown again with the direction varying linearly in L from its start's command to
// its end's, and a mode switch inside it is located on the segment itself (the law's switching
// function, Illinois) rather than by linear interpolation, which on coast arcs was the largest
// error. Without error control a segment near the apoapsis of an eccentric orbit at high thrust
// lasts long enough to move a by several percent under one command (tests/core/test_held_engine.cpp:
// at 1e-2 m/s^2 on the gto-geo GTO, fixed 2.5 deg segments never converge; with the error control
// final mass and time of flight are within 0.05 % of the adaptive flight).
// Stops: the time limit is met exactly by shortening the last segment, and the terminal
// conditions (altitude floor, empty tank, convergence) are located inside the segment where
// their function changes sign (Illinois on the segment's length; the earliest wins), so a lane
// never burns past its tank nor past its target. A non-finite state ends the lane with
// Outcome::non_finite at its last good state. Nothing allocates inside a step; a lane's arithmetic
// depends on its own data only (the number of rejected attempts differs per lane, but a lane's
// result comes from its own attempts only), so SIMD lanes equal scalar runs bit for bit.
#include <array>
#include <cmath>
#include <vector>

#include "core/integrators/events.hpp"
#include "core/integrators/rk_engine.hpp"
#include "core/math/vec3.hpp"

namespace lotus::ode {

/// Scheme tag: hold the control over segments of Settings::hold_step_rad of true longitude, each
/// integrated with Settings::hold_substeps steps of the explicit table Inner (Rk4, Dopri5's or
/// Dop853's high-order weights; embedded error weights unused).
template <class Inner = Rk4>
struct HeldLongitude {
  using inner = Inner;
};

/// Dense output of the last segment in time: cubic Hermite on (y0, dy0/dt, y1, dy1/dt) under the
/// held command (order 3; for recorded samples, not for locating events).
template <class T, int N>
struct HeldDense {
  std::array<std::array<T, N>, 4> r{};
  std::array<T, N> eval(const T& theta) const {
    std::array<T, N> out;
    const T t1 = T(1.0) - theta;
    for (int q = 0; q < N; ++q) out[q] = r[0][q] + theta * (r[1][q] + t1 * (r[2][q] + theta * r[3][q]));
    return out;
  }
};

template <class T>
struct SinCos {
  T s, c;
};
/// sin and cos of a small angle, |x| <= 0.2 rad, by their Taylor series to x^15 and x^14 (the
/// first omitted terms are below 0.2^16 / 16! = 3e-25): the same arithmetic on every lane type,
/// so SIMD lanes equal scalar runs, and no lane-by-lane library call (the stage angles of a
/// segment are the start's rotated by these).
template <class T>
inline SinCos<T> small_sincos(const T& x) {
  const T x2 = x * x;
  T s = T(-1.0 / 1307674368000.0);  // -1/15!
  s = s * x2 + 1.0 / 6227020800.0;
  s = s * x2 - 1.0 / 39916800.0;
  s = s * x2 + 1.0 / 362880.0;
  s = s * x2 - 1.0 / 5040.0;
  s = s * x2 + 1.0 / 120.0;
  s = s * x2 - 1.0 / 6.0;
  s = x + x * x2 * s;
  T c = T(-1.0 / 87178291200.0);  // -1/14!
  c = c * x2 + 1.0 / 479001600.0;
  c = c * x2 - 1.0 / 3628800.0;
  c = c * x2 + 1.0 / 40320.0;
  c = c * x2 - 1.0 / 720.0;
  c = c * x2 + 1.0 / 24.0;
  c = c * x2 - 0.5;
  c = 1.0 + x2 * c;
  return {s, c};
}

template <class Inner, class Sys, class T>
class HeldEngine {
 public:
  static constexpr int N = Sys::dim;
  static constexpr int S = Inner::stages;
  static constexpr int W = width_v<T>;
  static_assert(N == 7, "held-control scheme: state (p, f, g, h, k, L, m)");
  using Y = Vec<T, N>;
  using M = mask_t<T>;
  using Hold = typename Sys::Hold;
  /// terminal functions: the system's three (altitude floor, propellant, converged) and escape
  static constexpr int NT = 4;

  HeldEngine(Sys& sys, const Settings& settings) : sys_(sys), set_(settings) {
    set_.validate("integrator settings");
    active_ = T(0.0) > T(1.0);
    loaded_ = active_;
    hold_valid_ = active_;
    for (int l = 0; l < W; ++l) outcome_[l] = Outcome::time_limit;
  }

  void load_lane(int l, double t0, const std::array<double, N>& y0, double t_end) {
    set_lane(t_, l, t0);
    set_lane(t_end_, l, t_end);
    set_lane(dir_, l, t_end >= t0 ? 1.0 : -1.0);
    for (int q = 0; q < N; ++q) set_lane(y_[q], l, y0[q]);
    set_lane(steps_, l, 0.0);
    set_lane(rejected_, l, 0.0);
    set_lane(h_next_, l, set_.hold_step_rad);
    set_lane(loaded_, l, true);
    set_lane(hold_valid_, l, false);
    outcome_[l] = Outcome::running;
  }

  void prime() {
    const M m = loaded_;
    if (none(m)) return;
    sys_.on_start(m, t_, y_);
    // lanes already beyond a terminal condition end at once (as in ode::Engine)
    M past = m && !m;
    Vec<T, NT> g;
    terminal_all(t_, y_, lm::cos(y_[5]), lm::sin(y_[5]), g);
    for (int e = 0; e < NT; ++e) detail::end_where<T>(m, g[e] <= T(0.0), kTerminalOutcome[e], outcome_, past);
    // backward flight: dt/dL < 0 is not a held-longitude segment (L always increases)
    detail::end_where<T>(m, dir_ < T(0.0), Outcome::non_finite, outcome_, past);
    detail::start_lanes(m, past, t_, t_end_, active_, loaded_, outcome_);
    // a non-finite start ends the lane (an outcome found above stays)
    M bad = m && !m;
    for (int q = 0; q < N; ++q) bad = bad || !is_finite(y_[q]);
    detail::set_outcome<T>(m && bad && !past, Outcome::non_finite, outcome_);
    active_ = active_ && !bad;
  }

  void start(double t0, const std::array<double, N>& y0, double t_end) {
    for (int l = 0; l < W; ++l) load_lane(l, t0, y0, t_end);
    prime();
  }

  bool any_active() const { return any(active_); }
  void run() {
    while (any(active_)) step();
  }

  /// One segment on every active lane.
  void step() {
    const M act = active_;
    // The command at the segment's start: cached from the previous segment's end (the same state),
    // evaluated afresh for lanes loaded since.
    if (any(act && !hold_valid_)) {
      const M fresh_lanes = act && !hold_valid_;
      cos_l_ = select(fresh_lanes, lm::cos(y_[5]), cos_l_);
      sin_l_ = select(fresh_lanes, lm::sin(y_[5]), sin_l_);
      Vec<T, 3> g0;
      const Hold fresh = command_at(t_, y_, cos_l_, sin_l_, g0, start_mode());
      merge_hold(fresh_lanes, fresh, hold_);
      if constexpr (requires { sys_.set_modes(fresh_lanes, fresh); }) sys_.set_modes(fresh_lanes, fresh);
    }
    const Hold u0 = hold_;
    const T t_tol = T(1e-12) * (lm::abs(t_end_) + T(1.0));
    // Error control (Settings::hold_tol): the segment is flown with the lane's proposed length,
    // the command at its end is evaluated (it is the next segment's command anyway, so an accepted
    // segment costs nothing more), and a lane whose estimate hold_error exceeds the tolerance flies
    // the segment again, shorter. The estimate is O(h^2) (the command's change and the segment's
    // duration are both O(h)), so the next length is h sqrt(tol / err) with a safety factor.
    const bool control = set_.hold_tol > 0.0;
    const T tol = T(set_.hold_tol);
    const T h_max = T(set_.hold_step_rad);
    const T h_min = T(std::min(set_.hold_min_step_rad, set_.hold_step_rad));
    T h_try = select(act, h_next_, h_max);
    Y y1 = y_;
    T t1 = t_, c1 = cos_l_, s1 = sin_l_, h_seg = h_try, err = T(0.0);
    Hold u1 = u0;
    Vec<T, NT> g{};
    M pending = act;
    for (int attempt = 0;; ++attempt) {
      Y yp;
      T tp, cp, sp, hp;
      segment_to_end(pending, u0, h_try, yp, tp, cp, sp, hp);
      detail::merge<T, N>(pending, yp, y1);
      t1 = select(pending, tp, t1);
      c1 = select(pending, cp, c1);
      s1 = select(pending, sp, s1);
      h_seg = select(pending, hp, h_seg);
      Vec<T, 3> gp;
      const Hold up = command_at(tp, yp, cp, sp, gp, u0.mode[0]);
      merge_hold(pending, up, u1);
      for (int e = 0; e < 3; ++e) g[e] = select(pending, gp[e], g[e]);
      g[3] = select(pending, escape_fn(yp, cp, sp), g[3]);
      if (!control) break;
      err = select(pending, hold_error(y_, t_, tp, u0, up), err);
      const M reject = pending && (err > tol) && (h_seg > h_min);
      if (none(reject) || attempt >= 16) break;
      const T shrink = lm::clamp(0.9 * lm::sqrt(tol / select(reject, err, T(1.0))), T(0.1), T(0.9));
      h_try = select(reject, lm::max(h_min, h_seg * shrink), h_try);
      rejected_ = rejected_ + select(reject, T(1.0), T(0.0));
      pending = reject;
    }
    if (control) {
      // the next segment's length: grown (at most x2) where the estimate allows
      const T grow = select(err > T(0.0),
                            lm::clamp(0.9 * lm::sqrt(tol / select(err > T(0.0), err, T(1.0))), T(0.2), T(2.0)), T(2.0));
      h_next_ = select(act, lm::clamp(h_try * grow, h_min, h_max), h_next_);
      // Second order in the segment length: the segment just accepted (flown under u0 held, a
      // left-endpoint rule whose error is the first-order term hold_error estimates) is flown again
      // with the direction varying linearly in L from u0 to the command at its end, u1 (a
      // trapezoidal rule for the control: its local error is O(h^3), so the global error falls as
      // h^2, where holding u0 gives h). Every later re-flight of this segment (the switch split,
      // the stops) uses the same line. A lane whose segment was shortened to its end time keeps
      // the held flight (that one segment's time is met exactly).
      line_on_ = true;
      const T inv_h = T(1.0) / select(h_seg > T(0.0), h_seg, T(1.0));
      line_d0_ = u0.dir_ric;
      line_slope_ = {(u1.dir_ric.x - u0.dir_ric.x) * inv_h, (u1.dir_ric.y - u0.dir_ric.y) * inv_h,
                     (u1.dir_ric.z - u0.dir_ric.z) * inv_h};
      line_l0_ = y_[5];
      const M redo = act && (t1 < t_end_ - t_tol);
      line_slope_ = {select(redo, line_slope_.x, T(0.0)), select(redo, line_slope_.y, T(0.0)),
                     select(redo, line_slope_.z, T(0.0))};
      if (any(redo)) {
        Y yc;
        T tc, cc, sc;
        segment(redo, t_, y_, cos_l_, sin_l_, u0, h_seg, yc, tc, cc, sc);
        detail::merge<T, N>(redo, yc, y1);
        t1 = select(redo, tc, t1);
        c1 = select(redo, cc, c1);
        s1 = select(redo, sc, s1);
        Vec<T, NT> gc;
        terminal_all(t1, y1, c1, s1, gc);
        for (int e = 0; e < NT; ++e) g[e] = select(redo, gc[e], g[e]);
      }
    }
    // The command at the segment's end (the next segment's start) is u1. Where a mode flipped
    // inside the segment, its switching function's zero is placed by linear interpolation in L,
    // theta = s0 / (s0 - s1), and the segment is flown again in two parts: the old modes up to the
    // switch, then the command of the switch point with the flipped mode, so a switch costs an
    // error O(h^2) in its instant instead of O(h) (the segment's end stays at L0 + h).
    // Part a of a segment: [0, h_a] under u0; part b: (h_a, h_seg] from (t_a, y_a) under u_b.
    T h_a = h_seg, t_a = t_, c_a = cos_l_, s_a = sin_l_;
    Y y_a = y_;
    Hold u_b = u0;
    if (set_.locate_switches) {
      T theta = T(2.0);
      std::array<M, 3> flip;
      for (int j = 0; j < 3; ++j) {
        flip[j] = act && (u1.mode[j] != u0.mode[j]);
        const T den = u0.sw[j] - u1.sw[j];
        const T th = lm::clamp(u0.sw[j] / select(den != T(0.0), den, T(1.0)), T(0.0), T(1.0));
        theta = select(flip[j], lm::min(theta, th), theta);
      }
      const M split = act && (theta <= T(1.0));
      if (control && any(split)) theta = refine_switch(split, flip, u0, u1, h_seg, theta);
      if (any(split)) {
        const T h1 = select(split, theta * h_seg, T(0.0));
        Y ya;
        T ta, ca, sa;
        segment(split, t_, y_, cos_l_, sin_l_, u0, h1, ya, ta, ca, sa);
        // after the switch: the command of the segment's end (u1, evaluated on the unsplit
        // flight: its state differs from the split one's by the thrust of a fraction of a
        // segment, the order of what holding the command neglects anyway), with the first switch
        // to flip in its post-crossing mode and the others as they were at the start; u1 is then
        // also the next segment's command.
        Hold um = u1;
        for (int j = 0; j < 3; ++j) {
          const T den = u0.sw[j] - u1.sw[j];
          const T thj = lm::clamp(u0.sw[j] / select(den != T(0.0), den, T(1.0)), T(0.0), T(1.0));
          const M first = split && flip[j] && (thj == theta);
          um.mode[j] = select(first, u1.mode[j], u0.mode[j]);
        }
        um.on = um.mode[0] * um.mode[1] * um.mode[2];
        Y yb;
        T tb, cb, sb;
        segment(split, ta, ya, ca, sa, um, h_seg - h1, yb, tb, cb, sb);
        detail::merge<T, N>(split, yb, y1);
        t1 = select(split, tb, t1);
        c1 = select(split, cb, c1);
        s1 = select(split, sb, s1);
        h_a = select(split, h1, h_a);
        detail::merge<T, N>(split, ya, y_a);
        t_a = select(split, ta, t_a);
        c_a = select(split, ca, c_a);
        s_a = select(split, sa, s_a);
        merge_hold(split, um, u_b);
        // the terminal functions at the split flight's end
        Vec<T, NT> gb;
        terminal_all(t1, y1, c1, s1, gb);
        for (int e = 0; e < NT; ++e) g[e] = select(split, gb[e], g[e]);
      }
    }
    // Stops inside the segment: a terminal function (altitude floor, propellant, convergence)
    // that is > 0 at the segment's start (every active lane's is) and <= 0 at its end has its
    // zero located in the segment's length by Illinois, on the segment flown again from its start
    // (parts a and b as above), and the lane ends there: the earliest of the three wins. The stop
    // is taken on the side where the function is <= 0 (the tank is empty, the target met), within
    // 1e-13 of the segment's length.
    M cross_any = act && !act;
    for (int e = 0; e < NT; ++e) cross_any = cross_any || (act && (g[e] <= T(0.0)));
    if (any(cross_any)) {
      Vec<T, NT> g_start;
      terminal_all(t_, y_, cos_l_, sin_l_, g_start);
      T best = T(2.0) * h_max + T(1.0), which = T(-1.0);
      for (int e = 0; e < NT; ++e) {
        M open = act && (g[e] <= T(0.0)) && (g_start[e] > T(0.0));
        if (none(open)) continue;
        T h_lo = T(0.0), f_lo = g_start[e], h_hi = h_seg, f_hi = g[e], side = T(0.0);
        const T h_eps = T(1e-13) * h_seg;
        for (int it = 0; it < 80 && any(open); ++it) {
          const T den = f_lo - f_hi;
          T hc = h_lo + f_lo * (h_hi - h_lo) / select(den > T(0.0), den, T(1.0));
          hc = select(open, lm::clamp(hc, h_lo, h_hi), h_seg);
          Y yc;
          T tc, cc, sc;
          segment_parts(open, u0, h_a, t_a, y_a, c_a, s_a, u_b, hc, yc, tc, cc, sc);
          Vec<T, NT> gc;
          terminal_all(tc, yc, cc, sc, gc);
          const M high = open && (gc[e] > T(0.0));  // before the zero
          const M low = open && !high;
          f_hi = select(high && (side > T(0.0)), f_hi * 0.5, f_hi);  // lo moved twice: Illinois
          f_lo = select(low && (side < T(0.0)), f_lo * 0.5, f_lo);
          h_lo = select(high, hc, h_lo);
          f_lo = select(high, gc[e], f_lo);
          h_hi = select(low, hc, h_hi);
          f_hi = select(low, gc[e], f_hi);
          side = select(high, T(1.0), select(low, T(-1.0), side));
          open = open && (h_hi - h_lo > h_eps) && (f_hi != T(0.0));
        }
        const M cross = act && (g[e] <= T(0.0)) && (g_start[e] > T(0.0));
        const M earlier = cross && (h_hi < best);
        best = select(earlier, h_hi, best);
        which = select(earlier, T(double(e)), which);
      }
      const M stop = act && (which >= T(0.0));
      if (any(stop)) {
        Y ys;
        T ts, cs, ss;
        segment_parts(stop, u0, h_a, t_a, y_a, c_a, s_a, u_b, best, ys, ts, cs, ss);
        detail::merge<T, N>(stop, ys, y1);
        t1 = select(stop, ts, t1);
        c1 = select(stop, cs, c1);
        s1 = select(stop, ss, s1);
        // the winning function is the one that ends the lane below
        for (int e = 0; e < NT; ++e) g[e] = select(stop, select(which == T(double(e)), T(-1.0), T(1.0)), g[e]);
      }
    }
    const M reached_end = act && (t1 >= t_end_ - t_tol);
    // non-finite: keep the last good state
    M bad = act && !act;
    for (int q = 0; q < N; ++q) bad = bad || !is_finite(y1[q]);
    bad = bad || !is_finite(t1);
    const M ok = act && !bad;
    y_prev_ = y_;
    t_prev_ = t_;
    hold_last_ = u0;
    dense_ready_ = false;
    detail::merge<T, N>(ok, y1, y_);
    t_ = select(ok, lm::min(t1, t_end_), t_);
    h_last_ = t_ - t_prev_;
    merge_hold(ok, u1, hold_);
    // the system's modes: those of the next segment (what a sample taken before it reports)
    if constexpr (requires { sys_.set_modes(ok, u1); }) sys_.set_modes(ok, u1);
    cos_l_ = select(ok, c1, cos_l_);
    sin_l_ = select(ok, s1, sin_l_);
    hold_valid_ = hold_valid_ || ok;
    steps_ = steps_ + select(ok, T(1.0), T(0.0));
    finish(bad, Outcome::non_finite);
    M done = ok && !ok;
    for (int e = 0; e < NT; ++e) {
      const M hit = ok && !done && (g[e] <= T(0.0));
      finish(hit, kTerminalOutcome[e]);
      done = done || hit;
    }
    finish(ok && !done && reached_end, Outcome::time_limit);
    finish(active_ && (steps_ >= T(static_cast<double>(set_.max_steps))), Outcome::step_limit);
    line_on_ = false;
  }

  /// Dense output of the last segment in time (theta in [0, 1] over [t_prev, t]).
  const HeldDense<T, N>& dense() {
    if (!dense_ready_) {
      dense_ready_ = true;
      Y f0, f1;
      sys_.held_rates(t_prev_, y_prev_, lm::cos(y_prev_[5]), lm::sin(y_prev_[5]), hold_last_, set_.hold_direction, f0);
      sys_.held_rates(t_, y_, lm::cos(y_[5]), lm::sin(y_[5]), hold_last_, set_.hold_direction, f1);
      const T h = h_last_;
      for (int q = 0; q < N; ++q) {
        const T dy = y_[q] - y_prev_[q];
        dense_.r[0][q] = y_prev_[q];
        dense_.r[1][q] = dy;
        dense_.r[2][q] = h * f0[q] - dy;
        dense_.r[3][q] = dy - h * f1[q] - dense_.r[2][q];
      }
    }
    return dense_;
  }
  T last_step_start() const { return t_prev_; }
  T last_step_size() const { return h_last_; }

  const T& t() const { return t_; }
  const Y& y() const { return y_; }
  Outcome outcome(int l = 0) const { return outcome_[l]; }
  long steps(int l = 0) const { return static_cast<long>(lane(steps_, l)); }
  long rejected(int l = 0) const { return static_cast<long>(lane(rejected_, l)); }
  long fevals() const { return fevals_; }
  M active() const { return active_; }
  Sys& system() { return sys_; }
  /// The command held over the last segment (for diagnostics and sampled output).
  const Hold& last_hold() const { return hold_last_; }

 private:
  /// outcomes of the system's terminal functions 0, 1, 2 (each ends the lane where it is <= 0)
  static constexpr Outcome kTerminalOutcome[NT] = {Outcome::altitude_floor, Outcome::propellant_exhausted,
                                                   Outcome::converged, Outcome::escaped};

  void finish(const M& m, Outcome o) {
    if (any(m)) detail::finish_lanes<T>(m, o, outcome_, active_);
  }

  /// d(z)/dL at true longitude (cos_l, sin_l) for the system state y (y[5] = L) and time t:
  /// components 0-4 and 6 divided by dL/dt, component 5 (the slot of L in y) becomes dt/dL.
  void dz_dl(const T& t, const Y& y, const T& cos_l, const T& sin_l, const Hold& u, Y& dz) const {
    Y dy;
    sys_.held_rates(t, y, cos_l, sin_l, u, set_.hold_direction, dy);
    const T dt_dl = T(1.0) / dy[5];
    for (int q = 0; q < N; ++q) dz[q] = dy[q] * dt_dl;
    dz[5] = dt_dl;
  }

  /// Integrates a segment of length h (rad, per lane) from (t0, y0) on lanes m under the held
  /// command u; writes the state at its end (y1[5] = L0 + h) and the time t1. Lanes outside m get
  /// y0 and t0. Standard segments (h = hold_step_rad) take the stage angles from the rotation
  /// table, others (the shortened last segment, the parts of a split one) from the library.
  void segment(const M& m, const T& t0, const Y& y0, const T& c0, const T& s0, const Hold& u, const T& h, Y& y1, T& t1,
               T& c1, T& s1) {
    const int nsub = set_.hold_substeps;
    const T hs = h * (1.0 / nsub);
    // z: y with t in the slot of L; L tracked separately
    Y z = y0;
    z[5] = t0;
    T l0 = y0[5];
    std::array<Y, S> k;
    for (int j = 0; j < nsub; ++j) {
      detail::static_for<S>([&](auto ic) {
        constexpr std::size_t i = decltype(ic)::value;
        Y zs;
        for (int q = 0; q < N; ++q) {
          T acc = T(0.0);
          detail::static_for<i>([&](auto jc) {
            constexpr double aij = Inner::a[i][decltype(jc)::value];
            if constexpr (aij != 0.0) acc = acc + aij * k[decltype(jc)::value][q];
          });
          zs[q] = z[q] + hs * acc;
        }
        // the stage's angle: (cos, sin)(L0) rotated by the offset (j + c_i) h_sub (small_sincos)
        const T l_stage = l0 + Inner::c[i] * hs;
        const SinCos<T> rot = small_sincos(T(double(j) + Inner::c[i]) * hs);
        const T cl = c0 * rot.c - s0 * rot.s;
        const T sl = s0 * rot.c + c0 * rot.s;
        Y ys = zs;
        ys[5] = l_stage;
        if (line_on_) {
          dz_dl(zs[5], ys, cl, sl, on_line(u, l_stage), k[i]);
        } else {
          dz_dl(zs[5], ys, cl, sl, u, k[i]);
        }
        ++fevals_;
      });
      for (int q = 0; q < N; ++q) {
        T acc = T(0.0);
        detail::static_for<S>([&](auto jc) {
          constexpr double bj = Inner::b[decltype(jc)::value];
          if constexpr (bj != 0.0) acc = acc + bj * k[decltype(jc)::value][q];
        });
        z[q] = z[q] + hs * acc;
      }
      l0 = l0 + hs;
    }
    t1 = select(m, z[5], t0);
    z[5] = y0[5] + h;
    for (int q = 0; q < N; ++q) y1[q] = select(m, z[q], y0[q]);
    // cos, sin at the end: rotated by the whole segment (the rounding this adds per segment,
    // ~1e-16, is a random walk: ~1e-14 after 10^4 segments)
    const SinCos<T> rot = small_sincos(h);
    c1 = select(m, c0 * rot.c - s0 * rot.s, c0);
    s1 = select(m, s0 * rot.c + c0 * rot.s, s0);
  }

  /// Escape (Outcome::escaped): > 0 while the osculating orbit is an ellipse, 1 - (f^2 + g^2)
  /// (energy < 0 exactly when e < 1; beyond it dL/dt still exists but the true longitude no longer
  /// sweeps a whole revolution, so the scheme's independent variable is lost), and, when
  /// Settings::escape_radius_km > 0, while r is inside it (1 - r / r_escape).
  T escape_fn(const Y& y, const T& cos_l, const T& sin_l) const {
    T g = T(1.0) - (y[1] * y[1] + y[2] * y[2]);
    if (set_.escape_radius_km > 0.0) {
      const T w = T(1.0) + y[1] * cos_l + y[2] * sin_l;
      const T r = y[0] / w;
      g = lm::min(g, select(w > T(0.0), T(1.0) - r * (1.0 / set_.escape_radius_km), T(-1.0)));
    }
    return g;
  }
  /// The terminal functions at (t, y) with (cos L, sin L) given.
  void terminal_all(const T& t, const Y& y, const T& cos_l, const T& sin_l, Vec<T, NT>& g) const {
    Vec<T, 3> g3;
    sys_.terminal_cs(t, y, cos_l, sin_l, g3);
    for (int e = 0; e < 3; ++e) g[e] = g3[e];
    g[3] = escape_fn(y, cos_l, sin_l);
  }

  /// Flies the lanes m from the engine's state over h_try under u; the lanes that would pass their
  /// end time get the segment shortened so that it ends there: t(h) is smooth, increasing and
  /// nearly linear in h, so the Illinois variant of regula falsi (Dowell & Jarratt 1971) on
  /// [0, h_try] converges in a few passes. h_out: the length flown.
  void segment_to_end(const M& m, const Hold& u0, const T& h_try, Y& y1, T& t1, T& c1, T& s1, T& h_out) {
    segment(m, t_, y_, cos_l_, sin_l_, u0, h_try, y1, t1, c1, s1);
    h_out = h_try;
    const T t_tol = T(1e-12) * (lm::abs(t_end_) + T(1.0));
    M over = m && (t1 > t_end_);
    if (none(over)) return;
    T h_lo = T(0.0), f_lo = t_ - t_end_, h_hi = h_try, f_hi = t1 - t_end_, side = T(0.0);
    for (int it = 0; it < 30 && any(over); ++it) {
      const T den = f_hi - f_lo;
      T hc = h_lo - f_lo * (h_hi - h_lo) / select(den > T(0.0), den, T(1.0));
      hc = select(over, lm::clamp(hc, h_lo, h_hi), h_try);
      Y yc;
      T tc, cc, sc;
      segment(over, t_, y_, cos_l_, sin_l_, u0, hc, yc, tc, cc, sc);
      detail::merge<T, N>(over, yc, y1);
      t1 = select(over, tc, t1);
      c1 = select(over, cc, c1);
      s1 = select(over, sc, s1);
      h_out = select(over, hc, h_out);
      const T fc = tc - t_end_;
      const M high = over && (fc > T(0.0));
      const M low = over && !high;
      f_lo = select(high && (side > T(0.0)), f_lo * 0.5, f_lo);  // hi moved twice: Illinois
      f_hi = select(low && (side < T(0.0)), f_hi * 0.5, f_hi);
      h_hi = select(high, hc, h_hi);
      f_hi = select(high, fc, f_hi);
      h_lo = select(low, hc, h_lo);
      f_lo = select(low, fc, f_lo);
      side = select(high, T(1.0), select(low, T(-1.0), side));
      over = over && (lm::abs(fc) > t_tol);
    }
  }

  /// The segment flown from the engine's state to length x on lanes m, in its parts: under u0 up
  /// to h_a, then from (t_a, y_a) under u_b (lanes without a split have h_a = the whole segment).
  void segment_parts(const M& m, const Hold& u0, const T& h_a, const T& t_a, const Y& y_a, const T& c_a, const T& s_a,
                     const Hold& u_b, const T& x, Y& y1, T& t1, T& c1, T& s1) {
    const M in_a = m && (x <= h_a);
    const M in_b = m && !in_a;
    segment(in_a, t_, y_, cos_l_, sin_l_, u0, select(in_a, x, T(0.0)), y1, t1, c1, s1);
    if (any(in_b)) {
      Y yb;
      T tb, cb, sb;
      segment(in_b, t_a, y_a, c_a, s_a, u_b, select(in_b, x - h_a, T(0.0)), yb, tb, cb, sb);
      detail::merge<T, N>(in_b, yb, y1);
      t1 = select(in_b, tb, t1);
      c1 = select(in_b, cb, c1);
      s1 = select(in_b, sb, s1);
    }
  }

  /// The error estimate of holding u0 over a segment from (t0, y0) to time t1 where the command
  /// has become u1: with the command varying linearly in time from u0 to u1, the thrust
  /// acceleration a = F / m gives the velocity a (t1 - t0) (u0 + u1) / 2, holding u0 gives
  /// a (t1 - t0) u0; the difference, a |t1 - t0| |u1 - u0| / 2, relative to the circular speed
  /// sqrt(mu / p) at the start. Directions are RIC unit vectors (the frame the command is held
  /// in); a coasting segment (both commands off) has no error. Needs the system's thrust_n and
  /// gravity model (GuidedSystem); a system without them gets 0 (no error control).
  T hold_error(const Y& y0, const T& t0, const T& t1, const Hold& u0, const Hold& u1) const {
    if constexpr (requires {
                    sys_.thrust_n;
                    sys_.forces.gravity.model.mu_km3_s2;
                  }) {
      const T dx = u1.dir_ric.x - u0.dir_ric.x, dy = u1.dir_ric.y - u0.dir_ric.y, dz = u1.dir_ric.z - u0.dir_ric.z;
      const T du = lm::sqrt(dx * dx + dy * dy + dz * dz);
      const T on = lm::max(u0.on, u1.on);
      const T acc_km_s2 = sys_.thrust_n * 1e-3 / y0[6];
      const T v_km_s = lm::sqrt(T(sys_.forces.gravity.model.mu_km3_s2) / y0[0]);
      const T e = 0.5 * on * acc_km_s2 * lm::abs(t1 - t0) * du / v_km_s;
      return select(is_finite(e), e, T(0.0));
    } else {
      return T(0.0);
    }
  }

  /// The system's command at (t, y) (Sys::hold), with, under the error control, the coasting
  /// switch shifted by the system's hysteresis band (GuidedSystem::coast_band) according to the
  /// coasting mode mode0 of the segment being flown: thrust stops where the switch falls below
  /// -band and resumes where it rises above +band, as on the adaptive scheme (its event 3), so that
  /// both schemes fly one law (without it a coast arc whose switch grazes into (0, band) thrusts on
  /// the held scheme only). Fixed segments (hold_tol = 0) keep the plain switch (as pyqlaw: the
  /// benchmark setting); a mode changes at most once per segment there anyway.
  Hold command_at(const T& t, const Y& y, const T& c, const T& s, Vec<T, 3>& g, const T& mode0) const {
    Hold u = sys_.hold(t, y, c, s, g);
    if constexpr (requires { sys_.coast_band; }) {
      if (set_.hold_tol > 0.0) {
        u.sw[0] = u.sw[0] + select(mode0 > T(0.5), T(sys_.coast_band), T(-sys_.coast_band));
        u.mode[0] = select(u.sw[0] >= T(0.0), T(1.0), T(0.0));
        u.on = u.mode[0] * u.mode[1] * u.mode[2];
      }
    }
    return u;
  }
  /// The coasting mode a freshly loaded lane starts in (the system's, set by on_start).
  T start_mode() const {
    if constexpr (requires { sys_.law_on; }) {
      return sys_.law_on;
    } else {
      return T(1.0);
    }
  }

  /// Under the error control, the zero of the first switch to flip (the linear estimate theta in
  /// the segment's fraction) found on the segment itself: Illinois (Dowell & Jarratt 1971) on the
  /// switching function of the law at the segment flown to a fraction x, bracketed by the
  /// segment's ends (where its signs differ), to 1e-10 of the segment. The linear estimate
  /// misplaces a switch by O(h^2) of the curvature of the switching function; on coast arcs that
  /// is the held scheme's largest error (measured on gto-geo at 1e-2 m/s^2 with the law's direction
  /// at every stage: 2.5 deg segments -20 % in time of flight, 0.1 deg still -0.02 %).
  T refine_switch(const M& split, const std::array<M, 3>& flip, const Hold& u0, const Hold& u1, const T& h_seg,
                  const T& theta0) {
    // the switch refined: the first of the linear estimates (lowest j on a tie)
    T jsel = T(-1.0);
    for (int j = 2; j >= 0; --j) {
      const T den = u0.sw[j] - u1.sw[j];
      const T thj = lm::clamp(u0.sw[j] / select(den != T(0.0), den, T(1.0)), T(0.0), T(1.0));
      jsel = select(split && flip[j] && (thj == theta0), T(double(j)), jsel);
    }
    auto pick = [&](const Hold& u) {
      return select(jsel == T(0.0), u.sw[0], select(jsel == T(1.0), u.sw[1], u.sw[2]));
    };
    T x_lo = T(0.0), f_lo = pick(u0), x_hi = T(1.0), f_hi = pick(u1), side = T(0.0);
    // f_lo has the start's sign; sign-normalise so that f > 0 before the zero
    const T sgn = select(f_lo >= T(0.0), T(1.0), T(-1.0));
    f_lo = f_lo * sgn;
    f_hi = f_hi * sgn;
    M open = split && (f_hi < T(0.0));
    T x = theta0;
    for (int it = 0; it < 40 && any(open); ++it) {
      const T den = f_lo - f_hi;
      T xc = x_lo + f_lo * (x_hi - x_lo) / select(den > T(0.0), den, T(1.0));
      xc = select(open, lm::clamp(xc, x_lo, x_hi), x);
      Y yc;
      T tc, cc, sc;
      segment(open, t_, y_, cos_l_, sin_l_, u0, xc * h_seg, yc, tc, cc, sc);
      Vec<T, 3> gc;
      const Hold uc = command_at(tc, yc, cc, sc, gc, u0.mode[0]);
      const T fc = pick(uc) * sgn;
      const M high = open && (fc > T(0.0));
      const M low = open && !high;
      f_hi = select(high && (side > T(0.0)), f_hi * 0.5, f_hi);
      f_lo = select(low && (side < T(0.0)), f_lo * 0.5, f_lo);
      x_lo = select(high, xc, x_lo);
      f_lo = select(high, fc, f_lo);
      x_hi = select(low, xc, x_hi);
      f_hi = select(low, fc, f_hi);
      side = select(high, T(1.0), select(low, T(-1.0), side));
      x = select(open, x_hi, x);
      open = open && (x_hi - x_lo > T(1e-10)) && (fc != T(0.0));
    }
    return select(split, x, theta0);
  }

  /// u with the direction of the segment's line at true longitude l (second-order control, see
  /// step()): d0 + (l - L0) slope, normalised; where that sum is short (the command turns by more
  /// than ~120 deg over the segment: a jump, which no interpolation resolves) u's own direction.
  Hold on_line(const Hold& u, const T& l) const {
    Hold v = u;
    const T x = l - line_l0_;
    const Vec3<T> d{line_d0_.x + x * line_slope_.x, line_d0_.y + x * line_slope_.y, line_d0_.z + x * line_slope_.z};
    const T n = lm::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    const M good = n > T(0.5);
    const T inv = T(1.0) / select(good, n, T(1.0));
    v.dir_ric = {select(good, d.x * inv, u.dir_ric.x), select(good, d.y * inv, u.dir_ric.y),
                 select(good, d.z * inv, u.dir_ric.z)};
    return v;
  }

  static void merge_hold(const M& m, const Hold& src, Hold& dst) {
    dst.dir_ric.x = select(m, src.dir_ric.x, dst.dir_ric.x);
    dst.dir_ric.y = select(m, src.dir_ric.y, dst.dir_ric.y);
    dst.dir_ric.z = select(m, src.dir_ric.z, dst.dir_ric.z);
    dst.on = select(m, src.on, dst.on);
    for (int j = 0; j < 3; ++j) {
      dst.sw[j] = select(m, src.sw[j], dst.sw[j]);
      dst.mode[j] = select(m, src.mode[j], dst.mode[j]);
    }
  }

  Sys& sys_;
  Settings set_;
  T t_{}, t_end_{}, dir_{1.0}, t_prev_{}, h_last_{}, cos_l_{1.0}, sin_l_{};
  Y y_{}, y_prev_{};
  M active_{}, loaded_{}, hold_valid_{};
  T steps_{};
  Hold hold_{}, hold_last_{};
  T h_next_{}, rejected_{};  ///< the lane's next segment length (rad) and its rejected segments
  /// The segment's command line (second-order control under the error control): on while a
  /// step re-flies its accepted segment; direction d0 at L0, slope per radian of L.
  bool line_on_ = false;
  Vec3<T> line_d0_{}, line_slope_{};
  T line_l0_{};
  long fevals_ = 0;
  Outcome outcome_[W];
  HeldDense<T, N> dense_{};
  bool dense_ready_ = false;
};

template <class Inner, class Sys, class T>
struct EngineFor<HeldLongitude<Inner>, Sys, T> {
  using type = HeldEngine<Inner, Sys, T>;
};

}  // namespace lotus::ode
