#pragma once
// The case file of `lotus batch FILE` (TOML, toml++): a list of guided or coasting cases for the
// batch engine (core/batch/batch_runner.hpp). Examples: studies/scenarios/batch_gto_geo.toml
// (BENCHMARKS' gto-geo-qlaw in canonical units), studies/scenarios/batch_leo.toml (Earth units).
//
//   [defaults]      any key of a case (except name); a case's own keys override them, key by key
//                   inside sub-tables (thruster.thrust_n alone may be overridden)
//   [[case]]        one per case; keys:
//     name              optional, unique, letters, digits, '_', '-', '.' (default "case-<index>")
//     epoch_utc         optional ISO 8601 UTC text; required by the medium and hpop presets; the
//                       time of every result and sample is s from it (0 when absent)
//     initial state, exactly one of (a case that gives one hides the defaults' forms):
//       cartesian_km_km_s = [x, y, z, vx, vy, vz]          (km, km/s, inertial)
//       keplerian = {a_km, e, i_deg, raan_deg, argp_deg, ta_deg}   (raan, argp, ta default 0)
//       mee = {p_km, f, g, h, k, L_deg}                   (f..k, L default 0; prograde)
//     The orbit must be an ellipse (e < 1) starting outside the body (|r| > re_km).
//     spacecraft = {mass_kg, dry_mass_kg, cd, drag_area_m2, cr, srp_area_m2}: dry_mass_kg is
//                       required when the law thrusts (0 < dry < mass; coast: default 0); the
//                       surfaces (presets.hpp's defaults) matter to presets with drag or SRP only
//     thruster = {thrust_n, isp_s | mdot_kg_s}: required when the law thrusts; mdot_kg_s in place
//                       of isp_s for canonical problems (exhaust speed thrust_n / mdot_kg_s, m/s);
//                       ignored by coast cases (which fly with zero thrust)
//     forces = {preset} | {mu_km3_s2, re_km}: a preset of studies/forces/presets.hpp (two-body,
//                       j2, j2-drag, zonal, medium, hpop; hpop_degree 2..180 with hpop), or a pure
//                       point mass of gravitational parameter mu_km3_s2 and body radius re_km
//                       (default 0: canonical units, where a km is a length unit and thrust_n
//                       x 1e-3 / mass_kg is the acceleration in length units per time unit^2)
//     law = "qlaw" | "qlaw-keplerian" | "dag" | "kluever" | "coast", with the law's table, read by the
//       one law reader (studies/scenario/law_tables.hpp, shared with the scenario's [phase.law]):
//       qlaw = {target = {a_km, f, g, h, k}, weights = {a, f, g, h, k},
//               tolerances = {a_km, f, g, h, k}, shaping = {m, n, r, b, k, w_p, rp_min_km},
//               coasting = {eta_abs, eta_rel, samples}, convergence = "max_ratio" | "sum_ratio",
//               exact_hk_max}: QLawConfig (core/guidance/qlaw.hpp) field for field, its defaults
//               where left out (target.a_km is required; mu is the forces')
//       dag = {a_km, e, i_deg, raan_deg, argp_deg = {value, tol, weight, eta_min, on},
//              blend = "published" | "efficiency_weighted", hold_band, phase_reg, blend_eta_min}:
//              DagParams (core/guidance/dag.hpp); the angles' value and tol in degrees; a target
//              table switches that element on (on = false switches an inherited one off); the
//              law's initial elements are the case's initial orbit
//       qlaw-keplerian = {target = {a_km, e, i_deg, raan_deg, argp_deg}, weights = {a, e, i, raan,
//              argp}, tolerances = {a_km, e, i_deg, raan_deg, argp_deg}, shaping, coasting (as the
//              qlaw's), convergence, e_floor, sin_i_floor}: QLawKeplerianConfig (core/guidance/
//              qlaw_keplerian.hpp), Petropoulos's Q-law in classical elements; angles in degrees
//       kluever = {a_km, e, i_deg = {value, tol, weight, on}, hold_band}: KlueverParams
//              (core/guidance/kluever.hpp); i_deg's value and tol in degrees; weight > 0
//              (default 1); a target table switches that element on; the law always thrusts
//     stop: duration_s (the time limit, required, > 0), altitude_floor_km (above re_km, default
//                       0); convergence is the law's (qlaw, dag, kluever)
//     scheme = "held" (default) | "adaptive":
//       held: the held-control scheme, HeldLongitude<Rk4> in modified equinoctial elements
//             (core/integrators/held_engine.hpp): hold_step_deg (default 2.5, the benchmark
//             setting), hold_direction (default true), locate_switches (default true),
//             hold_tol (the error control, ode::Settings::hold_tol: default 0 = fixed segments;
//             1e-6 keeps the final mass within 0.1 % of the adaptive flight up to 1e-2 m/s^2),
//             escape_radius_km (default 0 = none; on either scheme a case ends "escaped" there,
//             and wherever its osculating energy reaches 0)
//       adaptive: DOP853 on the Cartesian state, the law at every stage: rtol, atol (default
//             1e-10)
//       max_steps (default 2,000,000: held segments or adaptive step attempts)
//     record_every_s    > 0: sample the trajectory every so many s (and at its end); 0: none
//     reference         optional: a recorded case (itself allowed) with the same epoch; the
//                       samples then carry the state relative to it in its RIC frame
//
// Errors. A TOML syntax error, an unknown key at the top level or in [defaults], and a file with
// no [[case]] are fatal (lotus::InputError thrown). Everything else is the case's own: a case
// whose set-up fails keeps its InputError in CaseEntry::error and the other cases still run.
// Every InputError has where = the file, field = the TOML path of the value (`case[3].thruster.
// thrust_n`, or `defaults.thruster.thrust_n` for a value the case took from the defaults; cases
// counted from 0), value = the text found ("missing" for a required key) and what would be valid,
// with the case's name and the line. Unknown keys are errors, naming the keys the table takes.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/dynamics/force_model.hpp"
#include "core/elements/elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/kluever.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/integrators/rk_engine.hpp"
#include "studies/legs/law_spec.hpp"

