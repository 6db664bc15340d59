#pragma once
// The guidance laws of the mission's transfer leg, built from the phase's law settings in one place
// for the scalar leg (studies/mission/guided_leg.cpp, fly_transfer_leg) and the batch leg path
// (studies/legs/transfer_leg.hpp, fly_legs): both fly the same law objects, so a case flown on a
// SIMD lane is bit for bit the leg flown alone (tests/studies/test_transfer_leg.cpp). What each
// setting means: studies/mission/guided_leg.hpp.
//
// From the phase to what core flies, for every law of studies/legs/law_spec.hpp:
//   leg_law_settings  the law spec (LawSettings) of a phase's law: the [phase.law.<law>] table
//                     the scenario gave (read over the shorthand), else the shorthand expanded:
//                       qlaw     weights (w_a, w_e, w_e, w_i, w_i); tolerances (a, e, e, i/2, i/2)
//                                (valid, unused: the leg's own stop); shaping.k = qlaw_k;
//                                coasting at 0.01 absolute and eta_min relative effectivity, 36
//                                samples;
//                       qlaw-keplerian  weights (w_a, w_e, w_i, w_i, 0) on (a, e, i, RAAN, argp):
//                                the RAAN held with the weight of i, as the equinoctial law's h, k;
//                                argp free; tolerances (a, e, i, i, 1 rad) (unused); shaping.k =
//                                qlaw_k; coasting as the qlaw;
//                       dag      a, e, i on with the LawSpec tolerances, weights and eta_min;
//                       kluever  a, e, i on with the LawSpec tolerances and weights (no eta_min:
//                                the law always thrusts).
//   apply_design      a design's eta_min, w_a, w_e, w_i over a spec (what lotus pareto varies),
//                     into the same fields the shorthand fills.
//   aim_law           the targets: a, e, i of the target, the RAAN raan_t (Q-laws: the plane's
//                     node; the DAG with raan_on: its RAAN element at the tolerance, weight and
//                     threshold of i, and the efficiency-weighted blend with blend_eta_min =
//                     kBlendEtaMin, why: guided_leg.cpp), the DAG's initial elements k0 (the
//                     osculating start), mu. The Q-law target (a, f, g, h, k):
//                     f + i g = e exp(i (raan_t + argp)) (argp only when e > 0),
//                     h + i k = tan(i/2) exp(i raan_t).
//   with_leg_law      the law object a leg flies, by its type: under J2 MeanConvergence<
//                     MeanSteering<Law>> (the mean-element stop on a, e, i and, with raan_on, the
//                     mean RAAN within the i tolerance); without J2 the DAG and Kluever laws with
//                     their own stop (their targets are the leg's a, e, i), the Q-laws inside
//                     LegStop (the leg's a, e, i stop in place of their own).
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string_view>
#include <type_traits>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/kluever.hpp"
#include "core/guidance/mean_convergence.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/guidance/qlaw_keplerian.hpp"
#include "studies/legs/law_spec.hpp"
#include "studies/mission/scenario.hpp"

