#pragma once
// `lotus pareto FILE`: the trade between time of flight and propellant of the mission's low-thrust
// transfer leg, for the DAG law and the Q-law (studies/mission/guided_leg.hpp), as Pareto fronts.
//
// The leg: the scenario's first phase, which must be its transfer, flown from the chaser's start
// (after the phase's coast_before_s) to the target's a, e, i, set up as studies/mission/
// mission_runner.cpp sets up its `compare` legs (studies/legs/transfer_leg.hpp make_transfer_leg, on
// the shared functions of studies/mission/leg_setup.hpp): the scenario's epoch, the force preset (or
// --forces) for the chaser's body, the start mass dry + propellant, the orbit averaged start with
// semi_major_axis = "mean", the scenario's thruster. The law settings are those of the phase's [phase.law] table except
// the decision variables.
//
// The target's node (--qlaw-node):
//   moving (default): under forces with J2 the Q-law aims at the debris's plane where it will be at
//     the stop, as `lotus run` does (leg_setup.hpp moving_node_target: the debris's osculating RAAN
//     at the leg's start and its secular J2 nodal rate -3/2 n J2 (Re/p)^2 cos i, Vallado eq. 9-41;
//     fly_transfer_leg's target_raan_rate_rad_s: re-flown to the stop time, the stop also requires
//     the mean RAAN within i_tol_deg). Without J2 the node does not move: the same as fixed.
//   fixed: the Q-law holds the RAAN of the epoch (the scenario's raan_deg), as before; J2 moves the
//     debris's node by ~1 deg/day meanwhile.
//   The DAG leaves the RAAN free in both (as in `lotus run`, whose moving-node DAG does not converge
//   at full fidelity); each leg reports its plane error at the stop (plane_error_deg, below).
//
// Decision variables (x, in this order; the optional ones only when their flag gives a range):
//   eta_min in [0, 0.95] for the DAG (its efficiency threshold), [0, 0.9] for the Q-law (its
//     relative effectivity threshold): the coasting threshold; w_e, w_i in [0.2, 3]; w_a = 1 (only
//     the ratios of the weights steer);
//   thrust_n (--thrust-n LO:HI) [N]: the thrust level. The scenario's thruster gives one rated
//     thrust (thruster.thrust_n: 0.1 N for debris_chase.toml) and no throttle range of its own; a
//     throttle is a fraction in [0, 1] of it (core/propulsion/thruster.hpp), so the valid range is
//     0 < LO <= HI <= the rated thrust. The mass flow follows at the scenario's Isp:
//     mdot = F / (Isp g0). One value (--thrust-n F, or LO = HI) flies every leg at F without adding
//     a variable.
//   start_delay_days (--start-delay-days LO:HI) [d], 0 <= LO <= HI <= the law's max_duration_s:
//     the chaser and the debris coast (free flight under the same forces as the leg: the chaser's
//     preset for the chaser, the preset with the debris's body for the debris) from the nominal
//     start to start + delay, and the leg starts there: the node geometry changes with the delay
//     (the chaser's and the debris's nodes drift at different J2 rates, ~0.83 and ~1.02 deg/day on
//     this mission). One value: a fixed delay.
// Objectives (both minimised): time of flight [d] = start delay + leg duration (the time from the
// nominal start to the arrival: a wait is mission time, so a delay that shortens the leg must not
// look free), and propellant [kg]. Both the leg duration (leg_days) and the delay are reported.
// Constraint: the leg converged (outcome "completed") within the law's max_duration_s.
//
// Method, per law:
//   1. NSGA-II (optim/moo/pareto.hpp; seeded; the scenario's own law settings, clamped into the
//      box, with the rated thrust and no delay clamped into theirs, are one individual of the
//      initial population); each generation's legs are flown in one call of the leg path
//      (studies/legs/transfer_leg.hpp fly_legs: the batch engine's SIMD lanes, each lane with its
//      own law parameters and thrust, the moving node's re-flights as rounds over the generation;
//      each leg bit for bit fly_transfer_leg's, results by index: the same for any thread count). The
//      front written is the non-dominated set of EVERY converged leg the run flew (an archive),
//      not only of the final population; both sizes are reported.
//   2. Epsilon-constraint refinement: for eps_points values of eps evenly spaced over the front's
//      time of flight (its shortest to its longest), minimise propellant subject to
//      tof <= eps (and converged) with NLopt's derivative-free COBYLA (optim/nlopt) on the box
//      scaled to [0, 1]^n, from the front point of least propellant meeting eps. The point kept is
//      the best feasible leg the search flew (never worse than its start). The eps searches run
//      at once, each in a thread of its own, and their legs are flown in lockstep on the batch
//      engine (every round, the legs every waiting search asked for, one fly_legs call per law):
//      each search's course depends on its own legs only, so the result is that of the searches
//      run one by one.
// Integrator: DOP853 at the scenario's [propagator] rtol, atol (studies/mission/guided_leg.hpp).
// Plane error of a leg (plane_error_deg): the angle at the stop between the chaser's orbit plane
// (first-order J2 mean plane under J2, mean_state_j2; osculating otherwise) and the debris's plane
// at the stop, inclination i_target and node moved at the secular J2 rate from its osculating
// value at the leg's start (the model fly_transfer_leg aims with).
// Hypervolume: of each front against one reference point (hv_reference: tof [d], propellant [kg],
// the same for both laws so that their values compare; points beyond it add nothing). Unless given
// (--hv-reference), it is derived from the problem alone, so that it does not depend on the run's
// randomness (seed, population) and bounds every converged leg: tof = the largest start delay + the
// law's time limit max_duration_s (no converged leg takes longer), propellant = min(the mass flow at
// the largest thrust F / (Isp g0) over that time limit, the start mass) (no leg burns more: it
// thrusts at most all the time, and cannot burn more than it carries). summary.json names it:
// "hv_reference": {"tof_days", "propellant_kg", "source": "derived: ..." | "given: --hv-reference"}.
// Bounds reported beside the fronts: the impulsive optimum (Hohmann with the optimal split of the
// plane change, core/maneuvers/impulsive.hpp hohmann_plane_change_optimal, between the scenario's
// chaser and target a_km, plane change |i_target - i_chaser|) and Edelbaum's always-thrusting
// low-thrust value (edelbaum_dv), each also as propellant from the leg's start mass at the
// thruster's Isp (rocket equation, Thruster::propellant_for_dv_kg). No leg can use less propellant
// than the impulsive optimum; neither depends on the thrust level.
//
// Outputs in out_dir: front_<law>.csv (non-dominated legs, by time of flight, with their
// parameters), eps_<law>.csv (one row per eps), summary.json (what the JSON summary prints: settings,
// front sizes, hypervolumes, each front's fastest and least-propellant legs, bounds, eps results,
// file names; the front points are in the CSV files only). The figure: studies/pareto/
// plot_pareto.py OUT_DIR (python3 with matplotlib) writes OUT_DIR/pareto.png.
// Command-line flags beyond those of studies/cli/main.cpp: studies/pareto/pareto_cli.hpp.
#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "core/elements/elements.hpp"

