#include "studies/mission/mission_checkpoint.hpp"

#include <toml++/toml.h>

#include "core/errors/input_error.hpp"
#include "core/version/version.hpp"
#include "studies/output/build_info.hpp"
#include "studies/output/sha256.hpp"
#include "studies/scenario/scenario_file.hpp"
#include "studies/store/case_key.hpp"
#include "studies/store/journal.hpp"

namespace lotus::studies {

namespace {

void put(ByteWriter& w, const Vec3<double>& v) {
  w.f64(v.x);
  w.f64(v.y);
  w.f64(v.z);
}
Vec3<double> get_vec(ByteReader& r) {
  Vec3<double> v;
  v.x = r.f64();
  v.y = r.f64();
  v.z = r.f64();
  return v;
}
void put(ByteWriter& w, const CartesianState<double>& s) {
  put(w, s.r_km);
  put(w, s.v_km_s);
}
CartesianState<double> get_state(ByteReader& r) {
  CartesianState<double> s;
  s.r_km = get_vec(r);
  s.v_km_s = get_vec(r);
  return s;
}
void put(ByteWriter& w, const Keplerian<double>& k) {
  for (double v : {k.a_km, k.e, k.i, k.raan, k.argp, k.ta}) w.f64(v);
}
Keplerian<double> get_kep(ByteReader& r) {
  Keplerian<double> k;
  for (double* v : {&k.a_km, &k.e, &k.i, &k.raan, &k.argp, &k.ta}) *v = r.f64();
  return k;
}
void put(ByteWriter& w, const RelativeState<double>& s) {
  put(w, s.pos_ric);
  put(w, s.vel_ric);
}
RelativeState<double> get_rel(ByteReader& r) {
  RelativeState<double> s;
  s.pos_ric = get_vec(r);
  s.vel_ric = get_vec(r);
  return s;
}
void put(ByteWriter& w, const Body& b) {
  w.f64(b.t_s);
  put(w, b.s);
  w.f64(b.mass_kg);
}
Body get_body(ByteReader& r) {
  Body b;
  b.t_s = r.f64();
  b.s = get_state(r);
  b.mass_kg = r.f64();
  return b;
}

void put(ByteWriter& w, const PhaseResult& p) {
  w.str(p.name);
  w.str(p.kind);
  w.str(p.method);
  w.f64(p.t_start_s);
  w.f64(p.t_end_s);
  w.u64(p.burns.size());
  for (const BurnRecord& b : p.burns) {
    w.str(b.label);
    w.f64(b.t_s);
    put(w, b.dv_ric_m_s);
    put(w, b.dv_eci_m_s);
    put(w, b.dv_vnc_m_s);
    w.f64(b.dv_m_s);
    w.f64(b.propellant_kg);
    w.f64(b.burn_s);
  }
  w.f64(p.dv_m_s);
  w.f64(p.propellant_kg);
  w.f64(p.mass_end_kg);
  put(w, p.final_state);
  put(w, p.final_elements);
  w.u64(p.final_relative ? 1 : 0);
  if (p.final_relative) put(w, *p.final_relative);
  w.str(p.outcome);
  w.u64(p.notes.size());
  for (const std::string& n : p.notes) w.str(n);
  w.f64(p.reentry_s);
}
PhaseResult get_phase(ByteReader& r) {
  PhaseResult p;
  p.name = r.str();
  p.kind = r.str();
  p.method = r.str();
  p.t_start_s = r.f64();
  p.t_end_s = r.f64();
  p.burns.resize(r.u64());
  for (BurnRecord& b : p.burns) {
    b.label = r.str();
    b.t_s = r.f64();
    b.dv_ric_m_s = get_vec(r);
    b.dv_eci_m_s = get_vec(r);
    b.dv_vnc_m_s = get_vec(r);
    b.dv_m_s = r.f64();
    b.propellant_kg = r.f64();
    b.burn_s = r.f64();
  }
  p.dv_m_s = r.f64();
  p.propellant_kg = r.f64();
  p.mass_end_kg = r.f64();
  p.final_state = get_state(r);
  p.final_elements = get_kep(r);
  if (r.u64() != 0) p.final_relative = get_rel(r);
  p.outcome = r.str();
  p.notes.resize(r.u64());
  for (std::string& n : p.notes) n = r.str();
  p.reentry_s = r.f64();
  return p;
}

void put(ByteWriter& w, const HistoryRow& h) {
  w.f64(h.t_s);
  w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(h.phase)));
  put(w, h.chaser);
  put(w, h.chaser_elements);
  w.f64(h.mass_kg);
  w.u64(h.has_target ? 1 : 0);
  put(w, h.target);
  put(w, h.relative);
  w.f64(h.alpha_rad);
  w.f64(h.beta_rad);
  w.f64(h.throttle);
}
HistoryRow get_row(ByteReader& r) {
  HistoryRow h;
  h.t_s = r.f64();
  h.phase = static_cast<int>(static_cast<std::int64_t>(r.u64()));
  h.chaser = get_state(r);
  h.chaser_elements = get_kep(r);
  h.mass_kg = r.f64();
  h.has_target = r.u64() != 0;
  h.target = get_state(r);
  h.relative = get_rel(r);
  h.alpha_rad = r.f64();
  h.beta_rad = r.f64();
  h.throttle = r.f64();
  return h;
}

}  // namespace

