#pragma once
// Petropoulos's original Q-law in classical elements (a, e, i, raan, argp; true anomaly theta)
// with the classical Gauss equations (Petropoulos 2004, AIAA 2004-5089, eq. 1-11; 2005, AAS
// 05-162). The option beside the equinoctial law of core/guidance/qlaw.hpp; same interface, same
// shaping, coasting and convergence rules. Equations and sources: core/guidance/README_qlaw.md.
//
//   Q = (1 + W_p P) sum W_oe S_oe (d_oe / oedot_xx)^2, d = a - a_t, e - e_t, i - i_t,
//       |raan - raan_t|, |argp - argp_t| (the angle differences wrapped to [0, pi], as acos(cos)),
//   adot_xx  = 2 F a sqrt(a/mu) sqrt((1 + e)/(1 - e)),   edot_xx = 2 F p / H,
//   idot_xx  = F p / (H (sqrt(1 - e^2 sin^2 argp) - e |cos argp|)),
//   raandot_xx = F p / (H sin i (sqrt(1 - e^2 cos^2 argp) - e |sin argp|)),
//   argpdot_xx = (argpdot_xi + b argpdot_xo) / (1 + b), argpdot_xo = raandot_xx |cos i|,
//   argpdot_xi = F / (e H) sqrt(p^2 cos^2 th + (p + r)^2 sin^2 th) at th = th_xx, r = p / (1 + e cos th),
//   cos th_xx = cbrt(A + R) - cbrt(R - A) - 1/e, A = (1 - e^2)/(2 e^3), R = sqrt(A^2 + 1/27)
//   (the real root of Petropoulos's cubic), H = sqrt(mu p).
// Gauss (RIC: radial, in-track, cross-track; u = argp + theta):
//   da/dt    = 2 a^2 / H (e sin th F_R + p / r F_I)
//   de/dt    = (p sin th F_R + ((p + r) cos th + r e) F_I) / H
//   di/dt    = r cos u / H F_C,  draan/dt = r sin u / (H sin i) F_C
//   dargp/dt = (-p cos th F_R + (p + r) sin th F_I) / (e H) - r sin u cos i / (H sin i) F_C
//
// The singularities and how they are handled (never a NaN for a finite state):
//  * e = 0: argp is undefined and argpdot_xx and dargp/dt carry 1/e (the raw formulas give NaN and
//    infinity, see max_rates_raw and the test). Here e is floored at e_floor (default 1e-4) in those
//    two places only, so the argp term fades (its contribution to D is O(e_floor)) instead of
//    blowing up. The direction still jumps at e = 0 when e is targeted (e_t > 0): (e - e_t)^2 is
//    a cone in the eccentricity vector and de/dt uses the convention's periapsis (argp = 0, the
//    node line); measured 0.76 rad between e = 0 and e = 1e-8 in the test. Near-circular
//    targets should use the equinoctial law (qlaw.hpp), whose (f, g) terms are smooth there.
//  * i = 0 or 180 deg: raan undefined, 1/sin i in raandot_xx, draan/dt and dargp/dt: sin i floored
//    at sin_i_floor (default 1e-4) there.
//  * e >= 1 - 1e-9: e clamped, a = p / (1 - e^2) with the true p.
//  * r = 0 or r x v = 0 (non-finite D): direction (0, 1, 0), thrusting switch.
// The gradient dQ/d(a, e, i, raan, argp) is written out by the chain rule below (no numerical
// differentiation); it is exact where the floors are not active and the |.| in the rates and the
// angle differences are differentiable (cos argp, sin argp, sin(raan - raan_t) != 0, ...).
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