namespace lotus::studies {

/// DAG blend efficiency threshold with i and RAAN both targeted (DagParams::blend_eta_min).
inline constexpr double kBlendEtaMin = 0.3;

/// The names of the laws a transfer leg can fly (a phase's method, lotus pareto's fronts).
inline constexpr std::array<std::string_view, 4> kLegLawNames = {"dag", "qlaw", "qlaw-keplerian", "kluever"};
inline bool is_leg_law(std::string_view name) {
  return std::find(kLegLawNames.begin(), kLegLawNames.end(), name) != kLegLawNames.end();
}

/// The law spec of the phase's law `name` (see above); InputError for a name that is not a leg law.
inline LawSettings leg_law_settings(const LawSpec& law, std::string_view name) {
  if (law.tables)
    if (const LawSettings* t = law.tables->find(name)) return *t;
  const double i_tol = law.i_tol_deg * rad_per_deg;
  LawSettings s;
  if (!law_of_name(name, s) || std::holds_alternative<CoastSpec>(s))
    throw InputError("leg law", "method", std::string(name), "dag | qlaw | qlaw-keplerian | kluever");
  std::visit(
      [&](auto& x) {
        using S = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<S, QLawSpec>) {
          QLawConfig& c = x.config;
          c.weights = {law.w_a, law.w_e, law.w_e, law.w_i, law.w_i};
          // QLaw::convergence is not used (the leg's stop); its tolerances still must be valid.
          const double tol_hk = 0.5 * i_tol;
          c.tolerances = {law.a_tol_km, law.e_tol, law.e_tol, tol_hk, tol_hk};
          c.shaping.k = law.qlaw_k;
          c.coasting = {0.01, law.eta_min, 36};
        } else if constexpr (std::is_same_v<S, QLawKeplerianSpec>) {
          QLawKeplerianConfig& c = x.config;
          c.weights = {law.w_a, law.w_e, law.w_i, law.w_i, 0.0};
          c.tolerances = {law.a_tol_km, law.e_tol, i_tol, i_tol, 1.0};
          c.shaping.k = law.qlaw_k;
          c.coasting = {0.01, law.eta_min, 36};
        } else if constexpr (std::is_same_v<S, DagSpec>) {
          DagParams& p = x.params;
          p.a_km = dag_target(0.0, law.a_tol_km, law.w_a, law.eta_min);
          p.e = dag_target(0.0, law.e_tol, law.w_e, law.eta_min);
          p.i_rad = dag_target(0.0, i_tol, law.w_i, law.eta_min);
        } else if constexpr (std::is_same_v<S, KlueverSpec>) {
          KlueverParams& p = x.params;
          p.a_km = kluever_target(0.0, law.a_tol_km, law.w_a);
          p.e = kluever_target(0.0, law.e_tol, law.w_e);
          p.i_rad = kluever_target(0.0, i_tol, law.w_i);
        }
      },
      s);
  return s;
}

/// A design's law settings over `s` (the fields the shorthand fills; Kluever has no eta_min).
inline void apply_design(LawSettings& s, double eta_min, double w_a, double w_e, double w_i) {
  std::visit(
      [&](auto& x) {
        using S = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<S, QLawSpec>) {
          x.config.weights = {w_a, w_e, w_e, w_i, w_i};
          x.config.coasting.eta_rel = eta_min;
        } else if constexpr (std::is_same_v<S, QLawKeplerianSpec>) {
          x.config.weights = {w_a, w_e, w_i, w_i, 0.0};
          x.config.coasting.eta_rel = eta_min;
        } else if constexpr (std::is_same_v<S, DagSpec>) {
          DagTarget* t[3] = {&x.params.a_km, &x.params.e, &x.params.i_rad};
          const double w[3] = {w_a, w_e, w_i};
          for (int j = 0; j < 3; ++j) t[j]->weight = w[j], t[j]->eta_min = eta_min;
        } else if constexpr (std::is_same_v<S, KlueverSpec>) {
          KlueverTarget* t[3] = {&x.params.a_km, &x.params.e, &x.params.i_rad};
          const double w[3] = {w_a, w_e, w_i};
          for (int j = 0; j < 3; ++j) t[j]->weight = w[j];
        }
      },
      s);
}

/// Whether the law has a coasting threshold (eta_min; Kluever's always thrusts).
inline bool has_threshold(const LawSettings& s) { return !std::holds_alternative<KlueverSpec>(s); }
/// Whether the law holds the target's node (the Q-laws: their plane target), so that a leg aims
/// it at the debris's moving node; the DAG and Kluever leave the RAAN free.
inline bool holds_node(const LawSettings& s) {
  return std::holds_alternative<QLawSpec>(s) || std::holds_alternative<QLawKeplerianSpec>(s);
}

/// Where one flight of the leg aims.
struct LegAim {
  double mu = 0.0;
  Keplerian<double> k0{};      ///< the osculating start (the DAG's initial elements)
  Keplerian<double> target{};  ///< a, e, i (rad), argp (the Q-law's, when e > 0)
  double raan_t = 0.0;         ///< the RAAN aimed at
  bool raan_on = false;        ///< also targeted (DAG) and tested at the stop
};

