#include "studies/batch/batch_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/constants/constants.hpp"
#include "core/time/time.hpp"
#include "studies/forces/presets.hpp"
#include "studies/scenario/law_tables.hpp"
#include "studies/scenario/toml_reader.hpp"
#include "studies/start/start_reader.hpp"

namespace lotus::studies {

std::string_view to_string(BatchScheme scheme) { return scheme == BatchScheme::held ? "held" : "adaptive"; }

namespace {

using namespace toml_reader;
using toml_text::join;
using toml_text::number_text;
using toml_text::text_of;
using toml_text::type_name;

// ---- the keys each table takes ----------------------------------------------------------------

using Schema = KeySchema;
Schema leaf(std::string k) { return {std::move(k), {}}; }
Schema table(std::string k, std::vector<Schema> sub) { return {std::move(k), std::move(sub)}; }
std::vector<Schema> leaves(const Keys& keys) {
  std::vector<Schema> v;
  for (const auto& k : keys) v.push_back(leaf(k));
  return v;
}

const Keys kStateForms = {"cartesian_km_km_s", "keplerian", "mee", "start"};

/// The keys of a case (with_name) or of [defaults].
std::vector<Schema> case_schema(bool with_name) {
  std::vector<Schema> s = {
      leaf("epoch_utc"),
      leaf("cartesian_km_km_s"),
      table("keplerian", leaves({"a_km", "e", "i_deg", "raan_deg", "argp_deg", "ta_deg"})),
      table("mee", leaves({"p_km", "f", "g", "h", "k", "L_deg"})),
      table("start", leaves(start_keys())),  // the one start reader's (studies/start/start_reader.hpp)
      table("spacecraft", leaves({"mass_kg", "dry_mass_kg", "cd", "drag_area_m2", "cr", "srp_area_m2"})),
      table("thruster", leaves({"thrust_n", "isp_s", "mdot_kg_s"})),
      table("forces", leaves({"preset", "hpop_degree", "mu_km3_s2", "re_km"})),
      leaf("law"),
      leaf("scheme"),
      leaf("hold_step_deg"),
      leaf("hold_direction"),
      leaf("locate_switches"),
      leaf("hold_tol"),
      leaf("escape_radius_km"),
      leaf("rtol"),
      leaf("atol"),
      leaf("max_steps"),
      leaf("duration_s"),
      leaf("altitude_floor_km"),
      leaf("record_every_s"),
      leaf("reference"),
  };
  // the law tables: the one law reader's (studies/scenario/law_tables.hpp), after law = ...
  const std::vector<Schema> laws = law_table_schema(LawTargets::table);
  const auto after_law = std::find_if(s.begin(), s.end(), [](const Schema& x) { return x.key == "law"; }) + 1;
  s.insert(after_law, laws.begin(), laws.end());
  if (with_name) s.insert(s.begin(), leaf("name"));
  return s;
}

/// Throws InputError for a key the schema does not know (a typo) or a value where a table belongs.
/// `t` is one table without defaults ([defaults] is checked as a table of its own). Depth first in
/// the document's order: of several mistakes, the one named is the first met, as it always was.
void check_keys(Table t, const std::vector<Schema>& schema, const std::string& owner) {
  Keys names;
  for (const auto& s : schema) names.push_back(s.key);
  t.takes(names, owner);
  for (auto&& [k, v] : *t.own()) {
    const std::string key(k.str());
    t.check_key(key);
    const Schema& s = *std::find_if(schema.begin(), schema.end(), [&](const Schema& x) { return x.key == key; });
    if (!s.is_table()) continue;
    if (!v.is_table())
      t.fail(key, "must be a table (" + key + " = { ... } or [" + owner + "." + key + "]), not " + type_name(v));
    check_keys(t.sub(key), s.sub, owner + "." + key);
  }
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 100 || s[0] == '.') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  });
}
const char* const kNameValid =
    "must be a non-empty string of letters, digits, '_', '-' and '.' (not starting with '.'; at most 100 characters), "
    "unique among the cases: it names the case's samples file";

/// The reference a case asked for, resolved once every case is read.
struct ReferenceRequest {
  std::string name, field;
  const toml::node* node = nullptr;
};

