#pragma once
// The `gto-geo-qlaw` problem of BENCHMARKS.md, defined once for the command that flies its fronts
// (gto_geo_front), the benchmarks (bench/bench_guidance.cpp) and the tests: canonical units
// (mu = 1, length unit = GEO radius); from a = 0.578004933118300, e = 0.730089040252759,
// i = 23 deg, RAAN = 100 deg, argp = 270 deg, true anomaly 23 deg to a = 1, e = 0, i = 0; m0 = 1,
// thrust 0.0149, mass flow 0.0031; converged when every targeted element is within 1e-3; two-body.
// Q-law: MEE with a, weights (3, 1, 1, 1, 1), m = 3, n = 4, r = 2, b = 0.01, k = 1, W_p = 1,
// r_p,min = 0.1, coasting thresholds eta_abs 0.2, eta_rel 0.3 over 36 longitude samples.
#include "core/dynamics/guided_system.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/qlaw.hpp"

namespace lotus::gto_geo {

inline const Keplerian<double> kStart{0.578004933118300, 0.730089040252759, 0.401425727958696,
                                      1.745329251994330, 4.712388980384690, 0.401425727958696};
inline constexpr double kThrustN = 14.9;  ///< N on 1 kg, x 1e-3 in the equations: 0.0149 canonical
inline constexpr double kMassFlow = 0.0031;
inline constexpr double kTolerance = 1e-3;

/// The Q-law of BENCHMARKS.md with weights (W_a, W_f, W_g, W_h, W_k) and coasting thresholds.
inline QLawConfig qlaw_config(std::array<double, 5> weights = {3.0, 1.0, 1.0, 1.0, 1.0}, double eta_abs = 0.2,
                              double eta_rel = 0.3) {
  QLawConfig c;
  c.mu_km3_s2 = 1.0;
  c.target = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  c.weights = weights;
  c.tolerances = {kTolerance, kTolerance, kTolerance, kTolerance, kTolerance};
  c.shaping = {3.0, 4.0, 2.0, 0.01, 1.0, 1.0, 0.1};
  c.coasting = {eta_abs, eta_rel, 36};
  return c;
}

/// The DAG aimed at the same target (a = 1, e = 0, i = 0 within 1e-3) with direction weights of
/// a, e, i and one efficiency threshold eta_min for the three.
inline DagParams dag_params(double w_a = 1.0, double w_e = 1.0, double w_i = 1.0, double eta_min = 0.0) {
  DagParams p;
  p.mu_km3_s2 = 1.0;
  p.initial = kStart;
  p.a_km = dag_target(1.0, kTolerance, w_a, eta_min);
  p.e = dag_target(0.0, kTolerance, w_e, eta_min);
  p.i_rad = dag_target(0.0, kTolerance, w_i, eta_min);
  return p;
}

/// The spacecraft and forces of the problem around `law` (dry mass 0.1, altitude floor 0.05).
template <class T, class Law, Formulation F>
GuidedSystem<T, Law, F> system(const Law& law) {
  GuidedSystem<T, Law, F> sys;
  sys.forces.gravity = {GravityModel{1.0, 0.0, {}}, 0};
  sys.law = law;
  sys.thrust_n = T(kThrustN);
  sys.mdot_kg_s = T(kMassFlow);
  sys.dry_mass_kg = T(0.1);
  sys.altitude_floor_km = 0.05;
  return sys;
}

}  // namespace lotus::gto_geo