/// The spec with the leg's targets (see above).
inline LawSettings aim_law(LawSettings s, const LegAim& a) {
  set_mu(s, a.mu);
  const Keplerian<double>& t = a.target;
  std::visit(
      [&](auto& x) {
        using S = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<S, QLawSpec>) {
          const double th = std::tan(0.5 * t.i);
          const double lp = t.e > 0.0 ? a.raan_t + t.argp : 0.0;
          x.config.target = {
              t.a_km, t.e * std::cos(lp), t.e * std::sin(lp), th * std::cos(a.raan_t), th * std::sin(a.raan_t), 0.0};
        } else if constexpr (std::is_same_v<S, QLawKeplerianSpec>) {
          x.config.target = {t.a_km, t.e, t.i, a.raan_t, t.argp, 0.0};
        } else if constexpr (std::is_same_v<S, DagSpec>) {
          DagParams& p = x.params;
          p.initial = a.k0;
          p.a_km.value = t.a_km;
          p.e.value = t.e;
          p.i_rad.value = t.i;
          if (a.raan_on) {
            p.raan_rad = dag_target(a.raan_t, p.i_rad.tol, p.i_rad.weight, p.i_rad.eta_min);
            p.blend = DagBlend::efficiency_weighted;
            p.blend_eta_min = kBlendEtaMin;
          }
        } else if constexpr (std::is_same_v<S, KlueverSpec>) {
          x.params.a_km.value = t.a_km;
          x.params.e.value = t.e;
          x.params.i_rad.value = t.i;
        }
      },
      s);
  return s;
}

inline MeanTargets leg_mean_targets(const LawSpec& law, const Keplerian<double>& target, double raan_t, bool raan_on) {
  const double i_tol = law.i_tol_deg * rad_per_deg;
  MeanTargets m{target.a_km, target.e, target.i, law.a_tol_km, law.e_tol, i_tol};
  if (raan_on) m.raan_on = true, m.raan_rad = raan_t, m.raan_tol_rad = i_tol;
  return m;
}

/// A Q-law's steering with the leg's stop: a, e, i within the LawSpec tolerances, the DAG's
/// criterion (so every law stops on the same target). The Q-law itself would also require its h, k
/// within tolerance, i.e. the RAAN held to ~ i_tol: measured on the mission leg (two-body), that
/// endgame alone took 1.4 d and 350 m/s more (1033 against 685 m/s) for 0.04 deg of RAAN.
/// Per-lane parameters (GuidedSystem::set_law_lane), where the law has them: the law's (weights,
/// thresholds, target f, g, h, k) and the RAAN of the stop; the a, e, i targets and tolerances are
/// the pack's.
template <class Law>
struct LegStop {
  Law q{};
  double a_t = 1.0, e_t = 0.0, i_t = 0.0, inv_a = 1.0, inv_e = 1.0, inv_i = 1.0;
  bool raan_on = false;  ///< also the RAAN within the i tolerance (moving target node)
  double raan_t = 0.0;

  LegStop() = default;
  LegStop(Law law, const LawSpec& spec, const Keplerian<double>& target, double raan, bool raan_test)
      : q(std::move(law)),
        a_t(target.a_km),
        e_t(target.e),
        i_t(target.i),
        inv_a(1.0 / spec.a_tol_km),
        inv_e(1.0 / spec.e_tol),
        inv_i(1.0 / (spec.i_tol_deg * rad_per_deg)),
        raan_on(raan_test),
        raan_t(raan) {}