// ---- the parts of a case --------------------------------------------------------------------

void read_forces(const Table& top, BatchCaseSpec& c) {
  top.require_table("forces", "must be a table: forces = { preset = \"j2\" } or forces = { mu_km3_s2 = 1.0 }");
  Table f = top.sub("forces");
  f.hide_defaults_if_own_has({"preset", "mu_km3_s2"}, {"preset", "mu_km3_s2", "re_km", "hpop_degree"});
  const bool has_preset = f.has("preset"), has_mu = f.has("mu_km3_s2");
  if (has_preset && has_mu) f.fail("mu_km3_s2", "give either preset or mu_km3_s2 (a pure point mass), not both");
  if (!has_preset && !has_mu)
    f.fail("preset",
           "one of preset (two-body | j2 | j2-drag | zonal | medium | hpop) or mu_km3_s2 (a pure point mass)");
  if (has_mu) {
    if (f.has("hpop_degree")) f.fail("hpop_degree", "belongs to preset = \"hpop\" only");
    const double mu = f.number("mu_km3_s2", required, positive, kPositive);
    const double re = f.number("re_km", 0.0, non_negative, std::string(kNonNegative) + " (the body's radius)");
    c.forces = ForceModel{};
    c.forces.gravity = {GravityModel{mu, re, {}}, 0};
    c.forces_key = fmt::format("mu={};re={}", mu, re);
    return;
  }
  if (f.has("re_km")) f.fail("re_km", "is the preset's own (GGM05S); give re_km with mu_km3_s2 only");
  const Keys presets = {"two-body", "j2", "j2-drag", "zonal", "medium", "hpop"};
  const std::string preset = f.choice("preset", required, presets);
  if (f.has("hpop_degree") && preset != "hpop") f.fail("hpop_degree", "belongs to preset = \"hpop\" only");
  const int degree = static_cast<int>(f.integer("hpop_degree", 70, 2, 180));
  if ((preset == "medium" || preset == "hpop") && c.epoch_utc.empty())
    f.fail("preset",
           "the " + preset + " preset needs the case's epoch_utc (Earth orientation, Sun, Moon, space weather)");
  const Table sc = top.sub("spacecraft");
  BodyProperties body;
  body.cd = sc.number("cd", body.cd, positive, kPositive);
  body.drag_area_m2 = sc.number("drag_area_m2", body.drag_area_m2, non_negative, kNonNegative);
  body.cr = sc.number(
      "cr", body.cr, [](double v) { return v >= 1.0 && v <= 2.0; },
      "must be a number in [1, 2] (1: absorbing, 2: mirror)");
  body.srp_area_m2 = sc.number("srp_area_m2", body.srp_area_m2, non_negative, kNonNegative);
  try {
    c.forces = force_preset(preset, c.epoch_tt_s, body, top.file(), degree);
  } catch (const InputError& e) {
    f.fail("preset", e.field() + " = " + e.value() + ": " + e.valid());
  }
  const bool surfaces = c.forces.atmosphere != AtmosphereModel::none || c.forces.srp;
  c.forces_key = fmt::format("preset={};degree={}", preset, preset == "hpop" ? degree : 0);
  if (surfaces)
    c.forces_key += fmt::format(";cd={};drag={};cr={};srp={}", body.cd, body.drag_area_m2, body.cr, body.srp_area_m2);
}

