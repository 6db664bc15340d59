#pragma once
// The Q-law (Petropoulos 2004, AIAA 2004-5089; "Refinements to the Q-law", AAS 05-162, 2005) in
// modified equinoctial elements with the semi-major axis in place of p, (a, f, g, h, k; L), as in
// Varga & Perez 2016 (AAS 15-590 / J. Astronaut. Sci.) and the open-source pyqlaw (Y. Shimane,
// "mee_with_a"). A guidance law in the sense of core/guidance/guidance.hpp, templated on the lane
// type. Equations, sources, parameters, limits and measured cost: core/guidance/README_qlaw.md.
//
//   Q = (1 + W_p P) sum_{oe = a,f,g,h,k} W_oe S_oe ((oe - oe_t) / oedot_xx)^2
//   S_a = (1 + (|a - a_t| / (m a_t))^n)^(1/r),  S_f..k = 1,   P = exp(k (1 - r_p / r_p,min)),
//   r_p = a (1 - e), e = sqrt(f^2 + g^2), p = a (1 - e^2), s^2 = 1 + h^2 + k^2,
//   adot_xx = 2 F a sqrt(a/mu) sqrt((1 + e)/(1 - e))          (exact: at periapsis, tangential)
//   fdot_xx = gdot_xx = 2 F sqrt(p/mu)                         (Varga & Perez eq. 15-16; approx.)
//   hdot_xx = F sqrt(p/mu) s^2 / (2 (sqrt(1 - g^2) + f))       (Varga & Perez eq. 17)
//   kdot_xx = F sqrt(p/mu) s^2 / (2 (sqrt(1 - f^2) + g))       (Varga & Perez eq. 18)
// (exact_hk_max: "+ f" -> "- |f|", "+ g" -> "- |g|", the true maxima of |hdot|, |kdot| over L.)
// Gauss's equations of (a, f, g, h, k) in the RIC frame (radial, in-track, cross-track), with
// w = 1 + f cos L + g sin L and H = sqrt(mu p) (Walker, Ireland & Owens 1985 for f..k; da/dt from
// the classical equation with e sin(theta) = f sin L - g cos L and p / r = w):
//   da/dt = 2 a^2 / H ((f sin L - g cos L) F_R + w F_I)
//   df/dt = sqrt(p/mu) (sin L F_R + ((w + 1) cos L + f) / w F_I - g (h sin L - k cos L) / w F_C)
//   dg/dt = sqrt(p/mu) (-cos L F_R + ((w + 1) sin L + g) / w F_I + f (h sin L - k cos L) / w F_C)
//   dh/dt = sqrt(p/mu) s^2 cos L / (2 w) F_C,   dk/dt = sqrt(p/mu) s^2 sin L / (2 w) F_C
// D = (D_R, D_I, D_C) = sum_oe dQ/doe doedot/dF, dQ/dt = F D . u, least at u = -D / |D|
// (alpha = atan2(-D_R, -D_I), beta = atan(-D_C / sqrt(D_R^2 + D_I^2)) in the convention of
// ric_direction_from_angles). dQ/doe is written out by the chain rule (qlaw_detail::assemble and
// QLaw::value below); nothing here differentiates numerically.
//
// Guards (never a NaN for a finite state): e = 0 (de/df = f/e, de/dg = g/e replaced by 0: Q
// depends on e = |(f, g)| through adot_xx and r_p, a cone with no gradient at its apex, so the
// direction jumps there unless a is at its target and W_p = 0 - measured in the tests),
// i = 0 (h = k = 0: nothing special in these elements), e >= 1 - 1e-9 (hyperbolic or
// near-parabolic states: f, g scaled back to e = 1 - 1e-9, a = p / (1 - e^2) with the true p);
// i = 180 deg is the prograde MEE singularity (h, k infinite; retrograde targets are out of scope
// of this variant). A state whose D is not finite (r = 0, r x v = 0) gets the direction (0, 1, 0)
// and a thrusting switch.
//
// Coasting: eta_abs = |D| / |D|_best, eta_rel = (|D| - |D|_worst) / (|D|_best - |D|_worst) with
// best and worst over coasting.samples longitudes L_j = 2 pi j / N fixed in the equinoctial frame
// (cos/sin tabulated at construction; D(L) only needs the Gauss rows, the gradient is computed
// once per command), coast_switch = min(eta_abs - thr_abs, eta_rel - thr_rel) over the enabled
// tests: continuous in the state. Flying it with events needs the hysteresis band of
// GuidedSystem::coast_band (sliding modes; README_qlaw.md).
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/guidance/guidance.hpp"
#include "core/guidance/qlaw_common.hpp"
#include "core/math/vec3.hpp"

