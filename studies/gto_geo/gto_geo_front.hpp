#pragma once
// `lotus gto-geo-front`: propellant against time of flight of the `gto-geo-qlaw` problem of
// BENCHMARKS.md for the Q-law and the DAG law, as Pareto fronts over each law's weights and
// coasting thresholds.
//
// The problem (canonical units, mu = 1, length unit = GEO radius): from a = 0.5780, e = 0.7301,
// i = 23 deg, RAAN 100 deg, argp 270 deg, true anomaly 23 deg to a = 1, e = 0, i = 0; m0 = 1,
// thrust 0.0149, mass flow 0.0031; converged when |a - 1|, |f|, |g|, |h|, |k| (Q-law) resp.
// |a - 1|, e, i (DAG) are below 1e-3; two-body; time limit 400 TU.
//
// Flight: the held-control scheme (core/integrators/held_engine.hpp; --step-deg segments,
// direction held, switches located), through the batch engine with one case per decision vector
// on SIMD lanes, each lane with its own weights and thresholds (GuidedSystem::set_law_lane; cases
// whose thresholds are switched off fly in their own batch call), results by index: the same for
// any thread count, and bit for bit those of each law flown alone.
//
// Decision variables (box):
//   Q-law: W_a in [0.5, 6]; W_e = W_f = W_g in [0.2, 3]; W_i = W_h = W_k in [0.2, 3]; the relative
//     and absolute effectivity thresholds eta_rel in [0, 0.9], eta_abs in [0, 0.9]. The other
//     settings are BENCHMARKS.md's (m = 3, n = 4, r = 2, b = 0.01, k = 1, W_p = 1, r_p,min = 0.1,
//     36 longitude samples); its weights (3, 1, 1, 1, 1) and thresholds (0.3, 0.2) are one
//     individual of the initial population.
//   DAG: the direction weights of a, e and i in [0.2, 3] and one efficiency threshold eta_min in
//     [0, 0.9] for all three (core/guidance/dag.hpp); (1, 1, 1, 0) is one initial individual.
// Objectives: time of flight [TU] and propellant [m0 units], both minimised; constraint: converged.
// Method: NSGA-II (optim/moo/pareto.hpp, seeded); the front is the non-dominated set of every
// converged transfer flown (an archive).
#include <array>
#include <cstdint>
#include <ostream>
#include <string>

namespace lotus::studies {

struct GtoGeoFrontOptions {
  std::size_t population = 64;
  std::size_t generations = 30;
  std::uint64_t seed = 1;
  double step_deg = 2.5;  ///< held-control segment [deg]
  int threads = 0;        ///< 0: all cores
  std::string out_dir = "results/pareto/gto_geo";
  std::array<double, 2> hv_reference{250.0, 0.35};  ///< (TU, m0) for the hypervolume
  /// Re-fly every front point and the reference settings with the adaptive scheme (Cartesian
  /// DOP853 at 1e-10, the law at every stage): the check of the held scheme's error.
  bool adaptive_check = true;
  bool json = false;
  bool quiet = false;
  /// --json-progress: JSON progress lines on the log stream (studies/progress/progress.hpp: the
  /// transfers of each law's NSGA-II, phases "gto-geo qlaw" and "gto-geo dag") and no log lines
  bool json_progress = false;
  /// Replace the previous run's files in out_dir (studies/output/output_folder.hpp); without it an
  /// existing non-empty out_dir is refused before any work.
  bool overwrite = false;
};

/// Runs both laws, writes DIR/front_qlaw.csv, DIR/front_dag.csv and DIR/summary.json, prints a
/// report (or the JSON summary). Returns 0 when both fronts are non-empty, 1 otherwise. Throws
/// InputError on bad options.
int run_gto_geo_front(const GtoGeoFrontOptions& opt, std::ostream& out, std::ostream& log);

}  // namespace lotus::studies
