#include "studies/scenario/scenario_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/time/time.hpp"
#include "studies/legs/leg_laws.hpp"
#include "studies/scenario/law_tables.hpp"
#include "studies/scenario/toml_reader.hpp"
#include "studies/start/start_reader.hpp"
#include "studies/output/safe_name.hpp"

namespace lotus::studies {

namespace {

using namespace toml_reader;
using toml_text::contains;
using toml_text::join;
using toml_text::number_text;

/// A duration check lo < v <= hi (lo = -1: v >= 0), and its message (the budgets of scenario_file.hpp).
auto within(double lo, double hi) {
  return [lo, hi](double v) { return (lo < 0.0 ? v >= 0.0 : v > lo) && v <= hi; };
}
std::string at_most(double hi) { return "must be a number >= 0 and <= " + number_text(hi) + " s (lotus run's budget)"; }
std::string in_budget(double hi) {
  return "must be a number > 0 and <= " + number_text(hi) + " s (lotus run's budget)";
}

// The orbit tables take the keys of the one start reader (studies/start/start_reader.hpp: elements,
// Cartesian or TLE); [target.orbit] also takes raan = "moving" | "free".
OrbitSpec read_orbit(const Table& parent, std::string_view key, bool is_target) {
  Table t = parent.table(key, true);
  Keys keys = start_keys();
  if (is_target) keys.push_back("raan");
  t.takes(keys, "[" + parent.field(key) + "]").check_keys();
  OrbitSpec o = read_start(t, StartBody{});
  if (is_target) {
    o.raan = t.choice("raan", std::string("moving"), {"moving", "free"});
    if (o.raan == "free" && !o.is_elements())
      t.fail("raan", "raan = \"free\" needs the target orbit as elements (a_km, e, i_deg, ...); a " + start_form(o) +
                         " orbit has its node fixed by the state");
    if (o.raan == "free" && t.has("raan_deg"))
      t.fail("raan_deg", "with raan = \"free\" the node is the chaser's: leave raan_deg out");
  }
  return o;
}

// cd, drag_area_m2, cr, srp_area_m2: the same rules for the chaser and the target.
template <class Body>
void read_surfaces(const Table& t, Body& b) {
  b.cd = t.number("cd", b.cd, positive, kPositive);
  b.drag_area_m2 = t.number("drag_area_m2", b.drag_area_m2, non_negative, kNonNegative);
  b.cr = t.number(
      "cr", b.cr, [](double v) { return v >= 1.0 && v <= 2.0; },
      "must be a number in [1, 2] (1: absorbing, 2: mirror)");
  b.srp_area_m2 = t.number("srp_area_m2", b.srp_area_m2, non_negative, kNonNegative);
}

const Keys kCommonPhaseKeys = {"name", "kind", "method", "coast_before_s"};
const Keys kKinds = {"transfer", "chase", "capture", "deorbit", "decay"};

Keys methods_of(const std::string& kind) {
  if (kind == "transfer") return {"impulsive", "finite-burn", "dag", "qlaw", "qlaw-keplerian", "kluever"};
  if (kind == "chase") return {"cw-vbar"};
  if (kind == "capture") return {"hold"};
  if (kind == "deorbit") return {"hohmann", "single-burn"};
  return {"drag"};
}
Keys keys_of(const std::string& kind) {
  if (kind == "transfer") return {"compare", "plane_change", "first_burn", "law"};
  if (kind == "chase") return {"hops_in_track_m", "hop_duration_s", "phasing_max_revs", "hold_s", "station_keeping_s"};
  if (kind == "capture") return {"hold_s", "station_keeping_s"};
  if (kind == "deorbit") return {"target_altitude_km", "compare"};
  return {"end_altitude_km", "max_duration_s"};
}

// The law table takes the phase's note (its name) with it.
LawSpec read_law(const Table& phase) {
  LawSpec l;
  Table t = phase.table("law", false);
  if (!t.present()) return l;
  // the shorthand, then each law's own table (the batch file's, studies/scenario/law_tables.hpp)
  Keys keys = {"a_tol_km", "e_tol", "i_tol_deg", "w_a", "w_e", "w_i", "eta_min", "qlaw_k", "max_duration_s"};
  const std::vector<KeySchema> schema = law_table_schema(LawTargets::leg);
  for (const KeySchema& k : schema) keys.push_back(k.key);
  t.takes(keys, "[phase.law]").check_keys();
  for (const KeySchema& k : schema) {
    const toml::node* n = t.get(k.key);
    if (!n) continue;
    if (!n->is_table())
      t.fail(k.key,
             "must be a table ([phase.law." + k.key + "] or " + k.key + " = { ... }), not " + toml_text::type_name(*n));
    check_table_keys(t.sub(k.key), k.sub, "[phase.law." + k.key + "]");
  }
  l.a_tol_km = t.number("a_tol_km", l.a_tol_km, positive, kPositive);
  l.e_tol = t.number("e_tol", l.e_tol, positive, kPositive);
  l.i_tol_deg = t.number("i_tol_deg", l.i_tol_deg, positive, kPositive);
  l.w_a = t.number("w_a", l.w_a, non_negative, kNonNegative);
  l.w_e = t.number("w_e", l.w_e, non_negative, kNonNegative);
  l.w_i = t.number("w_i", l.w_i, non_negative, kNonNegative);
  if (l.w_a + l.w_e + l.w_i == 0.0)
    t.fail(t.has("w_i") ? "w_i" : t.has("w_e") ? "w_e" : "w_a", "w_a, w_e and w_i must not all be zero");
  l.eta_min = t.number(
      "eta_min", l.eta_min, [](double v) { return v >= 0.0 && v < 1.0; }, "must be a number in [0, 1)");
  l.qlaw_k = t.number("qlaw_k", l.qlaw_k, positive, kPositive);
  l.max_duration_s =
      t.number("max_duration_s", l.max_duration_s, within(0.0, budget::kMaxLeg_s), in_budget(budget::kMaxLeg_s));
  // Each law table given: read over the shorthand's expansion (the leg gives the targets).
  auto tables = std::make_shared<LawTables>();
  for (const KeySchema& k : schema) {
    if (!t.has(k.key)) continue;
    LawSettings spec = leg_law_settings(l, k.key);
    read_law_table(t, spec, LawTargets::leg);
    tables->laws.push_back(spec);
  }
  if (!tables->laws.empty()) l.tables = std::move(tables);
  return l;
}

PhaseSpec read_phase(const toml::table& pt, int index, const std::string& file) {
  const std::string path = "phase[" + std::to_string(index) + "]";
  // First against the keys of every kind (a typo), then, once the kind is known, against its own:
  // a chase's hops in a transfer phase would be silently unused.
  Keys every = kCommonPhaseKeys;
  for (const auto& k : kKinds)
    for (const auto& key : keys_of(k))
      if (!contains(every, key)) every.push_back(key);
  Table t(file, &pt, path);
  t.takes(every, "any phase").check_keys();  // before the name is known: no note yet
  PhaseSpec p;
  p.name = t.string("name", required, "must be a non-empty string, unique among the phases");
  if (p.name.empty()) t.fail("name", "must be a non-empty string, unique among the phases");
  t.set_note(" (phase '" + p.name + "')");
  p.kind = t.choice("kind", required, kKinds);
  Keys own = kCommonPhaseKeys;
  for (const auto& k : keys_of(p.kind)) own.push_back(k);
  t.takes(own, "a " + p.kind + " phase").check_keys();

  const Keys methods = methods_of(p.kind);
  p.method = t.choice("method", methods.size() == 1 ? std::optional(methods[0]) : std::nullopt, methods);
  p.coast_before_s = t.number("coast_before_s", 0.0, within(-1.0, budget::kMaxCoast_s), at_most(budget::kMaxCoast_s));

  if (p.kind == "transfer") {
    p.plane_change = t.choice("plane_change", p.plane_change, {"separate", "at-second-burn", "optimal-split"});
    p.first_burn = t.choice("first_burn", p.first_burn, {"perigee", "apogee"});
    // The impulsive method's own variant is its plane_change; the others are their own names.
    const std::string own = p.method == "impulsive" ? p.plane_change : p.method;
    const Keys options = {"optimal-split", "at-second-burn", "separate",       "finite-burn",
                          "dag",           "qlaw",           "qlaw-keplerian", "kluever"};
    const std::string valid =
        "each one of: " + join(options, " | ") + ", once, other than the phase's own ('" + own + "')";
    p.compare = t.strings("compare", valid);
    for (std::size_t i = 0; i < p.compare.size(); ++i)
      if (!contains(options, p.compare[i]) || p.compare[i] == own ||
          std::find(p.compare.begin(), p.compare.begin() + i, p.compare[i]) != p.compare.begin() + i)
        t.fail("compare", "element [" + std::to_string(i) + "] = \"" + p.compare[i] + "\": " + valid);
    p.law = read_law(t);
  } else if (p.kind == "chase") {
    const std::string valid =
        "must be a non-empty array of non-zero in-track aim points (m), all of one sign, far to near "
        "(strictly decreasing |value|)";
    p.hops_in_track_m = t.numbers("hops_in_track_m", valid);
    const auto& h = p.hops_in_track_m;
    if (h.empty()) t.fail("hops_in_track_m", valid);
    for (std::size_t i = 0; i < h.size(); ++i)
      if (!std::isfinite(h[i]) || h[i] == 0.0 || (h[i] > 0.0) != (h[0] > 0.0) ||
          (i > 0 && !(std::fabs(h[i]) < std::fabs(h[i - 1]))))
        t.fail("hops_in_track_m", "element [" + std::to_string(i) + "] = " + number_text(h[i]) + ": " + valid);
    p.hop_duration_s = t.number("hop_duration_s", p.hop_duration_s, within(-1.0, budget::kMaxHop_s),
                                at_most(budget::kMaxHop_s) + " (0: half an orbit)");
    p.phasing_max_revs = static_cast<int>(t.integer("phasing_max_revs", p.phasing_max_revs, 1, 1000));
  } else if (p.kind == "deorbit") {
    p.target_altitude_km = t.number(
        "target_altitude_km", p.target_altitude_km, [](double v) { return v >= 0.0 && v < 2000.0; },
        "must be a number in [0, 2000) km (the perigee, from the surface up)");
    const std::string valid = "each one of: hohmann | single-burn, other than the phase's own ('" + p.method + "')";
    p.compare = t.strings("compare", valid);
    for (std::size_t i = 0; i < p.compare.size(); ++i)
      if (!contains(methods, p.compare[i]) || p.compare[i] == p.method)
        t.fail("compare", "element [" + std::to_string(i) + "] = \"" + p.compare[i] + "\": " + valid);
  } else if (p.kind == "decay") {
    p.end_altitude_km = t.number(
        "end_altitude_km", p.end_altitude_km, [](double v) { return v > 0.0 && v < 1000.0; },
        "must be a number in (0, 1000) km");
    p.max_duration_s = t.number("max_duration_s", p.max_duration_s, within(0.0, budget::kMaxDecay_s),
                                in_budget(budget::kMaxDecay_s) + " (25 years)");
  }
  if (p.kind == "chase" || p.kind == "capture") {
    p.hold_s = t.number("hold_s", p.hold_s, within(-1.0, budget::kMaxHold_s), at_most(budget::kMaxHold_s));
    p.station_keeping_s = t.number(
        "station_keeping_s", p.station_keeping_s, [](double v) { return v >= budget::kMinStationKeeping_s; },
        "must be a number > 0, at least 1 s (lotus run's budget)");
    if (p.hold_s / p.station_keeping_s > budget::kMaxHoldBurns)
      t.fail(t.has("station_keeping_s") ? "station_keeping_s" : "hold_s",
             "hold_s / station_keeping_s = " + number_text(p.hold_s / p.station_keeping_s) +
                 " station-keeping burns; lotus run's budget is 1e5 (a longer interval or a shorter hold)");
  }
  return p;
}

// The phase order rule of scenario_file.hpp.
void check_phase_order(const std::vector<PhaseSpec>& phases, const std::string& file) {
  int chase = -1, capture = -1;
  auto fail = [&](std::size_t i, const std::string& valid) {
    throw InputError(file, "phase[" + std::to_string(i) + "].kind", "\"" + phases[i].kind + "\"",
                     valid + " (phase '" + phases[i].name + "')");
  };
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const std::string& k = phases[i].kind;
    if (k == "chase" && chase < 0) chase = static_cast<int>(i);
    if (k == "capture") {
      if (capture >= 0) fail(i, "there can be only one capture phase");
      if (chase < 0) fail(i, "a capture phase needs an earlier chase phase");
      capture = static_cast<int>(i);
    }
  }
  for (std::size_t i = 0; capture >= 0 && i < static_cast<std::size_t>(capture); ++i)
    if (phases[i].kind == "deorbit" || phases[i].kind == "decay")
      fail(i,
           "a " + phases[i].kind + " phase must come after the capture phase (phase[" + std::to_string(capture) + "])");
}

}  // namespace