/// The initial state; needs the forces (mu, the body's radius).
void read_state(const Table& top, BatchCaseSpec& c) {
  std::vector<std::string> given;
  for (const auto& k : kStateForms)
    if (top.has(k)) given.push_back(k);
  if (given.empty())
    throw InputError(
        top.file(), top.field("keplerian"), "missing",
        "required: an initial state, one of cartesian_km_km_s = [x, y, z, vx, vy, vz], keplerian = {a_km, e, "
        "i_deg, raan_deg, argp_deg, ta_deg}, mee = {p_km, f, g, h, k, L_deg} or start = {elements, r_km + v_km_s "
        "or tle_line1 + tle_line2}" +
            top.note());
  if (given.size() > 1) top.fail(given[1], "give one initial state, not both " + given[0] + " and " + given[1]);
  const std::string form = given[0];
  const double mu = c.mu_km3_s2(), re = c.forces.gravity.model.re_km;
  const std::string re_text = number_text(re);
  if (form == "start") {
    // The one start reader (elements, Cartesian or TLE), the same keys and checks as a scenario's
    // orbit; a TLE or a TEME state is turned into GCRF at the case's epoch.
    const Table k = top.sub("start");
    const bool earth = mu >= 3.9e5 && mu <= 4.0e5;
    const OrbitSpec o = read_start(k, StartBody{.re_km = re,
                                                .re_words = "the body's radius re_km",
                                                .max_a_km = std::numeric_limits<double>::infinity(),
                                                .mu_km3_s2 = mu,
                                                .max_a_words = ""});
    if (!earth && (o.is_tle() || (o.is_cartesian() && o.frame == "teme")))
      k.fail(o.is_tle() ? "tle_line1" : "frame",
             "a TLE or a TEME state is an Earth orbit: the case's forces must be an Earth preset (mu_km3_s2 = " +
                 number_text(mu) + ")");
    if ((o.is_tle() || (o.is_cartesian() && o.frame == "teme")) && !top.has("epoch_utc"))
      k.fail(o.is_tle() ? "tle_line1" : "frame",
             "a TLE or a TEME state needs the case's epoch_utc (the instant it is propagated or rotated to)");
    c.state = start_state(o, top.file(), top.field("start"), c.epoch_tt_s, mu);
    if (o.is_elements()) {
      c.elements = {o.a_km,
                    o.e,
                    o.i_deg * rad_per_deg,
                    o.raan_deg * rad_per_deg,
                    o.argp_deg * rad_per_deg,
                    o.ta_deg * rad_per_deg};
    } else {
      c.elements = cartesian_to_keplerian(c.state, mu);
      if (!(norm(c.state.r_km) > re) || !(c.elements.e < 1.0) || !(c.elements.a_km * (1.0 - c.elements.e) > 0.0))
        k.fail(o.is_tle() ? "tle_line1" : "r_km", "the state at the epoch must be an ellipse above re_km = " + re_text +
                                                      " km (a = " + number_text(c.elements.a_km) +
                                                      " km, e = " + number_text(c.elements.e) + ")");
    }
  } else if (form == "keplerian") {
    const Table k = top.sub("keplerian");
    Keplerian<double> el;
    el.a_km = k.number("a_km", required, positive, kPositive);
    el.e = k.number(
        "e", required, [](double e) { return e >= 0.0 && e < 1.0; }, "must be a number in [0, 1) (an ellipse)");
    el.i = k.number(
               "i_deg", required, [](double i) { return i >= 0.0 && i <= 180.0; }, "must be a number in [0, 180] deg") *
           rad_per_deg;
    el.raan = k.number("raan_deg", 0.0, any_value, std::string(kFinite) + " (deg)") * rad_per_deg;
    el.argp = k.number("argp_deg", 0.0, any_value, std::string(kFinite) + " (deg)") * rad_per_deg;
    el.ta = k.number("ta_deg", 0.0, any_value, std::string(kFinite) + " (deg)") * rad_per_deg;
    if (!(el.a_km * (1.0 - el.e) > re))
      k.fail("a_km", "the periapsis radius a (1 - e) = " + number_text(el.a_km * (1.0 - el.e)) +
                         " km must be above the body's radius re_km = " + re_text + " km");
    c.elements = el;
    c.state = keplerian_to_cartesian(el, mu);
  } else if (form == "mee") {
    const Table k = top.sub("mee");
    ModifiedEquinoctial<double> m;
    m.p_km = k.number("p_km", required, positive, kPositive);
    m.f = k.number("f", 0.0, any_value, kFinite);
    m.g = k.number("g", 0.0, any_value, kFinite);
    m.h = k.number("h", 0.0, any_value, kFinite);
    m.k = k.number("k", 0.0, any_value, kFinite);
    m.L = k.number("L_deg", 0.0, any_value, std::string(kFinite) + " (deg)") * rad_per_deg;
    const double e = std::hypot(m.f, m.g);
    if (!(e < 1.0))
      k.fail(m.f != 0.0 ? "f" : "g", "e = sqrt(f^2 + g^2) = " + number_text(e) + " must be < 1 (an ellipse)");
    if (!(m.p_km / (1.0 + e) > re))
      k.fail("p_km", "the periapsis radius p / (1 + e) = " + number_text(m.p_km / (1.0 + e)) +
                         " km must be above the body's radius re_km = " + re_text + " km");
    c.state = mee_to_cartesian(m, mu);
    c.elements = mee_to_keplerian(m);
  } else {
    const std::string valid = "must be an array of 6 finite numbers [x, y, z (km), vx, vy, vz (km/s)]";
    const std::vector<double> v = top.numbers(form, valid, finite);
    if (v.size() != 6) top.fail(form, valid);
    c.state = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    try {
      validate_state("state", c.state);
    } catch (const InputError& e) {
      top.fail(form, e.field() + " = " + e.value() + ": " + e.valid());
    }
    if (!(norm(c.state.r_km) > re))
      top.fail(form, "|r| = " + number_text(norm(c.state.r_km)) +
                         " km must be above the body's radius re_km = " + re_text + " km");
    c.elements = cartesian_to_keplerian(c.state, mu);
    if (!(c.elements.e < 1.0))
      top.fail(form, "the orbit must be an ellipse: e = " + number_text(c.elements.e) +
                         " (mu_km3_s2 = " + number_text(mu) + ")");
  }
}

