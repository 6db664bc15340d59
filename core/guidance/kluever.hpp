#pragma once
// Kluever's blended steering law: the thrust direction is a weighted sum of the directions that
// maximise the instantaneous rates of the targeted classical elements (semi-major axis,
// eccentricity, inclination), each signed towards its target, with constant user weights; thrust
// always on. It implements core/guidance/guidance.hpp.
//
// Source: C. A. Kluever, "Simple guidance scheme for low-thrust orbit transfers", Journal of
// Guidance, Control, and Dynamics 21(6), 1998, pp. 1015-1017 (the blended control law; users of
// nyx know it as `Kluever`). The paper itself could not be consulted here; the law is written
// from its description as a blend of the locally optimal steering of each element:
//   u = sum_j c_j u_j* / |sum_j c_j u_j*|,   c_j = w_j sgn(COE_t,j - COE_j)   (j = a, e, i)
// with u_j* the unit direction of the largest dCOE_j/dt of the Gauss variational equations
// (Vallado, Fundamentals of Astrodynamics and Applications, 4th ed., eq. 9-24):
//   a: along the velocity, (e sin nu, 1 + e cos nu, 0) / sqrt(1 + 2 e cos nu + e^2)
//   e: (sin nu, cos nu + cos E, 0) / |.|
//   i: (0, 0, sgn(cos u)),  u = argp + nu
// These are the DAG's per-element directions (core/guidance/dag.hpp, dag_element_laws, tested
// against brute force there): one copy of the geometry and of the per-element laws, reused here.
//
// What differs from the DAG: the blend coefficients are the fixed weights with the error's sign
// (Kluever), not the adaptive ratios (COE_t - COE) / (COE_t - COE_i) (Ruggiero et al.), and there
// is no efficiency threshold (the thrust is never switched off by the law).
//
// A choice of this implementation (continuity): the published law drops an element's term once
// it is within tolerance, a switch that would make the direction jump (a discontinuous right-hand
// side, absorbed by the integrator only through step rejections) and sgn(err) is undefined at
// err = 0. Here each term is multiplied by an activity s_j = smoothstep((|err_j| / tol_j - 1) /
// hold_band), 0 inside the tolerance and 1 beyond (1 + hold_band) tolerances, as the DAG does;
// sgn(err) then only changes where s_j = 0, so the direction is continuous wherever the sum does
// not vanish. Where it vanishes (every element within tolerance, i.e. converged) the direction
// falls back to (0, 1, 0).
//
// Batch first: templated on the lane type T; every branch on T is a mask; the `if`s are on the
// configuration (which elements are targeted). Per lane (GuidedSystem::set_law_lane): the three
// weights; the targets, tolerances and hold_band are the pack's (a lane flies as its law alone:
// the same arithmetic with the lane's weight in place of the scalar one).
#include <array>
#include <string>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/guidance.hpp"

namespace lotus {

/// One targeted element of the Kluever law. Units: a in km; e dimensionless; i in rad.
struct KlueverTarget {
  bool on = false;      ///< targeted?
  double value = 0.0;   ///< target value
  double tol = 0.0;     ///< convergence tolerance, > 0
  double weight = 1.0;  ///< blend weight w_j > 0
  bool operator==(const KlueverTarget&) const = default;
};

inline KlueverTarget kluever_target(double value, double tol, double weight = 1.0) {
  return {true, value, tol, weight};
}

struct KlueverParams {
  double mu_km3_s2 = egm96.mu_km3_s2;
  KlueverTarget a_km{}, e{}, i_rad{};
  /// Width, in tolerances, of the band over which an element's term ramps from 0 (inside its
  /// tolerance) to its full weight (at (1 + hold_band) tolerances). > 0.
  double hold_band = 1.0;
  bool operator==(const KlueverParams&) const = default;
};

namespace kluever {
inline constexpr int N = 3;  ///< a, e, i
/// dag:: element indices of the three elements (the per-element laws are the DAG's).
inline constexpr int element[N] = {dag::A, dag::E, dag::I};
inline constexpr const char* names[N] = {"a_km", "e", "i_rad"};
}  // namespace kluever

class Kluever {
 public:
  /// No targets: converged at once (convergence() = -1).
  Kluever() = default;

