#include "studies/scenario/law_tables.hpp"

#include <algorithm>
#include <cstring>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"

namespace lotus::studies {

namespace {

using namespace toml_reader;
using toml_text::type_name;

KeySchema leaf(std::string k) { return {std::move(k), {}}; }
KeySchema table(std::string k, std::vector<KeySchema> sub) { return {std::move(k), std::move(sub)}; }
std::vector<KeySchema> leaves(const Keys& keys) {
  std::vector<KeySchema> v;
  for (const auto& k : keys) v.push_back(leaf(k));
  return v;
}

std::vector<KeySchema> shaping_coasting() {
  return {table("shaping", leaves({"m", "n", "r", "b", "k", "w_p", "rp_min_km"})),
          table("coasting", leaves({"eta_abs", "eta_rel", "samples"}))};
}

/// The angles of the DAG's and Kluever's parameters are in rad, the file's in deg: the file's key
/// of a field named by the law's constructor (i_rad.value -> i_deg.value).
std::string file_key(std::string key) {
  for (const char* angle : {"i", "raan", "argp"})
    if (key.starts_with(std::string(angle) + "_rad"))
      key = std::string(angle) + "_deg" + key.substr(std::strlen(angle) + 4);
  return key;
}

void read_shaping_coasting(const Table& q, QLawShaping& s, QLawCoasting& k) {
  const Table sh = q.sub("shaping");
  s.m = sh.number("m", s.m, positive, kPositive);
  s.n = sh.number("n", s.n, positive, kPositive);
  s.r = sh.number("r", s.r, positive, kPositive);
  s.b = sh.number("b", s.b, non_negative, kNonNegative);
  s.k = sh.number(
      "k", s.k, [](double v) { return v >= 0.0 && v <= 300.0; }, "must be a number in [0, 300]");
  s.w_p = sh.number("w_p", s.w_p, non_negative, std::string(kNonNegative) + " (0: no periapsis penalty)");
  s.rp_min_km = sh.number("rp_min_km", s.rp_min_km, s.w_p > 0.0 ? positive : non_negative,
                          s.w_p > 0.0 ? "must be a finite number > 0 with w_p > 0" : kNonNegative);
  const Table co = q.sub("coasting");
  k.eta_abs = co.number(
      "eta_abs", k.eta_abs, [](double v) { return v <= 1.0; }, "must be a number <= 1 (<= 0: off)");
  k.eta_rel = co.number(
      "eta_rel", k.eta_rel, [](double v) { return v <= 1.0; }, "must be a number <= 1 (<= 0: off)");
  k.samples = static_cast<int>(co.integer("samples", k.samples, 4, 4096));
}

QLawConvergence read_convergence(const Table& q, QLawConvergence dflt) {
  const std::string d = dflt == QLawConvergence::max_ratio ? "max_ratio" : "sum_ratio";
  return q.choice("convergence", d, {"max_ratio", "sum_ratio"}) == "max_ratio" ? QLawConvergence::max_ratio
                                                                               : QLawConvergence::sum_ratio;
}

/// weights[j] from w.names[j]; at least one > 0.
template <std::size_t N>
void read_weights(const Table& q, std::array<double, N>& weights, const char* const (&names)[N]) {
  const Table w = q.sub("weights");
  bool any = false;
  for (std::size_t j = 0; j < N; ++j) {
    weights[j] = w.number(names[j], weights[j], non_negative, std::string(kNonNegative) + " (0: element free)");
    any = any || weights[j] > 0.0;
  }
  if (!any) q.fail_table("weights", "all 0", "at least one weight must be > 0");
}

void read_qlaw(const Table& q, QLawConfig& cfg, LawTargets targets) {
  if (targets == LawTargets::table) {
    q.require_table("target", "must be a table: target = { a_km = ..., f, g, h, k } (f..k default 0)");
    const Table t = q.sub("target");
    cfg.target.a_km = t.number("a_km", required, positive, kPositive);
    cfg.target.f = t.number("f", 0.0, any_value, kFinite);
    cfg.target.g = t.number("g", 0.0, any_value, kFinite);
    cfg.target.h = t.number("h", 0.0, any_value, kFinite);
    cfg.target.k = t.number("k", 0.0, any_value, kFinite);
    if (!(cfg.target.f * cfg.target.f + cfg.target.g * cfg.target.g < 1.0))
      t.fail(t.has("f") ? "f" : "g", "f^2 + g^2 must be < 1 (the target must be an ellipse)");
  }
  const char* const names[5] = {"a", "f", "g", "h", "k"};
  read_weights(q, cfg.weights, names);
  if (targets == LawTargets::table) {
    const char* const tol_names[5] = {"a_km", "f", "g", "h", "k"};
    const Table tol = q.sub("tolerances");
    for (int j = 0; j < 5; ++j) cfg.tolerances[j] = tol.number(tol_names[j], cfg.tolerances[j], positive, kPositive);
  }
  read_shaping_coasting(q, cfg.shaping, cfg.coasting);
  if (targets == LawTargets::table) cfg.convergence = read_convergence(q, cfg.convergence);
  cfg.exact_hk_max = q.boolean("exact_hk_max", cfg.exact_hk_max);
  if (targets == LawTargets::leg) return;  // the leg's targets are set where it is flown
  try {
    const QLaw law(cfg);  // its own checks, as a backstop of the ones above
  } catch (const InputError& e) {
    q.fail_table(e.field(), e.value(), "rejected by the Q-law (QLawConfig::" + e.field() + "): " + e.valid());
  }
}

void read_qlaw_keplerian(const Table& q, QLawKeplerianConfig& cfg, LawTargets targets) {
  if (targets == LawTargets::table) {
    q.require_table("target", "must be a table: target = { a_km = ..., e, i_deg, raan_deg, argp_deg } (e.. default 0)");
    const Table t = q.sub("target");
    cfg.target.a_km = t.number("a_km", required, positive, kPositive);
    cfg.target.e = t.number(
        "e", 0.0, [](double v) { return v >= 0.0 && v < 1.0; }, "must be a number in [0, 1)");
    cfg.target.i =
        t.number(
            "i_deg", 0.0, [](double v) { return v >= 0.0 && v <= 180.0; }, "must be a number in [0, 180] deg") *
        rad_per_deg;
    cfg.target.raan = t.number("raan_deg", 0.0, any_value, std::string(kFinite) + " (deg)") * rad_per_deg;
    cfg.target.argp = t.number("argp_deg", 0.0, any_value, std::string(kFinite) + " (deg)") * rad_per_deg;
  }
  const char* const names[5] = {"a", "e", "i", "raan", "argp"};
  read_weights(q, cfg.weights, names);
  if (targets == LawTargets::table) {
    const char* const tol_names[5] = {"a_km", "e", "i_deg", "raan_deg", "argp_deg"};
    const double scale[5] = {1.0, 1.0, rad_per_deg, rad_per_deg, rad_per_deg};
    const Table tol = q.sub("tolerances");
    for (int j = 0; j < 5; ++j)
      if (tol.has(tol_names[j]))
        cfg.tolerances[j] =
            tol.number(tol_names[j], required, positive, std::string(kPositive) + (scale[j] != 1.0 ? " (deg)" : "")) *
            scale[j];
  }
  read_shaping_coasting(q, cfg.shaping, cfg.coasting);
  if (targets == LawTargets::table) cfg.convergence = read_convergence(q, cfg.convergence);
  const Check floor_ok = [](double v) { return v > 0.0 && v <= 0.1; };
  cfg.e_floor = q.number("e_floor", cfg.e_floor, floor_ok, "must be a number in (0, 0.1]");
  cfg.sin_i_floor = q.number("sin_i_floor", cfg.sin_i_floor, floor_ok, "must be a number in (0, 0.1]");
  if (targets == LawTargets::leg) return;
  try {
    const QLawKeplerian law(cfg);
  } catch (const InputError& e) {
    q.fail_table(e.field(), e.value(),
                 "rejected by the classical Q-law (QLawKeplerianConfig::" + e.field() + "): " + e.valid());
  }
}

/// The value and tolerance of one targeted element's table ({ value = ..., tol = ... }) of a DAG or
/// Kluever law: key is the file's (a_km, e, i_deg, raan_deg, argp_deg), scale its unit -> the
/// law's (deg -> rad for the angles). One copy of the per-element checks for both laws.
void read_element_target(const Table& t, const std::string& key, double scale, double& value, double& tol) {
  if (key == "a_km")
    value = t.number("value", required, positive, kPositive);
  else if (key == "e")
    value = t.number(
        "value", required, [](double v) { return v >= 0.0 && v < 1.0 - 1e-6; }, "must be a number in [0, 1)");
  else if (key == "i_deg")
    value =
        t.number(
            "value", required, [](double v) { return v >= 0.0 && v <= 180.0; }, "must be a number in [0, 180] deg") *
        scale;
  else
    value = t.number("value", required, any_value, std::string(kFinite) + " (deg)") * scale;
  tol = t.number("tol", required, positive, std::string(kPositive) + (scale != 1.0 ? " (deg)" : "")) * scale;
}

void read_dag(const Table& d, DagParams& p, LawTargets targets) {
  struct Slot {
    const char* key;
    DagTarget* target;
    double scale;  // file unit -> rad for the angles
  };
  const Slot slots[5] = {{"a_km", &p.a_km, 1.0},
                         {"e", &p.e, 1.0},
                         {"i_deg", &p.i_rad, rad_per_deg},
                         {"raan_deg", &p.raan_rad, rad_per_deg},
                         {"argp_deg", &p.argp_rad, rad_per_deg}};
  bool any = false;
  for (const Slot& s : slots) {
    const Table t = d.sub(s.key);
    DagTarget& g = *s.target;
    if (targets == LawTargets::leg) {
      // the leg's a, e, i are on with their values and tolerances; the weight and threshold here
      if (t.present()) {
        g.weight = t.number("weight", g.weight, non_negative, kNonNegative);
        g.eta_min = t.number(
            "eta_min", g.eta_min, [](double v) { return v >= 0.0 && v <= 1.0; }, "must be a number in [0, 1]");
      }
      continue;
    }
    if (!t.present() || !t.boolean("on", true)) continue;
    g.on = true;
    read_element_target(t, s.key, s.scale, g.value, g.tol);
    g.weight = t.number("weight", 1.0, non_negative, kNonNegative);
    g.eta_min = t.number(
        "eta_min", 0.0, [](double v) { return v >= 0.0 && v <= 1.0; }, "must be a number in [0, 1]");
    any = true;
  }
  if (!any && targets == LawTargets::table)
    d.fail_table("a_km", "missing",
                 "at least one target (a_km, e, i_deg, raan_deg, argp_deg) = { value = ..., tol = ... } must be on");
  const std::string blend = p.blend == DagBlend::published ? "published" : "efficiency_weighted";
  p.blend = d.choice("blend", blend, {"published", "efficiency_weighted"}) == "published"
                ? DagBlend::published
                : DagBlend::efficiency_weighted;
  p.hold_band = d.number("hold_band", p.hold_band, positive, kPositive);
  p.phase_reg = d.number("phase_reg", p.phase_reg, non_negative, kNonNegative);
  p.blend_eta_min = d.number(
      "blend_eta_min", p.blend_eta_min, [](double v) { return v >= 0.0 && v < 1.0; }, "must be a number in [0, 1)");
  if (targets == LawTargets::leg) return;
  try {
    const Dag law(p);
  } catch (const InputError& e) {
    // the Dag's field names are DagParams' (i_rad.value, argp_rad.on, initial.e): name the file's key
    d.fail_table(file_key(e.field()), e.value(),
                 "rejected by the DAG (DagParams::" + e.field() + ", angles in rad): " + e.valid());
  }
}

void read_kluever(const Table& d, KlueverParams& p, LawTargets targets) {
  struct Slot {
    const char* key;
    KlueverTarget* target;
    double scale;  // file unit -> rad for the inclination
  };
  const Slot slots[3] = {{"a_km", &p.a_km, 1.0}, {"e", &p.e, 1.0}, {"i_deg", &p.i_rad, rad_per_deg}};
  bool any = false;
  for (const Slot& s : slots) {
    const Table t = d.sub(s.key);
    KlueverTarget& g = *s.target;
    if (targets == LawTargets::leg) {
      if (t.present()) g.weight = t.number("weight", g.weight, positive, kPositive);
      continue;
    }
    if (!t.present() || !t.boolean("on", true)) continue;
    g.on = true;
    read_element_target(t, s.key, s.scale, g.value, g.tol);
    g.weight = t.number("weight", 1.0, positive, kPositive);
    any = true;
  }
  if (!any && targets == LawTargets::table)
    d.fail_table("a_km", "missing", "at least one target (a_km, e, i_deg) = { value = ..., tol = ... } must be on");
  p.hold_band = d.number("hold_band", p.hold_band, positive, kPositive);
  if (targets == LawTargets::leg) return;
  try {
    const Kluever law(p);  // its own checks, as a backstop of the ones above
  } catch (const InputError& e) {
    d.fail_table(file_key(e.field()), e.value(),
                 "rejected by the Kluever law (KlueverParams::" + e.field() + ", angles in rad): " + e.valid());
  }
}

}  // namespace

std::vector<KeySchema> law_table_schema(LawTargets targets) {
  const bool table_targets = targets == LawTargets::table;
  const std::vector<KeySchema> dag_element =
      table_targets ? leaves({"value", "tol", "weight", "eta_min", "on"}) : leaves({"weight", "eta_min"});
  const std::vector<KeySchema> kluever_element =
      table_targets ? leaves({"value", "tol", "weight", "on"}) : leaves({"weight"});
  std::vector<KeySchema> qlaw, kep;
  if (table_targets) {
    qlaw.push_back(table("target", leaves({"a_km", "f", "g", "h", "k"})));
    kep.push_back(table("target", leaves({"a_km", "e", "i_deg", "raan_deg", "argp_deg"})));
  }
  qlaw.push_back(table("weights", leaves({"a", "f", "g", "h", "k"})));
  kep.push_back(table("weights", leaves({"a", "e", "i", "raan", "argp"})));
  if (table_targets) {
    qlaw.push_back(table("tolerances", leaves({"a_km", "f", "g", "h", "k"})));
    kep.push_back(table("tolerances", leaves({"a_km", "e", "i_deg", "raan_deg", "argp_deg"})));
  }
  for (const KeySchema& s : shaping_coasting()) qlaw.push_back(s), kep.push_back(s);
  if (table_targets) qlaw.push_back(leaf("convergence")), kep.push_back(leaf("convergence"));
  qlaw.push_back(leaf("exact_hk_max"));
  kep.push_back(leaf("e_floor"));
  kep.push_back(leaf("sin_i_floor"));
  std::vector<KeySchema> dag = {table("a_km", dag_element), table("e", dag_element), table("i_deg", dag_element)};
  if (table_targets) dag.push_back(table("raan_deg", dag_element)), dag.push_back(table("argp_deg", dag_element));
  for (const char* k : {"blend", "hold_band", "phase_reg", "blend_eta_min"}) dag.push_back(leaf(k));
  std::vector<KeySchema> kluever = {table("a_km", kluever_element), table("e", kluever_element),
                                    table("i_deg", kluever_element), leaf("hold_band")};
  return {table("qlaw", qlaw), table("qlaw-keplerian", kep), table("dag", dag), table("kluever", kluever)};
}

void check_table_keys(const Table& t, const std::vector<KeySchema>& schema, const std::string& owner) {
  Keys names;
  for (const auto& s : schema) names.push_back(s.key);
  Table own = t;
  own.takes(names, owner);
  if (!own.own()) return;
  for (auto&& [k, v] : *own.own()) {
    const std::string key(k.str());
    own.check_key(key);
    const KeySchema& s = *std::find_if(schema.begin(), schema.end(), [&](const KeySchema& x) { return x.key == key; });
    if (!s.is_table()) continue;
    if (!v.is_table())
      own.fail(key, "must be a table (" + key + " = { ... } or [" + owner + "." + key + "]), not " + type_name(v));
    check_table_keys(own.sub(key), s.sub, owner + "." + key);
  }
}

std::string law_table_key(const LawSettings& spec) {
  return std::holds_alternative<CoastSpec>(spec) ? std::string() : std::string(law_name(spec));
}

void read_law_table(const Table& parent, LawSettings& spec, LawTargets targets, const Keplerian<double>& initial) {
  const std::string key = law_table_key(spec);
  if (key.empty()) return;
  if (targets == LawTargets::table) {
    const std::string valid = std::holds_alternative<QLawSpec>(spec) || std::holds_alternative<QLawKeplerianSpec>(spec)
                                  ? "must be a table with at least target = { a_km = ... } (law = \"" + key + "\")"
                                  : "must be a table with at least one target, e.g. a_km = { value = ..., tol = ... } "
                                    "(law = \"" +
                                        key + "\")";
    parent.require_table(key, valid);
  }
  const Table t = parent.sub(key);
  if (!t.present()) return;
  std::visit(
      [&](auto& x) {
        using S = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<S, QLawSpec>) {
          read_qlaw(t, x.config, targets);
        } else if constexpr (std::is_same_v<S, QLawKeplerianSpec>) {
          read_qlaw_keplerian(t, x.config, targets);
        } else if constexpr (std::is_same_v<S, DagSpec>) {
          if (targets == LawTargets::table) x.params.initial = initial;
          read_dag(t, x.params, targets);
        } else if constexpr (std::is_same_v<S, KlueverSpec>) {
          read_kluever(t, x.params, targets);
        }
      },
      spec);
}

}  // namespace lotus::studies