void read_spacecraft(const Table& top, BatchCaseSpec& c, bool thrusting) {
  top.require_table("spacecraft", "must be a table: spacecraft = { mass_kg = ..., dry_mass_kg = ... }");
  const Table s = top.sub("spacecraft");
  c.mass_kg = s.number("mass_kg", required, positive, kPositive);
  const std::string m = number_text(c.mass_kg);
  if (thrusting)
    c.dry_mass_kg = s.number(
        "dry_mass_kg", required, [&](double d) { return d > 0.0 && d < c.mass_kg; },
        "must be a number > 0 and < mass_kg = " + m);
  else
    c.dry_mass_kg = s.number(
        "dry_mass_kg", 0.0, [&](double d) { return d >= 0.0 && d < c.mass_kg; },
        "must be a number >= 0 and < mass_kg = " + m);
}

void read_thruster(const Table& top, BatchCaseSpec& c) {
  top.require_table("thruster", "must be a table: thruster = { thrust_n = ..., isp_s = ... } (the law thrusts)");
  Table t = top.sub("thruster");
  t.hide_defaults_if_own_has({"isp_s", "mdot_kg_s"}, {"isp_s", "mdot_kg_s"});
  c.thrust_n = t.number("thrust_n", required, positive, kPositive);
  if (t.has("isp_s") && t.has("mdot_kg_s")) t.fail("mdot_kg_s", "give either isp_s or mdot_kg_s, not both");
  if (t.has("mdot_kg_s")) {
    c.mdot_kg_s = t.number("mdot_kg_s", required, positive, kPositive);
    c.exhaust_velocity_m_s = c.thrust_n / c.mdot_kg_s;
  } else {
    const double isp = t.number("isp_s", required, positive, std::string(kPositive) + " (or give mdot_kg_s)");
    c.mdot_kg_s = c.thrust_n / (isp * g0_m_s2);
    c.exhaust_velocity_m_s = isp * g0_m_s2;
  }
}