/// Configuration of the classical Q-law. Element order: (a, e, i, raan, argp).
struct QLawKeplerianConfig {
  double mu_km3_s2 = egm96.mu_km3_s2;
  Keplerian<double> target{42164.0, 0.0, 0.0, 0.0, 0.0, 0.0};      ///< ta is not used
  std::array<double, 5> weights{1.0, 1.0, 0.0, 0.0, 0.0};          ///< W_a, W_e, W_i, W_raan, W_argp
  std::array<double, 5> tolerances{10.0, 1e-3, 1e-3, 1e-3, 1e-3};  ///< [km], -, [rad] x 3
  QLawShaping shaping{};
  QLawCoasting coasting{};
  QLawConvergence convergence = QLawConvergence::max_ratio;
  double e_floor = 1e-4;      ///< e used in argpdot_xx and dargp/dt below this, in (0, 0.1]
  double sin_i_floor = 1e-4;  ///< sin i used in the 1/sin i terms below this, in (0, 0.1]
};

/// The classical law's elements with the sines and cosines it needs.
template <class T>
struct QLawKepElements {
  T a_km, e, i, raan, argp;
  T cos_i, sin_i, cos_w, sin_w, cos_ta, sin_ta;
};

class QLawKeplerian {
 public:
  static constexpr double kEMax = 1.0 - 1e-9;

  QLawKeplerian() : QLawKeplerian(QLawKeplerianConfig{}) {}

  explicit QLawKeplerian(const QLawKeplerianConfig& c) : cfg_(c) {
    static const char* const wname[5] = {"weights[a]", "weights[e]", "weights[i]", "weights[raan]", "weights[argp]"};
    static const char* const tname[5] = {"tolerances[a_km]", "tolerances[e]", "tolerances[i]", "tolerances[raan]",
                                         "tolerances[argp]"};
    const std::string where = "QLawKeplerian";
    qlaw_detail::validate_common(where, c.mu_km3_s2, c.weights, c.tolerances, wname, tname, c.shaping, c.coasting);
    require_positive(where, "target.a_km", c.target.a_km);
    require_in_range(where, "target.e", c.target.e, 0.0, kEMax, "must lie in [0, 1) (an ellipse)");
    require_in_range(where, "target.i", c.target.i, 0.0, pi, "must lie in [0, pi] rad");
    require_finite(where, "target.raan", c.target.raan);
    require_finite(where, "target.argp", c.target.argp);
    require_in_range(where, "e_floor", c.e_floor, 1e-12, 0.1, "must lie in [1e-12, 0.1]");
    require_in_range(where, "sin_i_floor", c.sin_i_floor, 1e-12, 0.1, "must lie in [1e-12, 0.1]");
    grid_ = qlaw_detail::SampleGrid(c.coasting.samples);
  }