namespace lotus::studies {

enum class BatchScheme { held, adaptive };

std::string_view to_string(BatchScheme scheme);

/// One case, validated: every value the system prototype and the loader need.
struct BatchCaseSpec {
  std::string epoch_utc;    ///< empty: none given
  double epoch_tt_s = 0.0;  ///< TT s past J2000 (0 without an epoch)

  CartesianState<double> state{};  ///< initial state (km, km/s)
  Keplerian<double> elements{};    ///< the same as osculating elements (the DAG's initial ones)
  double mass_kg = 0.0, dry_mass_kg = 0.0;

  double thrust_n = 0.0, mdot_kg_s = 0.0;
  double exhaust_velocity_m_s = 0.0;  ///< 0: no thrust (coast)

  ForceModel forces{};
  std::string forces_key;  ///< what the forces were built from (preset, epoch, surfaces or mu, re)
  double altitude_floor_km = 0.0;

  /// The law and its settings (studies/legs/law_spec.hpp; law_name(law) is the file's `law`).
  LawSettings law{};

  BatchScheme scheme = BatchScheme::held;
  ode::Settings settings{};
  double duration_s = 0.0;

  double record_every_s = 0.0;
  std::optional<std::size_t> reference;  ///< index of the reference case (resolved by the parser)

  double mu_km3_s2() const { return forces.gravity.model.mu_km3_s2; }
};

struct BatchCaseEntry {
  std::size_t index = 0;
  std::string name;
  std::optional<BatchCaseSpec> spec;  ///< set when the case is valid
  std::optional<InputError> error;    ///< set when it is not
};

struct BatchFile {
  std::string file;
  std::vector<BatchCaseEntry> cases;
};

/// Reads and validates the case file at `path` (also the `where` of its errors).
BatchFile load_batch_file(const std::string& path);

/// The same from TOML text; `file_name` is the `where` of errors.
BatchFile parse_batch_file(std::string_view toml_text, const std::string& file_name);

/// The text that is equal for two cases exactly when they can share a system prototype (law and
/// its configuration, forces, epoch, altitude floor, scheme and its settings, recording interval):
/// cases with the same key fly in one batch-engine call. The law values that GuidedSystem::
/// set_law_lane sets per lane (Q-law weights and coasting thresholds; DAG weights, thresholds and
/// initial elements) are left out, only which of them are on counts.
std::string prototype_key(const BatchCaseSpec& c);

}  // namespace lotus::studies