void read_scheme(const Table& top, BatchCaseSpec& c) {
  c.scheme = top.choice("scheme", "held", {"held", "adaptive"}) == "held" ? BatchScheme::held : BatchScheme::adaptive;
  ode::Settings& st = c.settings;
  const double step_deg = top.number(
      "hold_step_deg", 2.5, [](double v) { return v >= 1e-4 && v <= 11.45; }, "must be a number in [1e-4, 11.45] deg");
  st.hold_step_rad = step_deg * rad_per_deg;
  st.hold_direction = top.boolean("hold_direction", true);
  st.locate_switches = top.boolean("locate_switches", true);
  // the held scheme's error control (ode::Settings::hold_tol; 0: fixed segments) and the escape
  // radius (ode::Settings::escape_radius_km; 0: none, energy >= 0 still ends a case escaped)
  st.hold_tol = top.number(
      "hold_tol", 0.0, [](double v) { return v >= 0.0 && v <= 1e-2; },
      "must be a number in [0, 1e-2] (0: fixed segments; 1e-6 keeps the final mass within "
      "0.1 % of the adaptive scheme)");
  st.escape_radius_km = top.number("escape_radius_km", 0.0, non_negative, std::string(kNonNegative) + " (0: none)");
  st.rtol = top.number(
      "rtol", 1e-10, [](double v) { return v >= 1e-16 && v <= 1e-3; }, "must be a number in [1e-16, 1e-3]");
  st.atol = top.number("atol", 1e-10, positive, kPositive);
  st.max_steps = top.integer("max_steps", 2'000'000, 1, 1'000'000'000);
  if (c.scheme == BatchScheme::held && !(c.elements.i < pi)) {
    const std::string form = top.has("keplerian") ? "keplerian"
                             : top.has("mee")     ? "mee"
                             : top.has("start")   ? "start"
                                                  : "cartesian_km_km_s";
    top.fail(form,
             "i = 180 deg is the singularity of the held scheme's equinoctial elements: use scheme = \"adaptive\"");
  }
}

/// One case; `request` gets its reference, if any (resolved by the caller).
BatchCaseSpec read_case(const toml::table& own, std::size_t index, const toml::table* dflt, const std::string& file,
                        const std::string& note, ReferenceRequest& request) {
  const std::string path = "case[" + std::to_string(index) + "]";
  Table own_only(file, &own, path);
  own_only.set_note(note);
  check_keys(own_only, case_schema(true), "[[case]]");
  Table top(file, &own, path, dflt, "defaults");
  top.set_note(note);
  top.hide_defaults_if_own_has(kStateForms, kStateForms);
  BatchCaseSpec c;
  const std::string law = top.choice("law", required, Keys(kLawNames.begin(), kLawNames.end()));
  law_of_name(law, c.law);
  const bool thrusting = thrusts(c.law);
  // a law table of the case's own that its law does not use is a mistake (the defaults may hold both)
  for (const Schema& other : law_table_schema(LawTargets::table))
    if (own.get(other.key) && law != other.key)
      top.fail(other.key, "belongs to law = \"" + other.key + "\"; this case has law = \"" + law + "\"");

  const std::string epoch_valid = "must be an ISO 8601 UTC date and time, e.g. \"2022-01-20T06:15:00\"";
  c.epoch_utc = top.string("epoch_utc", std::string(), epoch_valid);
  if (top.has("epoch_utc")) {
    try {
      c.epoch_tt_s = iso8601_to_tt_s(c.epoch_utc);
    } catch (const InputError& e) {
      top.fail("epoch_utc", e.field() + " = " + e.value() + ": " + e.valid() + "; " + epoch_valid);
    }
  }
  read_forces(top, c);
  read_state(top, c);
  read_spacecraft(top, c, thrusting);
  if (thrusting) read_thruster(top, c);
  set_mu(c.law, c.mu_km3_s2());
  read_law_table(top, c.law, LawTargets::table, c.elements);
  read_scheme(top, c);

  c.duration_s = top.number("duration_s", required, positive, std::string(kPositive) + " (s; the time limit)");
  c.altitude_floor_km =
      top.number("altitude_floor_km", 0.0, non_negative, std::string(kNonNegative) + " (km above re_km)");
  c.record_every_s = top.number("record_every_s", 0.0, non_negative, std::string(kNonNegative) + " (0: no samples)");
  if (c.record_every_s > 0.0 && c.duration_s / c.record_every_s > 1e7)
    top.fail("record_every_s", "at most 10,000,000 samples per case: duration_s / record_every_s = " +
                                   number_text(c.duration_s / c.record_every_s));
  if (top.has("reference")) {
    request.name = top.string("reference", required, "must be the name of a recorded case");
    request.field = top.field("reference");
    request.node = top.get("reference");
    if (!(c.record_every_s > 0.0)) top.fail("reference", "a reference needs this case recorded: record_every_s > 0");
  }
  return c;
}

}  // namespace

