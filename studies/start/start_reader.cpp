#include "studies/start/start_reader.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/frames/earth_orientation.hpp"
#include "core/sgp4/tle.hpp"
#include "core/sgp4/tle_gcrf.hpp"
#include "studies/forces/presets.hpp"

namespace lotus::studies {

namespace {

using namespace toml_reader;
using toml_text::number_text;

const Keys kElementKeys = {"a_km", "e", "i_deg", "raan_deg", "argp_deg", "ta_deg"};
const Keys kCartesianKeys = {"r_km", "v_km_s", "frame"};
const Keys kTleKeys = {"tle_line1", "tle_line2"};
constexpr const char* kForms =
    "give exactly one of: the elements (a_km, e, i_deg, raan_deg, argp_deg, ta_deg), a Cartesian state (r_km, "
    "v_km_s, frame) or a TLE (tle_line1 + tle_line2)";

double wrap_360(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w < 0.0) w += 360.0;
  return w >= 360.0 ? 0.0 : w;  // -1e-17 + 360 rounds to 360
}

std::string a_valid(const StartBody& b) {
  std::string v = "must be a number > " + number_text(b.re_km) + " km (" + b.re_words + ")";
  if (std::isfinite(b.max_a_km))
    v += " and <= " + number_text(b.max_a_km) + " km" + (b.max_a_words.empty() ? "" : " (" + b.max_a_words + ")");
  return v;
}

std::array<double, 3> vector3(const Table& t, const std::string& key, const std::string& unit) {
  const std::string valid = "must be an array of 3 finite numbers [x, y, z] (" + unit + ")";
  const std::vector<double> v = t.numbers(key, valid, finite);
  if (v.size() != 3) t.fail(key, valid + ", not " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

}  // namespace

const Keys& start_keys() {
  static const Keys keys = [] {
    Keys k = kElementKeys;
    k.insert(k.end(), kCartesianKeys.begin(), kCartesianKeys.end());
    k.insert(k.end(), kTleKeys.begin(), kTleKeys.end());
    return k;
  }();
  return keys;
}

std::string start_form(const OrbitSpec& o) { return o.is_tle() ? "tle" : o.is_cartesian() ? "cartesian" : "elements"; }

OrbitSpec read_start(const Table& t, const StartBody& body) {
  // Which forms the table gives (by any of their keys), in the order elements, cartesian, tle.
  const std::vector<std::pair<std::string, const Keys*>> forms = {
      {"elements", &kElementKeys}, {"cartesian", &kCartesianKeys}, {"tle", &kTleKeys}};
  std::vector<std::pair<std::string, std::string>> given;  // form, its first key found
  for (const auto& [name, keys] : forms)
    for (const auto& k : *keys)
      if (t.has(k)) {
        given.emplace_back(name, k);
        break;
      }
  if (given.size() > 1)
    t.fail(given[0].second, std::string(kForms) + ", not both " + given[0].second + " and " + given[1].second +
                                " (the " + given[0].first + " and the " + given[1].first + " form)");
  OrbitSpec o;
  const std::string form = given.empty() ? "elements" : given[0].first;
  if (given.empty()) t.fail("a_km", std::string(kForms));

  if (form == "tle") {
    o.tle_line1 = t.string("tle_line1", required, "must be the first line of a TLE (a string)");
    o.tle_line2 = t.string("tle_line2", required, "must be the second line of a TLE (a string)");
    try {
      sgp4::parse_tle(*o.tle_line1, *o.tle_line2, "TLE");
    } catch (const InputError& e) {
      // parse_tle's `where` ends with the line it failed on ("TLE, line 2").
      const bool second = e.where().size() >= 6 && e.where().ends_with("line 2");
      t.fail(second ? "tle_line2" : "tle_line1", e.field() + " = " + e.value() + ": " + e.valid());
    }
    return o;
  }

  if (form == "cartesian") {
    o.r_km = vector3(t, "r_km", "km");
    o.v_km_s = vector3(t, "v_km_s", "km/s");
    o.frame = t.choice("frame", std::string("gcrf"), {"gcrf", "teme"});
    const auto& r = *o.r_km;
    const auto& v = *o.v_km_s;
    const double rn = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (!(rn > body.re_km))
      t.fail("r_km", "|r| = " + number_text(rn) + " km must be above " + number_text(body.re_km) + " km (" +
                         body.re_words + ")");
    // The orbit must be an ellipse inside the bound on a (vis-viva: 1/a = 2/r - v^2/mu): the
    // mission's phases are orbits. The frame does not change |r| or |v|.
    const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    const double inv_a = 2.0 / rn - v2 / body.mu_km3_s2;
    if (!(inv_a > 0.0))
      t.fail("v_km_s", "|v| = " + number_text(std::sqrt(v2)) + " km/s is at or above the escape speed " +
                           number_text(std::sqrt(2.0 * body.mu_km3_s2 / rn)) + " km/s at |r| = " + number_text(rn) +
                           " km: the start must be an ellipse");
    if (std::isfinite(body.max_a_km) && 1.0 / inv_a > body.max_a_km)
      t.fail("v_km_s", "gives a = " + number_text(1.0 / inv_a) + " km; " + a_valid(body));
    return o;
  }

  o.a_km = t.number(
      "a_km", required, [&](double a) { return a > body.re_km && a <= body.max_a_km; }, a_valid(body));
  o.e = t.number(
      "e", required, [](double e) { return e >= 0.0 && e < 1.0; }, "must be a number in [0, 1)");
  if (!(o.a_km * (1.0 - o.e) > body.re_km))
    t.fail("a_km", "the perigee radius a (1 - e) = " + number_text(o.a_km * (1.0 - o.e)) +
                       " km must be above the surface (" + number_text(body.re_km) + " km, " + body.re_words + ")");
  o.i_deg = t.number(
      "i_deg", required, [](double i) { return i >= 0.0 && i <= 180.0; }, "must be a number in [0, 180] deg");
  o.raan_deg = wrap_360(t.number("raan_deg", 0.0, any_value, "must be a finite number (deg)"));
  o.argp_deg = wrap_360(t.number("argp_deg", 0.0, any_value, "must be a finite number (deg)"));
  o.ta_deg = wrap_360(t.number("ta_deg", 0.0, any_value, "must be a finite number (deg)"));
  return o;
}

CartesianState<double> start_state(const OrbitSpec& o, const std::string& file, const std::string& field,
                                   double epoch_tt_s, double mu_km3_s2) {
  if (o.is_tle()) {
    const sgp4::Tle tle = sgp4::parse_tle(*o.tle_line1, *o.tle_line2, file + ": " + field);
    const sgp4::Sgp4 prop(tle);
    const sgp4::GcrfState g = sgp4::state_gcrf(prop, epoch_tt_s, eop_table());
    if (!g.ok())
      throw InputError(file, field + ".tle_line1", *o.tle_line1,
                       fmt::format("an element set SGP4 can propagate to the epoch ({})", sgp4::describe(g.status)));
    return g.state;
  }
  if (o.is_cartesian()) {
    const auto& r = *o.r_km;
    const auto& v = *o.v_km_s;
    const CartesianState<double> s{{r[0], r[1], r[2]}, {v[0], v[1], v[2]}};
    if (o.frame == "gcrf") return s;
    // TEME -> GCRF: r_GCRF = P N ROT3(-eqeq) r_TEME (Vallado et al. 2006, sec. "TEME").
    const StateVector<double> g =
        teme_to_gcrf(epoch_tt_s, eop_table().at_tt(epoch_tt_s), StateVector<double>{s.r_km, s.v_km_s});
    return {g.r_km, g.v_km_s};
  }
  return keplerian_to_cartesian(Keplerian<double>{o.a_km, o.e, o.i_deg * rad_per_deg, o.raan_deg * rad_per_deg,
                                                  o.argp_deg * rad_per_deg, o.ta_deg * rad_per_deg},
                                mu_km3_s2);
}

}  // namespace lotus::studies