  double mu() const { return q.mu(); }
  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>& s, const T& m, const T& acc) const {
    return q.command(s, m, acc);
  }
  template <class T>
  Vec3<T> direction(const CartesianState<T>& s, const T& m, const T& acc) const requires requires(const Law& l) {
    l.direction(s, m, acc);
  }
  { return q.direction(s, m, acc); }
  template <class T>
  T convergence(const CartesianState<T>& s) const {
    return convergence_with(s, raan_t);
  }

  template <class T>
  struct Lane {
    decltype(std::declval<const Law&>().template lane_params<T>()) q;
    T raan_t;
  };
  template <class T>
  Lane<T> lane_params() const requires requires(const Law& l) {
    l.template lane_params<T>();
  }
  { return {q.template lane_params<T>(), T(raan_t)}; }
  template <class T>
  void set_lane_params(Lane<T>& lp, int l, const LegStop& other) const {
    if (!(other.a_t == a_t && other.e_t == e_t && other.i_t == i_t && other.inv_a == inv_a && other.inv_e == inv_e &&
          other.inv_i == inv_i && other.raan_on == raan_on))
      throw InputError("LegStop lane", "target", "differs",
                       "lanes of one pack may differ in the stop's RAAN only (a, e, i targets and tolerances are "
                       "the pack's)");
    q.set_lane_params(lp.q, l, other.q);
    set_lane(lp.raan_t, l, other.raan_t);
  }
  template <class T>
  GuidanceCommand<T> command(const CartesianState<T>& s, const T& m, const T& acc, const Lane<T>& lp) const {
    return q.command(s, m, acc, lp.q);
  }
  template <class T>
  Vec3<T> direction(const CartesianState<T>& s, const T& m, const T& acc, const Lane<T>& lp) const {
    return q.direction(s, m, acc, lp.q);
  }
  template <class T>
  T convergence(const CartesianState<T>& s, const Lane<T>& lp) const {
    return convergence_with(s, lp.raan_t);
  }

 private:
  template <class T, class R>
  T convergence_with(const CartesianState<T>& s, const R& raan) const {
    const Keplerian<T> k = cartesian_to_keplerian(s, q.mu());
    const T da = lm::abs(k.a_km - a_t) * inv_a, de = lm::abs(k.e - e_t) * inv_e, di = lm::abs(k.i - i_t) * inv_i;
    T c = lm::max(lm::max(da, de), di);
    if (raan_on) c = lm::max(c, lm::abs(elements_detail::wrap_pi(k.raan - raan)) * inv_i);
    return c - 1.0;
  }
};

/// The Q-law in equinoctial elements with the leg's stop (the leg's original law type).
using LegQLaw = LegStop<QLaw>;

/// Whether a law's own convergence test is the leg's stop (its targets are the leg's a, e, i at
/// the LawSpec tolerances): the DAG and Kluever; the Q-laws test more (their h, k or RAAN).
template <class Law>
inline constexpr bool kOwnStop = std::is_same_v<Law, Dag> || std::is_same_v<Law, Kluever>;

/// How a leg's laws are wrapped: under J2 the mean-element stop and steering (see above).
struct LegForm {
  bool mean_stop = false;
  double re_km = 0.0, j2 = 0.0;
};

/// f(make) with make(const LawSettings& aimed, const LawSpec& law, const LegAim& aim) -> the law
/// object a flight of the leg flies (one type for every flight of `kind`'s law; `aimed` holds the
/// same alternative as `kind`, aim_law applied). The one place a leg's spec becomes what core flies.
template <class F>
void with_leg_law(const LawSettings& kind, const LegForm& form, F&& f) {
  std::visit(
      [&]<class S>(const S&) {
        if constexpr (std::is_same_v<S, CoastSpec>) {
          throw InputError("leg law", "law", "coast", "a transfer leg thrusts: dag | qlaw | qlaw-keplerian | kluever");
        } else {
          using Core = decltype(core_law(std::declval<const S&>()));
          const auto core = [](const LawSettings& aimed) { return core_law(std::get<S>(aimed)); };
          if (form.mean_stop) {
            return f([core, form](const LawSettings& aimed, const LawSpec& law, const LegAim& a) {
              using L = MeanConvergence<MeanSteering<Core>>;
              return L(MeanSteering<Core>(core(aimed), form.re_km, form.j2), form.re_km, form.j2,
                       leg_mean_targets(law, a.target, a.raan_t, a.raan_on));
            });
          } else if constexpr (kOwnStop<Core>) {
            return f([core](const LawSettings& aimed, const LawSpec&, const LegAim&) { return core(aimed); });
          } else {
            return f([core](const LawSettings& aimed, const LawSpec& law, const LegAim& a) {
              return LegStop<Core>(core(aimed), law, a.target, a.raan_t, a.raan_on);
            });
          }
        }
      },
      kind);
}

}  // namespace lotus::studies