BatchFile parse_batch_file(std::string_view toml_text, const std::string& file_name) {
  const toml::table doc = toml_reader::parse_document(toml_text, file_name);
  const std::string& f = file_name;
  for (auto&& [k, v] : doc)
    if (k.str() != "defaults" && k.str() != "case")
      throw InputError(f, std::string(k.str()), text_of(v),
                       "not a key of the top level, which takes: [defaults], [[case]]" + line_note(&v));
  const toml::table* dflt = nullptr;
  if (const toml::node* d = doc.get("defaults")) {
    if (!d->is_table()) throw InputError(f, "defaults", text_of(*d), "must be a table [defaults]" + line_note(d));
    dflt = d->as_table();
    check_keys(Table(f, dflt, "defaults"), case_schema(false), "[defaults]");
  }
  const toml::node* cn = doc.get("case");
  const toml::array* arr = cn ? cn->as_array() : nullptr;
  if (!arr || !arr->is_array_of_tables() || arr->empty())
    throw InputError(f, "case", cn ? text_of(*cn) : "missing",
                     "at least one [[case]] table (an array of tables: write [[case]], not [case])" + line_note(cn));

  BatchFile out;
  out.file = file_name;
  std::vector<ReferenceRequest> requests(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::table& own = *(*arr)[i].as_table();
    BatchCaseEntry e;
    e.index = i;
    e.name = "case-" + std::to_string(i);
    const std::string path = "case[" + std::to_string(i) + "]";
    try {
      if (const toml::node* n = own.get("name")) {
        const auto* s = n->as_string();
        if (!s || !valid_name(s->get()))
          throw InputError(f, path + ".name", text_of(*n), std::string(kNameValid) + line_note(n));
        e.name = s->get();
      }
      for (const BatchCaseEntry& before : out.cases)
        if (before.name == e.name)
          throw InputError(f, path + ".name", "\"" + e.name + "\"",
                           "case names must be unique; case[" + std::to_string(before.index) + "] has it already" +
                               line_note(own.get("name")));
      e.spec = read_case(own, i, dflt, f, " (case '" + e.name + "')", requests[i]);
    } catch (const InputError& err) {
      e.spec.reset();
      e.error = err;
    }
    out.cases.push_back(std::move(e));
  }
  // references, now that every case is known
  for (std::size_t i = 0; i < out.cases.size(); ++i) {
    BatchCaseEntry& e = out.cases[i];
    const ReferenceRequest& r = requests[i];
    if (!e.spec || r.name.empty()) continue;
    const std::string note = " (case '" + e.name + "')" + line_note(r.node);
    auto fail = [&](const std::string& valid) {
      e.error = InputError(f, r.field, "\"" + r.name + "\"", valid + note);
      e.spec.reset();
    };
    const auto it =
        std::find_if(out.cases.begin(), out.cases.end(), [&](const BatchCaseEntry& x) { return x.name == r.name; });
    if (it == out.cases.end()) {
      Keys names;
      for (const auto& x : out.cases) names.push_back(x.name);
      fail("must be the name of a case; the cases are: " + join(names));
    } else if (it->error && it->index != i) {
      fail("the reference case has an input error itself (" + it->error->field() + ")");
    } else if (!(it->spec->record_every_s > 0.0)) {
      fail("the reference case must be recorded (record_every_s > 0)");
    } else if (it->spec->epoch_tt_s != e.spec->epoch_tt_s) {
      fail("the reference case must have the same epoch_utc (sample times are s from the epoch)");
    } else {
      e.spec->reference = it->index;
    }
  }
  // a case whose reference failed above (its own reference, say) cannot be compared with it
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < out.cases.size(); ++i) {
      BatchCaseEntry& e = out.cases[i];
      if (!e.spec || !e.spec->reference || !out.cases[*e.spec->reference].error) continue;
      const ReferenceRequest& r = requests[i];
      e.error =
          InputError(f, r.field, "\"" + r.name + "\"",
                     "the reference case has an input error itself (" + out.cases[*e.spec->reference].error->field() +
                         ") (case '" + e.name + "')" + line_note(r.node));
      e.spec.reset();
      changed = true;
    }
  }
  return out;
}

