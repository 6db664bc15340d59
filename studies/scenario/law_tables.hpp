#pragma once
// The ONE reader of a guidance law's settings (studies/legs/law_spec.hpp, LawSettings), shared by
// the batch file's law tables (studies/batch/batch_file.hpp: qlaw = {...}, dag = {...}, ...) and
// the scenario's [phase.law] (studies/scenario/scenario_file.hpp: [phase.law.qlaw], ...): the same
// key has the same name, the same default and the same check in both files.
//
// The tables (file units; angles in degrees):
//   qlaw = {target = {a_km, f, g, h, k}, weights = {a, f, g, h, k},
//           tolerances = {a_km, f, g, h, k}, shaping = {m, n, r, b, k, w_p, rp_min_km},
//           coasting = {eta_abs, eta_rel, samples}, convergence = "max_ratio" | "sum_ratio",
//           exact_hk_max}                                                     QLawConfig
//   qlaw-keplerian = {target = {a_km, e, i_deg, raan_deg, argp_deg},
//           weights = {a, e, i, raan, argp}, tolerances = {a_km, e, i_deg, raan_deg, argp_deg},
//           shaping = {...as qlaw}, coasting = {...as qlaw}, convergence, e_floor,
//           sin_i_floor}                                                      QLawKeplerianConfig
//   dag = {a_km, e, i_deg, raan_deg, argp_deg = {value, tol, weight, eta_min, on},
//          blend = "published" | "efficiency_weighted", hold_band, phase_reg, blend_eta_min}
//                                                                             DagParams
//   kluever = {a_km, e, i_deg = {value, tol, weight, on}, hold_band}          KlueverParams
//
// Where the targets come from (LawTargets):
//   table  (a batch case): from the table itself, as above (qlaw.target.a_km and at least one
//          DAG or Kluever element table required).
//   leg    (a scenario's transfer phase): from the leg: the target orbit gives the values, the
//          phase's [phase.law] a_tol_km, e_tol, i_tol_deg the tolerances and the stop, the
//          moving node the RAAN. So the keys that would say it again are not taken: qlaw's and
//          qlaw-keplerian's target, tolerances and convergence; an element table's value, tol
//          and on; the DAG's raan_deg and argp_deg tables; every other key is, with the same
//          check. A key left out keeps the value of the spec passed in (the scenario's
//          shorthand w_a, w_e, w_i, eta_min, qlaw_k expanded: studies/legs/leg_laws.hpp).
//
// Errors: lotus::InputError naming the file, the TOML path of the value, the value and what would
// be valid (toml_reader.hpp); after the key checks each law's own constructor is run as a
// backstop, its message translated to the file's key (i_deg for DagParams::i_rad, ...).
#include <string>
#include <vector>

#include "core/elements/elements.hpp"
#include "studies/legs/law_spec.hpp"
#include "studies/scenario/toml_reader.hpp"

namespace lotus::studies {

enum class LawTargets { table, leg };

/// The keys a table takes (a leaf where sub is empty).
struct KeySchema {
  std::string key;
  std::vector<KeySchema> sub;
  bool is_table() const { return !sub.empty(); }
};

/// The law tables' keys: {qlaw, qlaw-keplerian, dag, kluever} with theirs (those of `targets`).
std::vector<KeySchema> law_table_schema(LawTargets targets);

/// Throws InputError for a key the schema does not know or a value where a table belongs; depth
/// first in the document's order (`t` one table without defaults; owner names it in messages).
void check_table_keys(const toml_reader::Table& t, const std::vector<KeySchema>& schema, const std::string& owner);

/// The TOML key of a law's table (its name: "qlaw", "qlaw-keplerian", "dag", "kluever"; "" for
/// the coast, which has none).
std::string law_table_key(const LawSettings& spec);

/// Reads the table of spec's law from `parent` (the table holding `qlaw = {...}` etc.) over
/// `spec`: a key left out keeps spec's value. With LawTargets::table the table is required (but
/// for the coast) and `initial` becomes the DAG's initial elements; the spec's mu is kept.
void read_law_table(const toml_reader::Table& parent, LawSettings& spec, LawTargets targets,
                    const Keplerian<double>& initial = {});

}  // namespace lotus::studies