  const QLawKeplerianConfig& config() const { return cfg_; }
  double mu() const { return cfg_.mu_km3_s2; }

  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>& s, const T& /*mass_kg*/, const T& /*accel_km_s2*/) const {
    const QLawKepElements<T> oe = elements(s);
    const Parts<T> c = parts(oe, value(oe));
    const Vec3<T> d = d_at(c, oe.cos_ta, oe.sin_ta);
    GuidanceCommand<T> out;
    mask_t<T> ok;
    out.dir_ric = qlaw_detail::descent_direction(d, ok);
    if (cfg_.coasting.enabled()) {
      const T cs = qlaw_detail::coast_switch(effectivity(c, d), cfg_.coasting);
      out.coast_switch = select(is_finite(cs), cs, T(1.0));
    }
    return out;
  }

  template <class T>
  T convergence(const CartesianState<T>& s) const {
    using elements_detail::wrap_pi;
    const QLawKepElements<T> oe = elements(s);
    const Keplerian<double>& t = cfg_.target;
    const std::array<T, 5> err{oe.a_km - t.a_km, oe.e - t.e, oe.i - t.i, wrap_pi(oe.raan - t.raan),
                               wrap_pi(oe.argp - t.argp)};
    const T v = qlaw_detail::convergence_value(err, cfg_.tolerances, cfg_.weights, cfg_.convergence);
    return select(is_finite(v), v, T(1.0));
  }

  // ---- building blocks (public for tests and diagnostics) ----------------------------------

  /// Elements of the state (cartesian_to_keplerian's conventions at e = 0 and i = 0), e clamped
  /// at kEMax with a = p / (1 - e^2) from the true p = |r x v|^2 / mu.
  template <class T>
  QLawKepElements<T> elements(const CartesianState<T>& s) const {
    Keplerian<T> k = cartesian_to_keplerian(s, cfg_.mu_km3_s2);
    const T p = semi_latus_rectum_km(s, cfg_.mu_km3_s2);
    k.e = lm::min(k.e, T(kEMax));
    k.a_km = p / (1.0 - k.e * k.e);
    return elements(k);
  }

  template <class T>
  static QLawKepElements<T> elements(const Keplerian<T>& k) {
    const T e = lm::min(k.e, T(kEMax));
    return {k.a_km,
            e,
            k.i,
            k.raan,
            k.argp,
            lm::cos(k.i),
            lm::sin(k.i),
            lm::cos(k.argp),
            lm::sin(k.argp),
            lm::cos(k.ta),
            lm::sin(k.ta)};
  }

  /// Maximum rates per unit F of (a, e, i, raan, argp) WITHOUT the floors (Petropoulos's formulas
  /// as they stand): at e = 0 the argp rate is NaN (0 * inf in the cubic), at sin i = 0 the raan
  /// rate is infinite. For tests and for documenting the singularities.
  template <class T>
  std::array<T, 5> max_rates_raw(const QLawKepElements<T>& oe) const {
    const Rates<T> r = rates(oe, oe.e, oe.sin_i);
    return r.x;
  }

  /// Qn = Q F^2, its gradient dQn/d(a, e, i, raan, argp) and the maximum rates per unit F.
  template <class T>
  qlaw_detail::QValue<T> value(const QLawKepElements<T>& oe) const {
    using elements_detail::wrap_pi;
    const Keplerian<double>& t = cfg_.target;
    const T eq = lm::max(oe.e, T(cfg_.e_floor));
    const T si = lm::max(oe.sin_i, T(cfg_.sin_i_floor));
    const Rates<T> r = rates(oe, eq, si);
    const T dra = wrap_pi(oe.raan - t.raan), dw = wrap_pi(oe.argp - t.argp);
    const std::array<T, 5> delta{oe.a_km - t.a_km, oe.e - t.e, oe.i - t.i, lm::abs(dra), lm::abs(dw)};
    const std::array<T, 5> ddelta{T(1.0), T(1.0), T(1.0), qlaw_detail::sgn(dra), qlaw_detail::sgn(dw)};
    const qlaw_detail::ScaleA<T> sa = qlaw_detail::scale_a(oe.a_km, t.a_km, cfg_.shaping);
    const qlaw_detail::Penalty<T> pen = qlaw_detail::penalty(oe.a_km * (1.0 - oe.e), cfg_.shaping);
    const std::array<T, 5> dpen{pen.dfactor_drp * (1.0 - oe.e), pen.dfactor_drp * (-oe.a_km), T(0.0), T(0.0), T(0.0)};
    return qlaw_detail::assemble(delta, ddelta, r.x, r.dl, cfg_.weights, cfg_.weights, sa, pen.factor, dpen);
  }

  template <class T>
  T q(const QLawKepElements<T>& oe, const T& accel_km_s2) const {
    return value(oe).q / (accel_km_s2 * accel_km_s2);
  }

  /// D = (D_R, D_I, D_C) at the current true anomaly: dQn/dt = F (D . u) for a thrust F u.
  /// Not normalised.
  template <class T>
  Vec3<T> d_vector(const QLawKepElements<T>& oe) const {
    return d_at(parts(oe, value(oe), false), oe.cos_ta, oe.sin_ta);
  }

  template <class T>
  qlaw_detail::Effectivity<T> effectivity(const QLawKepElements<T>& oe) const {
    const Parts<T> c = parts(oe, value(oe));
    return effectivity(c, d_at(c, oe.cos_ta, oe.sin_ta));
  }

 private:
  template <class T>
  struct Rates {
    std::array<T, 5> x;
    std::array<std::array<T, 5>, 5> dl;  // d ln x_i / d (a, e, i, raan, argp)
  };

  /// The maximum rates with e replaced by eq in the argp rate and sin i by si in the 1/sin i
  /// factors (eq = e, si = sin i: the raw formulas).
  template <class T>
  Rates<T> rates(const QLawKepElements<T>& oe, const T& eq, const T& si) const {
    using qlaw_detail::sgn;
    const double mu = cfg_.mu_km3_s2;
    const double b = cfg_.shaping.b;
    const T &a = oe.a_km, &e = oe.e, &cw = oe.cos_w, &sw = oe.sin_w, &ci = oe.cos_i;
    const T ome2 = 1.0 - e * e;
    const T inv_ome2 = 1.0 / ome2;
    const T sq = lm::sqrt(a * ome2 * (1.0 / mu));  // sqrt(p / mu) = p / H
    const T inv_a = 1.0 / a;
    const T dsq_e = -e * inv_ome2;  // d ln sqrt(p) / de
    const T z = T(0.0);
    Rates<T> r;
    // a
    r.x[0] = 2.0 * a * lm::sqrt(a * (1.0 / mu)) * lm::sqrt((1.0 + e) / (1.0 - e));
    r.dl[0] = {1.5 * inv_a, inv_ome2, z, z, z};
    // e: 2 p / H
    r.x[1] = 2.0 * sq;
    r.dl[1] = {0.5 * inv_a, dsq_e, z, z, z};
    // i: (p/H) / (sqrt(1 - e^2 sin^2 w) - e |cos w|)
    const T ri = lm::sqrt(1.0 - e * e * sw * sw);
    const T den_i = ri - e * lm::abs(cw);
    const T dden_i_de = -e * sw * sw / ri - lm::abs(cw);
    const T dden_i_dw = -e * e * sw * cw / ri + e * sgn(cw) * sw;
    r.x[2] = sq / den_i;
    r.dl[2] = {0.5 * inv_a, dsq_e - dden_i_de / den_i, z, z, -dden_i_dw / den_i};
    // raan: (p/H) / (sin i (sqrt(1 - e^2 cos^2 w) - e |sin w|))
    const T ro = lm::sqrt(1.0 - e * e * cw * cw);
    const T den_o = ro - e * lm::abs(sw);
    const T dden_o_de = -e * cw * cw / ro - lm::abs(sw);
    const T dden_o_dw = e * e * cw * sw / ro - e * sgn(sw) * cw;
    // d ln sin i / di = cot i where the floor is inactive, 0 where it holds sin i constant
    const T dlsi = select(oe.sin_i >= T(cfg_.sin_i_floor), ci / si, T(0.0));
    r.x[3] = sq / (si * den_o);
    r.dl[3] = {0.5 * inv_a, dsq_e - dden_o_de / den_o, -dlsi, z, -dden_o_dw / den_o};
    // argp: in-plane part (sqrt(p/mu) / eq) Phi(eq), Phi^2 = c^2 + gam^2 (1 - c^2),
    // gam = 1 + 1 / (1 + eq c), c = cos th_xx (cubic); out-of-plane part raandot_xx |cos i|.
    const T inv_e = 1.0 / eq;
    const T aa = (1.0 - eq * eq) * 0.5 * inv_e * inv_e * inv_e;
    const T rr = lm::sqrt(aa * aa + 1.0 / 27.0);
    const T xp = aa + rr, xm = (1.0 / 27.0) / xp;  // xm = R - A without cancellation
    const T cp = lm::cbrt(xp), cm = lm::cbrt(xm);
    const T c = cp - cm - inv_e;
    const T daa = (eq * eq - 3.0) * 0.5 * inv_e * inv_e * inv_e * inv_e;
    const T dc = daa * (cp + cm) / (3.0 * rr) + inv_e * inv_e;
    const T beta = 1.0 + eq * c;
    const T gam = 1.0 + 1.0 / beta;
    const T dbeta = c + eq * dc;
    const T dgam = -dbeta / (beta * beta);
    const T phi2 = c * c + gam * gam * (1.0 - c * c);
    const T phi = lm::sqrt(phi2);
    const T dphi = (2.0 * c * dc + 2.0 * gam * dgam * (1.0 - c * c) - 2.0 * gam * gam * c * dc) / (2.0 * phi);
    const T xwi = sq * inv_e * phi;
    // d x_wi / de: through p always; through eq only where the floor is inactive.
    const T dxwi_de = xwi * dsq_e + select(e >= eq, sq * (dphi * inv_e - phi * inv_e * inv_e), T(0.0));
    const T aci = lm::abs(ci);
    const T xwo = r.x[3] * aci;
    std::array<T, 5> dxwo;
    for (int k = 0; k < 5; ++k) dxwo[k] = xwo * r.dl[3][k];
    dxwo[2] = dxwo[2] + r.x[3] * (-sgn(ci) * oe.sin_i);
    r.x[4] = (xwi + b * xwo) * (1.0 / (1.0 + b));
    const T inv_xw = 1.0 / ((1.0 + b) * r.x[4]);
    r.dl[4] = {(0.5 * inv_a * xwi + b * dxwo[0]) * inv_xw, (dxwi_de + b * dxwo[1]) * inv_xw, b * dxwo[2] * inv_xw, z,
               b * dxwo[4] * inv_xw};
    return r;
  }

  template <class T>
  struct Parts {
    T ca, ge, gw, gi, go, p, e, cw, sw, ci;  // gradient folded into Gauss's coefficients
    double plane;  ///< 1, or 0 where the plane is free (W_i = W_raan = 0): no cross-track thrust
  };

  template <class T>
  Parts<T> parts(const QLawKepElements<T>& oe, const qlaw_detail::QValue<T>& qv, bool normalise = true) const {
    const double mu = cfg_.mu_km3_s2;
    const T p = oe.a_km * (1.0 - oe.e * oe.e);
    const T inv_h = 1.0 / lm::sqrt(mu * p);
    const T eg = lm::max(oe.e, T(cfg_.e_floor));
    const T si = lm::max(oe.sin_i, T(cfg_.sin_i_floor));
    T scale = T(0.0);
    for (int i = 0; i < 5; ++i) scale = scale + lm::abs(qv.grad[i]) * qv.xx[i];
    scale = normalise ? 1.0 / select(scale > 0.0, scale, T(1.0)) : T(1.0);
    const T gsh = scale * inv_h;
    return {qv.grad[0] * gsh * (2.0 * oe.a_km * oe.a_km),
            qv.grad[1] * gsh,
            qv.grad[4] * gsh / eg,
            qv.grad[2] * gsh,
            (qv.grad[3] - qv.grad[4] * oe.cos_i) * gsh / si,
            p,
            oe.e,
            oe.cos_w,
            oe.sin_w,
            oe.cos_i,
            cfg_.weights[2] == 0.0 && cfg_.weights[3] == 0.0 ? 0.0 : 1.0};
  }

  /// D at true anomaly (cos th, sin th). Plane free (W_i = W_raan = 0): D_C = 0, as in the
  /// equinoctial law (qlaw.hpp d_at): the argp row's cross-track term (the node line turns with
  /// the plane) would otherwise steer argp by tilting the plane, which nothing holds back.
  template <class T, class U>
  static Vec3<T> d_at(const Parts<T>& c, const U& ct, const U& st) {
    const T w = 1.0 + c.e * ct;  // p / r
    const T r = c.p / w;
    const T cu = ct * c.cw - st * c.sw, su = st * c.cw + ct * c.sw;
    const T dr = c.ca * c.e * st + c.ge * c.p * st - c.gw * c.p * ct;
    const T di = c.ca * w + c.ge * ((c.p + r) * ct + r * c.e) + c.gw * (c.p + r) * st;
    const T dc = c.plane * r * (c.gi * cu + c.go * su);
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

  QLawKeplerianConfig cfg_;
  qlaw_detail::SampleGrid grid_;
};

}  // namespace lotus