std::string encode_checkpoint(const MissionCheckpoint& c) {
  ByteWriter w;
  put(w, c.phase);
  w.u64(c.history.size());
  for (const HistoryRow& h : c.history) put(w, h);
  w.u64(c.alternatives.size());
  for (const PhaseResult& p : c.alternatives) put(w, p);
  put(w, c.body);
  put(w, c.hold_aim);
  w.u64(c.joined ? 1 : 0);
  w.u64(c.at_capture ? 1 : 0);
  if (c.at_capture) put(w, *c.at_capture);
  return w.bytes();
}

MissionCheckpoint decode_checkpoint(const std::string& payload) {
  ByteReader r(payload);
  MissionCheckpoint c;
  c.phase = get_phase(r);
  c.history.resize(r.u64());
  for (HistoryRow& h : c.history) h = get_row(r);
  c.alternatives.resize(r.u64());
  for (PhaseResult& p : c.alternatives) p = get_phase(r);
  c.body = get_body(r);
  c.hold_aim = get_vec(r);
  c.joined = r.u64() != 0;
  if (r.u64() != 0) c.at_capture = get_body(r);
  if (!r.done()) throw std::runtime_error("results store: a phase record with bytes left over");
  return c;
}

std::map<std::string, std::string> run_store_meta(const std::string& file, const std::optional<std::string>& forces,
                                                  bool alternatives) {
  toml::table doc;
  try {
    doc = toml::parse_file(file);
  } catch (const std::exception& e) {
    throw InputError(file, "file", file, std::string("a readable TOML scenario (") + e.what() + ")");
  }
  const Scenario sc = load_scenario(file);
  const std::string preset = forces.value_or(sc.propagator.forces);
  const bool with_tle = sc.chaser.orbit.tle_line1.has_value() || sc.target.orbit.tle_line1.has_value();
  std::map<std::string, std::string> m;
  m["command"] = "run";
  m["store_format"] = "journal 1";
  m["version"] = std::string(version());
  m["git"] = std::string(build_info().git_hash) + (build_info().git_dirty == "true" ? "+dirty" : "");
  for (const DataFileHash& h : data_file_hashes(data_files_of_preset(preset, with_tle))) m["data." + h.name] = h.sha256;
  m["input"] = sha256_hex(canonical_toml(doc));
  m["options"] = "forces=" + forces.value_or("(scenario)") + " alternatives=" + (alternatives ? "true" : "false");
  return m;
}

}  // namespace lotus::studies