namespace lotus {

/// Configuration of the equinoctial Q-law. Element order everywhere: (a, f, g, h, k).
struct QLawConfig {
  double mu_km3_s2 = egm96.mu_km3_s2;
  MeeA<double> target{42164.0, 0.0, 0.0, 0.0, 0.0, 0.0};           ///< L is not used
  std::array<double, 5> weights{1.0, 1.0, 1.0, 1.0, 1.0};          ///< W_a..W_k >= 0, 0 = free
  std::array<double, 5> tolerances{10.0, 1e-3, 1e-3, 1e-3, 1e-3};  ///< |a - a_t| [km], f..k
  QLawShaping shaping{};
  QLawCoasting coasting{};
  QLawConvergence convergence = QLawConvergence::max_ratio;
  bool exact_hk_max = false;  ///< false: Varga & Perez eq. 17-18 (as pyqlaw); true: true maxima
  /// The node is free: only the target's inclination, tan(i_t/2) = |(h_t, k_t)|, is aimed at, on
  /// the current node (the h, k target is the point of that circle at the state's RAAN; its
  /// distance is |tan(i/2) - tan(i_t/2)|), in Q and in the convergence test. For plane changes
  /// under J2, whose node drifts by degrees a day in LEO: a fixed (h_t, k_t) makes the law hold
  /// the epoch's node against the drift (issue 14's 6U raise).
  bool raan_free = false;
  bool operator==(const QLawConfig&) const = default;
};

/// The law's slow elements (a, f, g, h, k) and the position on the orbit (cos L, sin L).
template <class T>
struct QLawElements {
  T a_km, f, g, h, k, cos_l, sin_l;
};

class QLaw {
 public:
  static constexpr double kEMax = 1.0 - 1e-9;  ///< eccentricity used for e >= kEMax

  /// Default: GEO target (a = 42164 km, circular, equatorial), unit weights, no coasting.
  QLaw() : QLaw(QLawConfig{}) {}

  explicit QLaw(const QLawConfig& c) : cfg_(c) {
    static const char* const wname[5] = {"weights[a]", "weights[f]", "weights[g]", "weights[h]", "weights[k]"};
    static const char* const tname[5] = {"tolerances[a_km]", "tolerances[f]", "tolerances[g]", "tolerances[h]",
                                         "tolerances[k]"};
    const std::string where = "QLaw";
    qlaw_detail::validate_common(where, c.mu_km3_s2, c.weights, c.tolerances, wname, tname, c.shaping, c.coasting);
    require_positive(where, "target.a_km", c.target.a_km);
    require_finite(where, "target.f", c.target.f);
    require_finite(where, "target.g", c.target.g);
    require_finite(where, "target.h", c.target.h);
    require_finite(where, "target.k", c.target.k);
    const double e2 = c.target.f * c.target.f + c.target.g * c.target.g;
    if (!(e2 < 1.0))
      throw InputError(where, "target.f^2 + target.g^2", to_text(e2), "must be < 1 (the target must be an ellipse)");
    grid_ = qlaw_detail::SampleGrid(c.coasting.samples);
  }

  const QLawConfig& config() const { return cfg_; }
  double mu() const { return cfg_.mu_km3_s2; }