BatchFile load_batch_file(const std::string& path) { return parse_batch_file(toml_reader::read_text_file(path), path); }

std::string prototype_key(const BatchCaseSpec& c) {
  std::string k =
      fmt::format("law={};forces={};epoch={};floor={};record={};scheme={};max_steps={}", law_name(c.law), c.forces_key,
                  c.epoch_tt_s, c.altitude_floor_km, c.record_every_s, to_string(c.scheme), c.settings.max_steps);
  k += fmt::format(";escape={}", c.settings.escape_radius_km);
  const ode::Settings& s = c.settings;
  if (c.scheme == BatchScheme::held)
    k += fmt::format(";step={};substeps={};direction={};locate={};hold_tol={}", s.hold_step_rad, s.hold_substeps,
                     s.hold_direction, s.locate_switches, s.hold_tol);
  else
    k += fmt::format(";rtol={};atol={}", s.rtol, s.atol);
  if (const auto* qs = std::get_if<QLawSpec>(&c.law)) {
    const QLawConfig& q = qs->config;
    // weights and thresholds are per lane (GuidedSystem::set_law_lane): only which are on counts
    std::string on;
    for (double w : q.weights) on += w > 0.0 ? '1' : '0';
    k += fmt::format(
        ";target={},{},{},{},{};w_on={};tol={};shaping={},{},{},{},{},{},{};coast_on={},{},{};conv={};hk={}",
        q.target.a_km, q.target.f, q.target.g, q.target.h, q.target.k, on, fmt::join(q.tolerances, ","), q.shaping.m,
        q.shaping.n, q.shaping.r, q.shaping.b, q.shaping.k, q.shaping.w_p, q.shaping.rp_min_km,
        q.coasting.eta_abs > 0.0, q.coasting.eta_rel > 0.0, q.coasting.samples, static_cast<int>(q.convergence),
        q.exact_hk_max);
  } else if (const auto* ds = std::get_if<DagSpec>(&c.law)) {
    // weights, thresholds and the start (initial elements) are per lane: only whether any
    // threshold is on counts
    const DagParams& p = ds->params;
    bool any_threshold = false;
    for (const DagTarget* t : {&p.a_km, &p.e, &p.i_rad, &p.raan_rad, &p.argp_rad}) {
      k += t->on ? fmt::format(";t={},{}", t->value, t->tol) : std::string(";t=off");
      any_threshold = any_threshold || (t->on && t->eta_min > 0.0);
    }
    k += fmt::format(";thresholds={}", any_threshold);
    k += fmt::format(";blend={};band={};reg={};beta={}", static_cast<int>(p.blend), p.hold_band, p.phase_reg,
                     p.blend_eta_min);
  } else if (const auto* ks = std::get_if<KlueverSpec>(&c.law)) {
    // no per-lane parameters: the whole configuration
    const KlueverParams& p = ks->params;
    for (const KlueverTarget* t : {&p.a_km, &p.e, &p.i_rad})
      k += t->on ? fmt::format(";t={},{},{}", t->value, t->tol, t->weight) : std::string(";t=off");
    k += fmt::format(";band={}", p.hold_band);
  } else if (const auto* cs = std::get_if<QLawKeplerianSpec>(&c.law)) {
    // no per-lane parameters: the whole configuration
    const QLawKeplerianConfig& q = cs->config;
    k += fmt::format(
        ";target={},{},{},{},{};w={};tol={};shaping={},{},{},{},{},{},{};coast={},{},{};conv={};floors={},{}",
        q.target.a_km, q.target.e, q.target.i, q.target.raan, q.target.argp, fmt::join(q.weights, ","),
        fmt::join(q.tolerances, ","), q.shaping.m, q.shaping.n, q.shaping.r, q.shaping.b, q.shaping.k, q.shaping.w_p,
        q.shaping.rp_min_km, q.coasting.eta_abs, q.coasting.eta_rel, q.coasting.samples,
        static_cast<int>(q.convergence), q.e_floor, q.sin_i_floor);
  }
  return k;
}

}  // namespace lotus::studies