namespace lotus::studies {

struct ParetoOptions {
  std::string file;  ///< the scenario (TOML)
  std::string out_dir = "results/pareto";
  std::optional<std::string> forces;  ///< overrides the scenario's preset
  std::vector<std::string> laws = {"dag", "qlaw"};
  std::size_t population = 40;                      ///< NSGA-II population (even, >= 4)
  std::size_t generations = 15;                     ///< NSGA-II generations after the initial population
  std::uint64_t seed = 1;                           ///< NSGA-II seed (the same for each law)
  int eps_points = 8;                               ///< epsilon-constraint values per law (0: no refinement)
  int eps_max_evaluations = 40;                     ///< COBYLA's budget per eps
  std::array<double, 2> hv_reference = {0.0, 0.0};  ///< tof [d], propellant [kg]; {0, 0}: derived (above)
  std::string qlaw_node = "moving";                 ///< --qlaw-node: moving | fixed (see above)
  std::string thrust_n;                             ///< --thrust-n: "" (the rated thrust), "F" or "LO:HI" [N]
  std::string start_delay_days;                     ///< --start-delay-days: "" (none), "D" or "LO:HI" [d]
  int threads = 0;                                  ///< 0: all cores
  bool json = false;                                ///< print the JSON summary on stdout
  bool quiet = false;                               ///< no progress lines (on stderr)
  /// --json-progress: JSON progress lines on stderr (studies/progress/progress.hpp) and no log lines
  bool json_progress = false;
  std::string program = "lotus";  ///< how the user called lotus (the printed resume command)
  /// pareto_command's output-folder policy (studies/output/output_folder.hpp): an out_dir holding
  /// anything is refused before any work unless `overwrite` (the previous run's files are removed
  /// first) or `resume`.
  bool overwrite = false;
  bool resume = false;
};

/// One flown leg.
struct ParetoLeg {
  double eta_min = 0.0, w_a = 1.0, w_e = 1.0, w_i = 1.0;
  double thrust_n = 0.0;          ///< thrust level flown
  double start_delay_days = 0.0;  ///< coast before the leg
  double tof_days = 0.0;          ///< objective: start_delay_days + leg_days
  double leg_days = 0.0;          ///< the leg's own duration
  double propellant_kg = 0.0, dv_m_s = 0.0;
  double plane_error_deg = 0.0;          ///< to the debris's plane at the stop (see above)
  double t_end_s = 0.0;                  ///< the stop, s from the scenario epoch
  CartesianState<double> final_state{};  ///< the chaser's at the stop (GCRF)
  std::string outcome;                   ///< "completed" when converged, else how it ended
  std::size_t generation = 0;            ///< NSGA-II generation it was flown in
  bool converged() const { return outcome == "completed"; }
};

struct EpsConstraintPoint {
  double eps_days = 0.0;
  ParetoLeg start;           ///< the front's point of least propellant with tof <= eps
  ParetoLeg best;            ///< the best feasible leg the search flew (start if none better)
  std::string nlopt_status;  ///< COBYLA's status
  std::size_t evaluations = 0;
};

/// One decision variable and its box.
struct ParetoVariable {
  std::string name;  ///< eta_min | w_e | w_i | thrust_n | start_delay_days
  double lo = 0.0, hi = 0.0;
};

struct LawFront {
  std::string law;
  std::array<double, 2> eta_bounds{};          ///< eta_min's box
  std::vector<ParetoVariable> variables;       ///< x's layout and box
  std::string node;                            ///< the Q-law's node in effect: moving | fixed | free (DAG)
  std::vector<ParetoLeg> front;                ///< non-dominated converged legs, by tof
  std::size_t final_population_front = 0;      ///< feasible first-front members of the last population
  double hypervolume = 0.0;                    ///< of `front` against hv_reference [d kg]
  std::size_t evaluations = 0, converged = 0;  ///< NSGA-II legs flown, of which converged
  std::vector<EpsConstraintPoint> eps;
  std::string front_csv, eps_csv;  ///< file names written
};

struct ParetoResult {
  std::string scenario, forces;
  double start_mass_kg = 0.0, isp_s = 0.0;
  double rated_thrust_n = 0.0;            ///< the scenario's thruster.thrust_n
  std::string qlaw_node;                  ///< as asked (--qlaw-node)
  double debris_node_rate_deg_day = 0.0;  ///< secular J2 rate of the debris's node (0 without J2)
  double impulsive_dv_m_s = 0.0, impulsive_propellant_kg = 0.0;
  double edelbaum_dv_m_s = 0.0, edelbaum_propellant_kg = 0.0;
  std::array<double, 2> hv_reference{};  ///< the one in effect (given or derived)
  std::string hv_reference_source;       ///< "derived: ..." or "given: --hv-reference"
  std::vector<LawFront> laws;
  std::string summary_json;  ///< file name
};

/// The decision variables of `law` for these options, in x's order (options validated as by
/// run_pareto; the thrust range needs the scenario: its rated thrust).
std::vector<ParetoVariable> pareto_variables(const ParetoOptions& opt, const std::string& law);

/// The hypervolume reference run_pareto uses for `opt` (tof [d], propellant [kg]): opt.hv_reference
/// when given, else derived from the scenario and the options (see above); `source` gets its words.
std::array<double, 2> hv_reference_of(const ParetoOptions& opt, std::string* source = nullptr);

/// Flies the study's leg (as run_pareto does) for each decision vector xs[k] (pareto_variables'
/// order, inside the box), in parallel, stored by index. For tests and scratch studies.
std::vector<ParetoLeg> fly_pareto_legs(const ParetoOptions& opt, const std::string& law,
                                       const std::vector<std::vector<double>>& xs);

class Journal;
class Progress;
/// What pareto_command gives run_pareto around its loops (each may be null).
struct ParetoHooks {
  /// The results store (studies/pareto/pareto_journal.hpp): each finished generation and eps round
  /// is appended; the stored ones are replayed instead of flown. After each stored step a SIGINT
  /// or SIGTERM (studies/store/study.hpp stop_signal) ends the run with StudyStopped.
  Journal* journal = nullptr;
  Progress* progress = nullptr;  ///< legs of each law's NSGA-II, then the eps searches
};

/// Runs the study and writes the files (see the header comment). Bad options or scenario values
/// are InputErrors naming the option or field. `log` gets progress lines (may be empty).
ParetoResult run_pareto(const ParetoOptions& opt, const std::function<void(const std::string&)>& log = {},
                        const ParetoHooks& hooks = {});

/// `lotus pareto`: run_pareto, then the JSON summary (--json) or a text summary on `out`; progress
/// on `err`. Returns 0 when every law has a non-empty front, 1 otherwise.
int pareto_command(const ParetoOptions& opt, std::ostream& out, std::ostream& err);

}  // namespace lotus::studies