  // ---- the guidance-law interface ----------------------------------------------------------

  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>& s, const T& /*mass_kg*/, const T& /*accel_km_s2*/) const {
    return command_with(s, cfg_.weights, cfg_.coasting.eta_abs, cfg_.coasting.eta_rel, target_fghk());
  }
  /// The same with per-lane weights and thresholds (GuidedSystem::set_law_lane): bit for bit the
  /// command of a law configured with lane l's values, on every lane.
  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>& s, const T& /*mass_kg*/, const T& /*accel_km_s2*/,
                             const qlaw_detail::QLawLane<T>& lp) const {
    return command_with(s, lp.weights, lp.eta_abs, lp.eta_rel, lp.target_fghk);
  }

  /// The thrust direction of command() alone (bit for bit the same), without the effectivity
  /// sampling that only the coasting event needs: what the equations of motion evaluate at every
  /// stage.
  template <class T>
  Vec3<T> direction(const CartesianState<T>& s, const T& /*mass_kg*/, const T& /*accel_km_s2*/) const {
    return direction_with(s, cfg_.weights, target_fghk());
  }
  template <class T>
  Vec3<T> direction(const CartesianState<T>& s, const T& /*mass_kg*/, const T& /*accel_km_s2*/,
                    const qlaw_detail::QLawLane<T>& lp) const {
    return direction_with(s, lp.weights, lp.target_fghk);
  }

  // ---- per-lane parameters (the weights and coasting thresholds of many cases on one pack) ----

  /// This law's weights and thresholds on every lane.
  template <class T>
  qlaw_detail::QLawLane<T> lane_params() const {
    qlaw_detail::QLawLane<T> lp;
    for (int i = 0; i < 5; ++i) lp.weights[static_cast<std::size_t>(i)] = T(cfg_.weights[static_cast<std::size_t>(i)]);
    lp.eta_abs = T(cfg_.coasting.eta_abs);
    lp.eta_rel = T(cfg_.coasting.eta_rel);
    const std::array<double, 4> t = target_fghk();
    for (std::size_t i = 0; i < 4; ++i) lp.target_fghk[i] = T(t[i]);
    return lp;
  }
  /// Sets lane l of `lp` to the weights, thresholds and target f, g, h, k of `other`, which must
  /// differ from this law in those values only (InputError otherwise, naming the field): the other
  /// settings, the target a and which elements and tests are on are this law's for the whole pack.
  template <class T>
  void set_lane_params(qlaw_detail::QLawLane<T>& lp, int l, const QLaw& other) const {
    const QLawConfig& o = other.cfg_;
    qlaw_detail::check_lane_structure("QLaw lane", cfg_.weights, cfg_.coasting, o.weights, o.coasting);
    QLawConfig same = o;
    same.weights = cfg_.weights;
    same.coasting.eta_abs = cfg_.coasting.eta_abs;
    same.coasting.eta_rel = cfg_.coasting.eta_rel;
    same.target.L = cfg_.target.L;  // not used by the law
    same.target.f = cfg_.target.f;
    same.target.g = cfg_.target.g;
    same.target.h = cfg_.target.h;
    same.target.k = cfg_.target.k;
    if (!(same == cfg_))
      throw InputError("QLaw lane", "config", "differs",
                       "lanes of one pack may differ in weights, coasting thresholds and the target's f, g, h, k "
                       "only (target a, tolerances, shaping, mu and variant are the pack's)");
    for (int i = 0; i < 5; ++i)
      set_lane(lp.weights[static_cast<std::size_t>(i)], l, o.weights[static_cast<std::size_t>(i)]);
    set_lane(lp.eta_abs, l, o.coasting.eta_abs);
    set_lane(lp.eta_rel, l, o.coasting.eta_rel);
    const std::array<double, 4> t = other.target_fghk();
    for (std::size_t i = 0; i < 4; ++i) set_lane(lp.target_fghk[i], l, t[i]);
  }

  /// The h, k errors against the target (th, tk): plain differences, or with raan_free the
  /// radial ones, (h, k) (1 - tan(i_t/2) / tan(i/2)): the target circle's point on the state's
  /// node (at i = 0, where the node is undefined, the node at 0).
  template <class T, class G>
  std::array<T, 2> hk_error(const T& h, const T& k, const G& th, const G& tk) const {
    if (!cfg_.raan_free) return {h - th, k - tk};
    const T rho = lm::sqrt(h * h + k * k);
    const T rho_t = lm::sqrt(T(th) * T(th) + T(tk) * T(tk));
    const mask_t<T> has_node = rho > T(1e-14);
    const T scale = T(1.0) - rho_t / select(has_node, rho, T(1.0));
    return {select(has_node, h * scale, -rho_t), select(has_node, k * scale, T(0.0))};
  }

  template <class T>
  T convergence(const CartesianState<T>& s) const {
    const QLawElements<T> oe = elements(s);
    const MeeA<double>& t = cfg_.target;
    const std::array<T, 2> ehk = hk_error(oe.h, oe.k, t.h, t.k);
    const std::array<T, 5> err{oe.a_km - t.a_km, oe.f - t.f, oe.g - t.g, ehk[0], ehk[1]};
    const T v = qlaw_detail::convergence_value(err, cfg_.tolerances, cfg_.weights, cfg_.convergence);
    return select(is_finite(v), v, T(1.0));
  }

  // ---- building blocks (public for tests and diagnostics) ----------------------------------

  /// (a, f, g, h, k, cos L, sin L) straight from r and v, without trigonometry: orbit normal
  /// w = (r x v)/|r x v|, h = -w_y / (1 + w_z), k = w_x / (1 + w_z) (= tan(i/2) cos/sin raan),
  /// f, g = e_vec . (f_hat, g_hat), (cos L, sin L) = r . (f_hat, g_hat) / |r| with the frame of
  /// equinoctial_frame, p = |r x v|^2 / mu, a = p / (1 - e^2) (e clamped at kEMax). Agrees with
  /// cartesian_to_mee + mee_to_mee_a to rounding (tested).
  template <class T>
  QLawElements<T> elements(const CartesianState<T>& s) const {
    const double mu = cfg_.mu_km3_s2;
    const Vec3<T>& r = s.r_km;
    const Vec3<T>& v = s.v_km_s;
    const Vec3<T> hv = cross(r, v);
    const T h2 = norm2(hv);
    const T rn = norm(r);
    const Vec3<T> w = hv / lm::sqrt(h2);
    const Vec3<T> ev = cross(v, hv) * T(1.0 / mu) - r / rn;
    const T den = 1.0 + w.z;
    const T hh = -w.y / den, kk = w.x / den;
    const EquinoctialFrame<T> fr = equinoctial_frame(hh, kk);
    T f = dot(ev, fr.f), g = dot(ev, fr.g);
    const T e = lm::sqrt(f * f + g * g);
    const T shrink = select(e > kEMax, kEMax / e, T(1.0));
    f = f * shrink;
    g = g * shrink;
    const T p = h2 * (1.0 / mu);
    const T a = p / (1.0 - (f * f + g * g));
    const T inv_r = 1.0 / rn;
    return {a, f, g, hh, kk, dot(r, fr.f) * inv_r, dot(r, fr.g) * inv_r};
  }

  /// The same from MEE with a (cos L, sin L from L; e clamped as above).
  template <class T>
  static QLawElements<T> elements(const MeeA<T>& m) {
    const T e = lm::sqrt(m.f * m.f + m.g * m.g);
    const T shrink = select(e > kEMax, kEMax / e, T(1.0));
    return {m.a_km, m.f * shrink, m.g * shrink, m.h, m.k, lm::cos(m.L), lm::sin(m.L)};
  }

  /// Qn = Q F^2, its analytic gradient dQn/d(a, f, g, h, k) and the maximum rates per unit F.
  template <class T>
  qlaw_detail::QValue<T> value(const QLawElements<T>& oe) const {
    return value(oe, cfg_.weights, target_fghk());
  }
  /// The same with the weights w and the target's f, g, h, k tg (the configuration's or per lane).
  template <class T, class W, class G>
  qlaw_detail::QValue<T> value(const QLawElements<T>& oe, const std::array<W, 5>& w, const std::array<G, 4>& tg) const {
    using std::array;
    const double mu = cfg_.mu_km3_s2;
    const MeeA<double>& t = cfg_.target;
    const T &a = oe.a_km, &f = oe.f, &g = oe.g, &h = oe.h, &k = oe.k;
    const T e2 = f * f + g * g;
    const T e = lm::sqrt(e2);
    const T ome2 = 1.0 - e2;
    const T inv_ome2 = 1.0 / ome2;
    const T p = a * ome2;
    const T sq = lm::sqrt(p * (1.0 / mu));  // sqrt(p / mu)
    const T s2 = 1.0 + h * h + k * k;
    const T inv_a = 1.0 / a;
    // de/df = f/e, de/dg = g/e; 0 at e = 0 (the cone's apex: Q is not differentiable there).
    const mask_t<T> has_e = e > 0.0;
    const T inv_e = 1.0 / select(has_e, e, T(1.0));
    const T de_df = select(has_e, f * inv_e, T(0.0));
    const T de_dg = select(has_e, g * inv_e, T(0.0));

    array<T, 5> x;
    array<array<T, 5>, 5> dl;  // d ln x_i / d z
    // a: 2 a sqrt(a/mu) sqrt((1+e)/(1-e)); d ln/da = 3/(2a), d ln/de = 1/(1-e^2)
    x[0] = 2.0 * a * lm::sqrt(a * (1.0 / mu)) * lm::sqrt((1.0 + e) / (1.0 - e));
    dl[0] = {1.5 * inv_a, inv_ome2 * de_df, inv_ome2 * de_dg, T(0.0), T(0.0)};
    // f, g: 2 sqrt(p/mu); d ln/da = 1/(2a), d ln/df = -f/(1-e^2), d ln/dg = -g/(1-e^2)
    const T dsq_f = -f * inv_ome2, dsq_g = -g * inv_ome2;  // d ln sqrt(p) / df, dg
    x[1] = 2.0 * sq;
    x[2] = x[1];
    dl[1] = {0.5 * inv_a, dsq_f, dsq_g, T(0.0), T(0.0)};
    dl[2] = dl[1];
    // h: sqrt(p/mu) s^2 / (2 den_h), den_h = sqrt(1 - g^2) + f   (exact: sqrt(1 - g^2) - |f|)
    // k: sqrt(p/mu) s^2 / (2 den_k), den_k = sqrt(1 - f^2) + g   (exact: sqrt(1 - f^2) - |g|)
    const T rg = lm::sqrt(1.0 - g * g), rf = lm::sqrt(1.0 - f * f);
    T den_h, dden_h_df, den_k, dden_k_dg;
    if (cfg_.exact_hk_max) {
      den_h = rg - lm::abs(f);
      dden_h_df = -qlaw_detail::sgn(f);
      den_k = rf - lm::abs(g);
      dden_k_dg = -qlaw_detail::sgn(g);
    } else {
      den_h = rg + f;
      dden_h_df = T(1.0);
      den_k = rf + g;
      dden_k_dg = T(1.0);
    }
    const T dden_h_dg = -g / rg, dden_k_df = -f / rf;
    const T inv_dh = 1.0 / den_h, inv_dk = 1.0 / den_k;
    const T hs = 0.5 * sq * s2;
    x[3] = hs * inv_dh;
    x[4] = hs * inv_dk;
    const T dls_h = 2.0 * h / s2, dls_k = 2.0 * k / s2;
    dl[3] = {0.5 * inv_a, dsq_f - dden_h_df * inv_dh, dsq_g - dden_h_dg * inv_dh, dls_h, dls_k};
    dl[4] = {0.5 * inv_a, dsq_f - dden_k_df * inv_dk, dsq_g - dden_k_dg * inv_dk, dls_h, dls_k};

    // raan_free: the radial h, k errors, with the target frozen on the current node for the
    // gradient (d/dh of (rho - rho_t)^2 = 2 (rho - rho_t) h / rho = 2 delta_h: exact where the
    // h and k scales x agree, i.e. to O(e))
    const array<T, 2> ehk = hk_error(h, k, tg[2], tg[3]);
    const array<T, 5> delta{a - t.a_km, f - tg[0], g - tg[1], ehk[0], ehk[1]};
    const array<T, 5> ddelta{T(1.0), T(1.0), T(1.0), T(1.0), T(1.0)};
    const qlaw_detail::ScaleA<T> sa = qlaw_detail::scale_a(a, t.a_km, cfg_.shaping);
    // r_p = a (1 - e): dr_p/da = 1 - e, dr_p/df = -a f/e, dr_p/dg = -a g/e
    const qlaw_detail::Penalty<T> pen = qlaw_detail::penalty(a * (1.0 - e), cfg_.shaping);
    const array<T, 5> dpen{pen.dfactor_drp * (1.0 - e), pen.dfactor_drp * (-a * de_df), pen.dfactor_drp * (-a * de_dg),
                           T(0.0), T(0.0)};
    return qlaw_detail::assemble(delta, ddelta, x, dl, cfg_.weights, w, sa, pen.factor, dpen);
  }

  /// Q itself [s^2 for km, s units] at thrust acceleration accel_km_s2 > 0.
  template <class T>
  T q(const QLawElements<T>& oe, const T& accel_km_s2) const {
    return value(oe).q / (accel_km_s2 * accel_km_s2);
  }

  /// D = (D_R, D_I, D_C) = sum_oe dQn/doe (Gauss row of oe) at the current longitude, so that a
  /// thrust acceleration F u (u unit, RIC) gives dQn/dt = F (D . u) (and dQ/dt = (D . u) / F at
  /// fixed F). Not normalised (command() scales it before normalising).
  template <class T>
  Vec3<T> d_vector(const QLawElements<T>& oe) const {
    return d_at(parts(oe, value(oe), cfg_.weights, false), oe.cos_l, oe.sin_l);
  }

  /// Effectivities at the state over the configured longitude grid (coasting.samples points).
  template <class T>
  qlaw_detail::Effectivity<T> effectivity(const QLawElements<T>& oe) const {
    const Parts<T> c = parts(oe, value(oe), cfg_.weights);
    return effectivity(c, d_at(c, oe.cos_l, oe.sin_l));
  }

 private:
  /// The configuration's target f, g, h, k.
  std::array<double, 4> target_fghk() const { return {cfg_.target.f, cfg_.target.g, cfg_.target.h, cfg_.target.k}; }

  template <class T, class W, class U, class G>
  GuidanceCommand<T> command_with(const CartesianState<T>& s, const std::array<W, 5>& w, const U& thr_abs,
                                  const U& thr_rel, const std::array<G, 4>& tg) const {
    const QLawElements<T> oe = elements(s);
    const qlaw_detail::QValue<T> qv = value(oe, w, tg);
    const Parts<T> c = parts(oe, qv, w);
    const Vec3<T> d = d_at(c, oe.cos_l, oe.sin_l);
    GuidanceCommand<T> out;
    mask_t<T> ok;
    out.dir_ric = qlaw_detail::descent_direction(d, ok);
    if (cfg_.coasting.enabled()) {
      const qlaw_detail::Effectivity<T> e = effectivity(c, d);
      const T cs = qlaw_detail::coast_switch(e, cfg_.coasting, thr_abs, thr_rel);
      out.coast_switch = select(is_finite(cs), cs, T(1.0));
    }
    return out;
  }
  template <class T, class W, class G>
  Vec3<T> direction_with(const CartesianState<T>& s, const std::array<W, 5>& w, const std::array<G, 4>& tg) const {
    const QLawElements<T> oe = elements(s);
    const Parts<T> c = parts(oe, value(oe, w, tg), w);
    mask_t<T> ok;
    return qlaw_detail::descent_direction(d_at(c, oe.cos_l, oe.sin_l), ok);
  }

  /// Per-state constants of D(L): the gradient folded into the Gauss coefficients.
  template <class T>
  struct Parts {
    T ga, gf, gg, gh, gk, f, g, h, k;
    T plane;  ///< 1, or 0 where the plane is free (W_h = W_k = 0): no cross-track thrust (d_at)
  };

  /// w: the weights in effect (the configuration's or the lane's), for the plane-free test.
  template <class T, class W>
  Parts<T> parts(const QLawElements<T>& oe, const qlaw_detail::QValue<T>& qv, const std::array<W, 5>& w,
                 bool normalise = true) const {
    const double mu = cfg_.mu_km3_s2;
    const T p = oe.a_km * (1.0 - (oe.f * oe.f + oe.g * oe.g));
    const T sq = lm::sqrt(p * (1.0 / mu));
    const T big_h = lm::sqrt(p * mu);
    const T s2 = 1.0 + oe.h * oe.h + oe.k * oe.k;
    // Scale by 1 / sum |dQ/doe_i| oedot_xx,i (an upper bound of |D| up to the f, g approximation),
    // so that |D|^2 of every sample stays O(1): the direction and the effectivities are ratios.
    T scale = T(0.0);
    for (int i = 0; i < 5; ++i) scale = scale + lm::abs(qv.grad[i]) * qv.xx[i];
    scale = normalise ? 1.0 / select(scale > 0.0, scale, T(1.0)) : T(1.0);
    const T gs = scale * sq;
    return {qv.grad[0] * scale * (2.0 * oe.a_km * oe.a_km / big_h),
            qv.grad[1] * gs,
            qv.grad[2] * gs,
            qv.grad[3] * gs * (0.5 * s2),
            qv.grad[4] * gs * (0.5 * s2),
            oe.f,
            oe.g,
            oe.h,
            oe.k,
            select((T(w[3]) == T(0.0)) && (T(w[4]) == T(0.0)), T(0.0), T(1.0))};
  }

  /// D at longitude (cos L, sin L) = sum_oe (dQ/doe) (row oe of Gauss's matrix).
  /// Plane free (W_h = W_k = 0, c.plane = 0): D_C = 0. Besides the h, k rows, D_C has the
  /// cross-track terms of the f and g rows, (gg f - gf g)(h sin L - k cos L) / w: cross-track
  /// thrust tilts the plane and with it the equinoctial frame in which f and g are measured, so
  /// the law would steer the eccentricity vector's components by turning the plane, with nothing
  /// to hold the plane back; the term grows with tan(i/2) and runs away with an eccentric target
  /// (tests/core/test_qlaw.cpp QLawPlaneFree: i from 0.57 to 8.4 deg under J2 before this). A
  /// weight of 0 means "not driven": with no cross-track thrust, dh/dt = dk/dt = 0 in the Gauss
  /// equations (two-body: the plane is fixed exactly).
  template <class T, class U>
  static Vec3<T> d_at(const Parts<T>& c, const U& cl, const U& sl) {
    const T w = 1.0 + c.f * cl + c.g * sl;
    const T iw = 1.0 / w;
    const T dr = c.ga * (c.f * sl - c.g * cl) + c.gf * sl - c.gg * cl;
    const T di = c.ga * w + (c.gf * ((w + 1.0) * cl + c.f) + c.gg * ((w + 1.0) * sl + c.g)) * iw;
    const T dc = c.plane * ((c.gg * c.f - c.gf * c.g) * (c.h * sl - c.k * cl) + c.gh * cl + c.gk * sl) * iw;
    return {dr, di, dc};
  }

  template <class T>
  qlaw_detail::Effectivity<T> effectivity(const Parts<T>& c, const Vec3<T>& d_here) const {
    T best2 = T(0.0), worst2 = T(std::numeric_limits<double>::infinity());
    const int n = grid_.size();
    for (int j = 0; j < n; ++j) {
      const Vec3<T> dj = d_at(c, grid_.c[static_cast<std::size_t>(j)], grid_.s[static_cast<std::size_t>(j)]);
      const T n2 = norm2(dj);
      best2 = lm::max(best2, n2);
      worst2 = lm::min(worst2, n2);
    }
    return qlaw_detail::effectivity(lm::sqrt(norm2(d_here)), lm::sqrt(best2), lm::sqrt(worst2));
  }

  QLawConfig cfg_;
  qlaw_detail::SampleGrid grid_;
};

}  // namespace lotus
