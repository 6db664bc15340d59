#include "studies/pareto/pareto_journal.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <stdexcept>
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

void put_leg(ByteWriter& w, const ParetoLeg& l) {
  for (double v : {l.eta_min, l.w_a, l.w_e, l.w_i, l.thrust_n, l.start_delay_days, l.tof_days, l.leg_days,
                   l.propellant_kg, l.dv_m_s, l.plane_error_deg, l.t_end_s})
    w.f64(v);
  for (double v : {l.final_state.r_km.x, l.final_state.r_km.y, l.final_state.r_km.z, l.final_state.v_km_s.x,
                   l.final_state.v_km_s.y, l.final_state.v_km_s.z})
    w.f64(v);
  w.str(l.outcome);
  w.u64(l.generation);
}

ParetoLeg get_leg(ByteReader& r) {
  ParetoLeg l;
  for (double* v : {&l.eta_min, &l.w_a, &l.w_e, &l.w_i, &l.thrust_n, &l.start_delay_days, &l.tof_days, &l.leg_days,
                    &l.propellant_kg, &l.dv_m_s, &l.plane_error_deg, &l.t_end_s})
    *v = r.f64();
  for (double* v : {&l.final_state.r_km.x, &l.final_state.r_km.y, &l.final_state.r_km.z, &l.final_state.v_km_s.x,
                    &l.final_state.v_km_s.y, &l.final_state.v_km_s.z})
    *v = r.f64();
  l.outcome = r.str();
  l.generation = r.u64();
  return l;
}

/// Bit for bit (NaN included): the replay must ask for exactly the stored decision vectors.
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

[[noreturn]] void diverged(const std::string& label, const std::string& what) {
  throw std::runtime_error(fmt::format(
      "results store: the stored '{}' was flown for other decision vectors than this run asks for ({}); the "
      "run diverged from the stored one: start again with --overwrite",
      label, what));
}

}  // namespace

std::map<std::string, std::string> pareto_store_meta(const ParetoOptions& opt) {
  toml::table doc;
  try {
    doc = toml::parse_file(opt.file);
  } catch (const std::exception& e) {
    throw InputError(opt.file, "file", opt.file, std::string("a readable TOML scenario (") + e.what() + ")");
  }
  const Scenario sc = load_scenario(opt.file);
  const std::string forces = opt.forces.value_or(sc.propagator.forces);
  const bool with_tle = sc.chaser.orbit.tle_line1.has_value() || sc.target.orbit.tle_line1.has_value();
  std::map<std::string, std::string> m;
  m["command"] = "pareto";
  m["store_format"] = "journal 1";
  m["version"] = std::string(version());
  m["git"] = std::string(build_info().git_hash) + (build_info().git_dirty == "true" ? "+dirty" : "");
  for (const DataFileHash& h : data_file_hashes(data_files_of_preset(forces, with_tle))) m["data." + h.name] = h.sha256;
  m["input"] = sha256_hex(canonical_toml(doc));
  std::string laws;
  for (const std::string& l : opt.laws) laws += (laws.empty() ? "" : ",") + l;
  // every option that changes a result (the hypervolume reference changes summary.json)
  m["options"] = fmt::format(
      "forces={} laws={} population={} generations={} seed={} eps_points={} eps_evaluations={} hv_reference={:a},{:a} "
      "qlaw_node={} thrust_n={} start_delay_days={}",
      opt.forces.value_or("(scenario)"), laws, opt.population, opt.generations, opt.seed, opt.eps_points,
      opt.eps_max_evaluations, opt.hv_reference[0], opt.hv_reference[1], opt.qlaw_node, opt.thrust_n,
      opt.start_delay_days);
  return m;
}

std::string encode_generation(const std::vector<double>& xs, const std::vector<ParetoLeg>& legs) {
  ByteWriter w;
  w.u64(xs.size());
  for (double v : xs) w.f64(v);
  w.u64(legs.size());
  for (const ParetoLeg& l : legs) put_leg(w, l);
  return w.bytes();
}

std::vector<ParetoLeg> decode_generation(const std::string& payload, const std::vector<double>& xs,
                                         const std::string& label) {
  ByteReader r(payload);
  const std::size_t n = r.u64();
  if (n != xs.size()) diverged(label, fmt::format("{} values stored, {} asked", n, xs.size()));
  for (std::size_t i = 0; i < n; ++i)
    if (!same_bits(r.f64(), xs[i])) diverged(label, fmt::format("value {} differs", i));
  std::vector<ParetoLeg> legs(r.u64());
  for (ParetoLeg& l : legs) l = get_leg(r);
  return legs;
}

std::string encode_eps_round(const std::vector<EpsRoundEntry>& requests, const std::vector<ParetoLeg>& legs) {
  ByteWriter w;
  w.u64(requests.size());
  for (std::size_t k = 0; k < requests.size(); ++k) {
    w.u64(requests[k].task);
    w.u64(requests[k].x.size());
    for (double v : requests[k].x) w.f64(v);
    put_leg(w, legs[k]);
  }
  return w.bytes();
}

std::vector<ParetoLeg> decode_eps_round(const std::string& payload, const std::vector<EpsRoundEntry>& requests,
                                        const std::string& label) {
  ByteReader r(payload);
  const std::size_t n = r.u64();
  if (n != requests.size()) diverged(label, fmt::format("{} requests stored, {} asked", n, requests.size()));
  std::vector<ParetoLeg> legs(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (r.u64() != requests[k].task) diverged(label, fmt::format("request {} is another search's", k));
    const std::size_t m = r.u64();
    if (m != requests[k].x.size()) diverged(label, fmt::format("request {} has {} values", k, m));
    for (std::size_t j = 0; j < m; ++j)
      if (!same_bits(r.f64(), requests[k].x[j])) diverged(label, fmt::format("request {} value {} differs", k, j));
    legs[k] = get_leg(r);
  }
  return legs;
}

}  // namespace lotus::studies