Scenario parse_scenario(std::string_view toml_text, const std::string& file_name) {
  const toml::table doc = toml_reader::parse_document(toml_text, file_name);
  const std::string& f = file_name;
  Table top(f, &doc, "");
  top.takes({"scenario", "propagator", "chaser", "thruster", "target", "phase", "output", "sweep"}, "the top level")
      .check_keys();
  Scenario s;
  s.file = file_name;

  Table sc = top.table("scenario", true);
  sc.takes({"name", "epoch_utc"}, "[scenario]").check_keys();
  // The name becomes the results folder (results/<name>): restricted like a batch case's name.
  const std::string name_rule = std::string(kSafeNameRule) + "; it names the results folder results/<name>";
  s.name = sc.string("name", required, name_rule);
  if (!is_safe_name(s.name)) sc.fail("name", name_rule);
  const std::string epoch_valid = "must be an ISO 8601 UTC date and time, e.g. \"2022-01-20T06:15:00\"";
  s.epoch_utc = sc.string("epoch_utc", required, epoch_valid);
  try {
    parse_iso8601(s.epoch_utc);
  } catch (const InputError& e) {
    sc.fail("epoch_utc", e.field() + " = " + e.value() + ": " + e.valid() + "; " + epoch_valid);
  }

  if (Table t = top.table("propagator", false); t.present()) {
    t.takes({"forces", "integrator", "rtol", "atol", "hpop_degree", "semi_major_axis", "mu_km3_s2", "re_km"},
            "[propagator]")
        .check_keys();
    PropagatorSpec& p = s.propagator;
    p.forces = t.choice("forces", p.forces, {"two-body", "j2", "j2-drag", "zonal", "medium", "hpop"});
    p.integrator = t.choice("integrator", p.integrator, {"rk4", "dopri5", "dop853"});
    p.rtol = t.number(
        "rtol", p.rtol, [](double v) { return v > 0.0 && v <= 1e-3; }, "must be a number in (0, 1e-3]");
    p.atol = t.number("atol", p.atol, positive, kPositive);
    p.hpop_degree = static_cast<int>(t.integer("hpop_degree", p.hpop_degree, 2, 180));
    p.semi_major_axis = t.choice("semi_major_axis", p.semi_major_axis, {"osculating", "mean"});
    // GM and Re of the point-mass and zonal presets (0: the preset's); Earth-like values only
    // (the orbit checks below compare with the Earth's radius)
    for (const char* key : {"mu_km3_s2", "re_km"}) {
      if (!t.has(key)) continue;
      if (p.forces == "medium" || p.forces == "hpop")
        t.fail(key, "is the .gfc file's own with forces = \"" + p.forces +
                        "\"; give it with two-body, j2, j2-drag or zonal only");
    }
    p.mu_km3_s2 = t.number(
        "mu_km3_s2", 0.0, [](double v) { return v >= 3.9e5 && v <= 4.0e5; },
        "must be a number in [390000, 400000] km^3/s^2 (the Earth's GM, e.g. 398600.4415 for EGM96 / GGM05S, "
        "398600.4418 for WGS-84)");
    p.re_km = t.number(
        "re_km", 0.0, [](double v) { return v >= 6300.0 && v <= 6400.0; },
        "must be a number in [6300, 6400] km (the Earth's reference radius, e.g. 6378.1363 or 6378.137)");
  }

  {
    Table t = top.table("chaser", true);
    t.takes({"dry_mass_kg", "propellant_kg", "cd", "drag_area_m2", "cr", "srp_area_m2", "orbit"}, "[chaser]")
        .check_keys();
    ChaserSpec& c = s.chaser;
    c.dry_mass_kg = t.number("dry_mass_kg", required, positive, kPositive);
    c.propellant_kg = t.number("propellant_kg", required, non_negative, kNonNegative);
    read_surfaces(t, c);
    c.orbit = read_orbit(t, "orbit", false);
  }

  {
    Table t = top.table("thruster", true);
    t.takes({"thrust_n", "isp_s", "total_impulse_n_s", "min_impulse_bit_n_s", "duty_on_s", "duty_off_s"}, "[thruster]")
        .check_keys();
    ThrusterSpec& th = s.thruster;
    th.thrust_n = t.number("thrust_n", required, positive, kPositive);
    th.isp_s = t.number("isp_s", required, positive, kPositive);
    th.total_impulse_n_s = t.number("total_impulse_n_s", required, positive, kPositive);
    th.min_impulse_bit_n_s = t.number("min_impulse_bit_n_s", 0.0, non_negative, kNonNegative);
    th.duty_on_s = t.number("duty_on_s", 0.0, non_negative, kNonNegative);
    th.duty_off_s = t.number("duty_off_s", 0.0, non_negative, kNonNegative);
    if ((th.duty_on_s > 0.0) != (th.duty_off_s > 0.0))
      t.fail(th.duty_on_s > 0.0 ? "duty_off_s" : "duty_on_s",
             "duty_on_s and duty_off_s are both 0 (thrust whenever commanded) or both > 0 (a duty cycle)");
  }

  {
    Table t = top.table("target", true);
    t.takes({"name", "mass_kg", "cd", "drag_area_m2", "cr", "srp_area_m2", "orbit"}, "[target]").check_keys();
    TargetSpec& g = s.target;
    g.name = t.string("name", g.name, "must be a non-empty string");
    if (g.name.empty()) t.fail("name", "must be a non-empty string");
    // A target body (mass_kg and its surfaces: a chase and a capture need it) or only an orbit to
    // transfer to: then it is a massless point (mass 1 kg as a placeholder, no surfaces).
    g.has_body = t.has("mass_kg");
    if (g.has_body) {
      g.mass_kg = t.number("mass_kg", required, positive, kPositive);
      read_surfaces(t, g);
    } else {
      for (const char* k : {"cd", "drag_area_m2", "cr", "srp_area_m2"})
        if (t.has(k))
          t.fail(k, "belongs to a target body: give mass_kg with it, or leave the surfaces out for a target orbit");
      g.mass_kg = 1.0;
      g.drag_area_m2 = g.srp_area_m2 = 0.0;
    }
    g.orbit = read_orbit(t, "orbit", true);
  }
  if (s.target.orbit.raan == "free") {
    // The node of the chaser's plane at the epoch (the direction of r x v; GM does not enter): with
    // equal nodes the angle between the planes is |i_target - i_chaser|, the smallest for the
    // given inclinations (spherical trigonometry: cos theta = cos i1 cos i2 + sin i1 sin i2 cos dRAAN).
    const OrbitSpec& c = s.chaser.orbit;
    double node_deg = c.raan_deg;
    if (!c.is_elements()) {
      const CartesianState<double> cs =
          start_state(c, f, "chaser.orbit", iso8601_to_tt_s(s.epoch_utc), StartBody{}.mu_km3_s2);
      node_deg = cartesian_to_keplerian(cs, StartBody{}.mu_km3_s2).raan * deg_per_rad;
    }
    s.target.orbit.raan_deg = node_deg;
  }

  {
    const toml::node* n = doc.get("phase");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || !a->is_array_of_tables() || a->empty())
      top.fail("phase", "at least one [[phase]] table (an array of tables: write [[phase]], not [phase])");
    for (std::size_t i = 0; i < a->size(); ++i) {
      s.phases.push_back(read_phase(*(*a)[i].as_table(), static_cast<int>(i), f));
      for (std::size_t j = 0; j < i; ++j)
        if (s.phases[j].name == s.phases[i].name)
          throw InputError(f, "phase[" + std::to_string(i) + "].name", "\"" + s.phases[i].name + "\"",
                           "phase names must be unique; phase[" + std::to_string(j) + "] has it already");
    }
    check_phase_order(s.phases, f);
    for (std::size_t i = 0; i < s.phases.size() && !s.target.has_body; ++i)
      if (s.phases[i].kind == "chase" || s.phases[i].kind == "capture")
        throw InputError(f, "phase[" + std::to_string(i) + "].kind", "\"" + s.phases[i].kind + "\"",
                         "a " + s.phases[i].kind +
                             " phase needs a target body: give [target] mass_kg (and cd, "
                             "drag_area_m2, cr, srp_area_m2), or fly transfer, deorbit and decay phases only (phase '" +
                             s.phases[i].name + "')");
  }

  if (Table t = top.table("output", false); t.present()) {
    t.takes({"sample_s"}, "[output]").check_keys();
    s.output.sample_s = t.number(
        "sample_s", s.output.sample_s, [](double v) { return v >= budget::kMinSample_s; },
        "must be a number > 0, at least 1e-3 s (lotus run's budget)");
  }
  // History rows budget: the phases' longest durations over the sample interval.
  double span_s = 0.0;
  for (const PhaseSpec& p : s.phases) {
    span_s += p.coast_before_s + p.hold_s;
    if (p.kind == "transfer" && p.method != "impulsive") span_s += p.law.max_duration_s;
    if (p.kind == "chase") span_s += double(p.hops_in_track_m.size()) * p.hop_duration_s;
    if (p.kind == "decay") span_s += p.max_duration_s;
  }
  if (span_s / s.output.sample_s > budget::kMaxHistoryRows)
    throw InputError(f, "output.sample_s", number_text(s.output.sample_s),
                     "with the phases' longest durations (" + number_text(span_s) + " s in all) it gives " +
                         number_text(std::ceil(span_s / s.output.sample_s)) +
                         " history rows; lotus run's budget is 2e6 rows (~500 MB of history.csv): a longer sample_s "
                         "or shorter phase limits");
  if (Table t = top.table("sweep", false); t.present()) {
    // The capture's unknowns (CaptureSweepSpec): both lists, every value > 0.
    t.takes({"debris_mass_kg", "debris_area_m2"}, "[sweep]").check_keys();
    const std::string valid = "must be a non-empty array of numbers > 0";
    s.sweep.debris_mass_kg = t.numbers("debris_mass_kg", valid);
    s.sweep.debris_area_m2 = t.numbers("debris_area_m2", valid);
    for (const char* key : {"debris_mass_kg", "debris_area_m2"}) {
      const std::vector<double>& v =
          std::string_view(key) == "debris_mass_kg" ? s.sweep.debris_mass_kg : s.sweep.debris_area_m2;
      if (v.empty()) t.fail(key, valid);
      for (double x : v)
        if (!(x > 0.0) || !std::isfinite(x)) t.fail(key, valid);
    }
  }
  return s;
}

Scenario load_scenario(const std::string& path) { return parse_scenario(toml_reader::read_text_file(path), path); }

}  // namespace lotus::studies