  explicit Kluever(const KlueverParams& p) : p_(p) {
    const std::string where = "Kluever";
    require_positive(where, "mu_km3_s2", p.mu_km3_s2);
    require_positive(where, "hold_band", p.hold_band);
    const KlueverTarget* t[kluever::N] = {&p.a_km, &p.e, &p.i_rad};
    for (int j = 0; j < kluever::N; ++j) {
      if (!t[j]->on) continue;
      const std::string f = kluever::names[j];
      require_finite(where, f + ".value", t[j]->value);
      require_positive(where, f + ".tol", t[j]->tol);
      require_positive(where, f + ".weight", t[j]->weight);
      on_[j] = true;
      mask_ |= 1u << kluever::element[j];
      target_[j] = t[j]->value;
      inv_tol_[j] = 1.0 / t[j]->tol;
      weight_[j] = t[j]->weight;
    }
    if (p.a_km.on) require_positive(where, "a_km.value", p.a_km.value);
    if (p.e.on) require_in_range(where, "e.value", p.e.value, 0.0, 1.0 - 1e-6, "must lie in [0, 1)");
    if (p.i_rad.on) require_in_range(where, "i_rad.value", p.i_rad.value, 0.0, pi, "must lie in [0, pi] rad");
    if (mask_ == 0u) throw InputError(where, "targets", "none", "at least one of a_km, e, i_rad must be on");
  }

  double mu() const { return p_.mu_km3_s2; }
  const KlueverParams& params() const { return p_; }

  /// The blended direction; coast_switch = 1 (the law always thrusts). mass and acceleration are
  /// not used (the interface's).
  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>& s, [[maybe_unused]] const T& mass_kg,
                             [[maybe_unused]] const T& accel_km_s2) const {
    return command_with(s, weight_);
  }

  /// Per-lane weights (w_a, w_e, w_i).
  template <class T>
  struct Lane {
    std::array<T, kluever::N> weight;
  };
  template <class T>
  Lane<T> lane_params() const {
    return {{T(weight_[0]), T(weight_[1]), T(weight_[2])}};
  }
  /// Lane l takes other's weights; everything else must be this law's (InputError otherwise).
  template <class T>
  void set_lane_params(Lane<T>& lp, int l, const Kluever& other) const {
    if (!(other.on_ == on_ && other.target_ == target_ && other.inv_tol_ == inv_tol_ && other.mask_ == mask_ &&
          other.p_.hold_band == p_.hold_band && other.p_.mu_km3_s2 == p_.mu_km3_s2))
      throw InputError("Kluever lane", "params", "differ",
                       "lanes of one pack may differ in the weights only (targets, tolerances, hold_band and mu are "
                       "the pack's)");
    for (int j = 0; j < kluever::N; ++j) set_lane(lp.weight[j], l, other.weight_[j]);
  }
  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>& s, const T&, const T&, const Lane<T>& lp) const {
    return command_with(s, lp.weight);
  }

 private:
  template <class T, class W>
  GuidanceCommand<T> command_with(const CartesianState<T>& s, const std::array<W, kluever::N>& weight) const {
    GuidanceCommand<T> c;
    c.coast_switch = T(1.0);
    if (mask_ == 0u) return c;
    const DagGeometry<T> g = dag_geometry(s, p_.mu_km3_s2, false);
    const DagElementLaws<T> laws = dag_element_laws(g.e, g.ang, mask_);
    const T value[kluever::N] = {g.a_km, g.e, g.i};
    Vec3<T> sum(T(0.0), T(0.0), T(0.0));
    for (int j = 0; j < kluever::N; ++j) {
      if (!on_[j]) continue;
      const T err = target_[j] - value[j];
      const T activity = dag_detail::smoothstep((lm::abs(err) * inv_tol_[j] - 1.0) * (1.0 / p_.hold_band));
      const T k = (weight[j] * activity) * dag_detail::sign1(err);
      sum += k * laws.dir[kluever::element[j]];
    }
    const T n = norm(sum);
    const mask_t<T> ok = n > 1e-300;
    c.dir_ric = dag_detail::select3(ok, sum / select(ok, n, T(1.0)), Vec3<T>(T(0.0), T(1.0), T(0.0)));
    return c;
  }

 public:
  /// max over the targeted elements of |err| / tol - 1: <= 0 once every one is within tolerance.
  template <class T>
  T convergence(const CartesianState<T>& s) const {
    if (mask_ == 0u) return T(-1.0);
    const DagGeometry<T> g = dag_geometry(s, p_.mu_km3_s2, false);
    const T value[kluever::N] = {g.a_km, g.e, g.i};
    T c = T(-1e300);
    for (int j = 0; j < kluever::N; ++j)
      if (on_[j]) c = lm::max(c, lm::abs(target_[j] - value[j]) * inv_tol_[j] - 1.0);
    return c;
  }

 private:
  KlueverParams p_{};
  std::array<bool, kluever::N> on_{};
  std::array<double, kluever::N> target_{}, inv_tol_{}, weight_{};
  unsigned mask_ = 0u;
};

}  // namespace lotus
