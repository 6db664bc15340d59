#include "studies/batch/batch_command.hpp"

#include <fmt/format.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <map>
#include <set>
#include <toml++/toml.h>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/constants/constants.hpp"
#include "core/dynamics/guided_system.hpp"
#include "core/frames/ric.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/integrators/held_engine.hpp"
#include "core/math/lane.hpp"
#include "studies/batch/coast_law.hpp"
#include "studies/report/csv.hpp"
#include "core/version/version.hpp"
#include "studies/output/sha256.hpp"
#include "studies/output/build_info.hpp"
#include "studies/store/case_key.hpp"
#include "studies/store/study.hpp"
#include "studies/output/atomic_write.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/oem/oem.hpp"

namespace lotus::studies {

namespace {

constexpr const char* kWhere = "lotus batch";

/// A system set up as the case flies it: its forces, law, epoch, floor and propulsion (on every
/// lane; the loader sets each lane's own).
template <class T, class Law, Formulation F>
GuidedSystem<T, Law, F> system_of(const BatchCaseSpec& c, const Law& law) {
  GuidedSystem<T, Law, F> sys;
  sys.forces = c.forces;
  sys.law = law;
  sys.epoch_tt_s = c.epoch_tt_s;
  sys.altitude_floor_km = c.altitude_floor_km;
  sys.escape_radius_km = c.settings.escape_radius_km;  // the adaptive scheme's (the held one reads the settings)
  sys.thrust_n = T(c.thrust_n);
  sys.mdot_kg_s = T(c.mdot_kg_s);
  sys.dry_mass_kg = T(c.dry_mass_kg);
  return sys;
}

/// Flies the cases `idx` of one group (one prototype) in one batch::run call; laws[k] is case
/// idx[k]'s law, installed on its lane by set_law_lane where it differs in per-lane values only.
template <class Law, Formulation F, class Scheme>
void fly_group(const BatchFile& bf, const std::vector<std::size_t>& idx, const std::vector<Law>& laws, int threads,
               BatchRunResult& res) {
  using Sys = GuidedSystem<dvec, Law, F>;
  using Scalar = GuidedSystem<double, Law, F>;
  const BatchCaseSpec& c0 = *bf.cases[idx[0]].spec;
  const Sys proto = system_of<dvec, Law, F>(c0, laws[0]);
  std::vector<std::array<double, 7>> y0;
  y0.reserve(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const BatchCaseSpec& c = *bf.cases[idx[k]].spec;
    y0.push_back(system_of<double, Law, F>(c, laws[k]).initial_state(c.state, c.mass_kg));
  }
  const std::size_t n = idx.size();
  std::vector<batch::CaseResult<7>> out;
  const batch::BatchStats st =
      batch::run<Scheme>(n, proto,
                         [&](Sys& sys, int l, std::size_t k) {
                           const BatchCaseSpec& c = *bf.cases[idx[k]].spec;
                           set_lane(sys.thrust_n, l, c.thrust_n);
                           set_lane(sys.mdot_kg_s, l, c.mdot_kg_s);
                           set_lane(sys.dry_mass_kg, l, c.dry_mass_kg);
                           if constexpr (Sys::has_lane_params) sys.set_law_lane(l, laws[k]);
                           return batch::CaseStart<7>{0.0, y0[k], c.duration_s, c.exhaust_velocity_m_s};
                         },
                         c0.settings, out, {threads, 0, c0.record_every_s});
  res.stats.lane_steps += st.lane_steps;
  res.stats.idle_lane_steps += st.idle_lane_steps;
  for (std::size_t k = 0; k < n; ++k) {
    BatchCaseOutput& o = res.cases[idx[k]];
    const BatchCaseSpec& c = *bf.cases[idx[k]].spec;
    const Scalar sys = system_of<double, Law, F>(c, laws[k]);
    o.result = std::move(out[k]);
    o.status = std::string(to_string(o.result.outcome));
    o.final_state = sys.cartesian(o.result.y);
    o.final_elements = cartesian_to_keplerian(o.final_state, c.mu_km3_s2());
    if (!o.result.samples.empty()) o.samples = batch::sample_rows(sys, o.result.samples);
    o.result.samples.clear();
    o.result.samples.shrink_to_fit();
  }
}

/// law_of(spec): the case's law.
template <class LawOf>
void fly_scheme(const BatchFile& bf, const std::vector<std::size_t>& idx, LawOf&& law_of, int threads,
                BatchRunResult& res) {
  using Law = decltype(law_of(*bf.cases[idx[0]].spec));
  std::vector<Law> laws;
  laws.reserve(idx.size());
  for (std::size_t k : idx) laws.push_back(law_of(*bf.cases[k].spec));
  if (bf.cases[idx[0]].spec->scheme == BatchScheme::held)
    fly_group<Law, Formulation::mee, ode::HeldLongitude<ode::Rk4>>(bf, idx, laws, threads, res);
  else
    fly_group<Law, Formulation::cartesian, ode::Dop853>(bf, idx, laws, threads, res);
}

/// The reference's state at t from its sample rows: the row itself at a sample time, cubic Hermite
/// in position (and its derivative for the velocity) between two; none outside its span. The span's
/// ends are widened by 1e-12 (|t| + 1) s: the held scheme meets a time limit to that (its end may
/// be 3e-11 s short of 20,000 s), and two cases with the same duration must compare at their ends.
std::optional<CartesianState<double>> state_at(const std::vector<batch::SampleRow>& rows, double t) {
  if (rows.empty()) return std::nullopt;
  const double slack = 1e-12 * (std::abs(t) + 1.0);
  if (t < rows.front().t_s - slack || t > rows.back().t_s + slack) return std::nullopt;
  if (t <= rows.front().t_s) return rows.front().state;
  if (t >= rows.back().t_s) return rows.back().state;
  const auto it =
      std::lower_bound(rows.begin(), rows.end(), t, [](const batch::SampleRow& r, double x) { return r.t_s < x; });
  if (it->t_s == t || it == rows.begin()) return it->state;
  const batch::SampleRow& a = *(it - 1);
  const batch::SampleRow& b = *it;
  const double h = b.t_s - a.t_s;
  if (!(h > 0.0)) return b.state;
  const double s = (t - a.t_s) / h, s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
  CartesianState<double> c;
  c.r_km = h00 * a.state.r_km + (h10 * h) * a.state.v_km_s + h01 * b.state.r_km + (h11 * h) * b.state.v_km_s;
  c.v_km_s = (d00 / h) * a.state.r_km + d10 * a.state.v_km_s + (d01 / h) * b.state.r_km + d11 * b.state.v_km_s;
  return c;
}

std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

// Each file is built in memory and written atomically (studies/output/atomic_write.hpp): a full
// disk is an OutputError naming the file, never a 0-byte file and exit 0.
void write_cases_csv(const std::string& path, const BatchRunResult& r) {
  std::ostringstream f;
  f << "index,name,status,law,scheme,group,tof_s,propellant_kg,dv_m_s,steps,rejected,x_km,y_km,z_km,vx_km_s,vy_km_s,"
       "vz_km_s,a_km,e,i_deg,raan_deg,argp_deg,ta_deg,mass_kg\n";
  for (const BatchCaseOutput& o : r.cases) {
    f << o.index << "," << csv_field(o.name) << "," << csv_field(o.status);
    if (o.error) {
      f << std::string(21, ',') << "\n";
      continue;
    }
    const auto& s = o.final_state;
    const auto& k = o.final_elements;
    f << "," << o.law << "," << o.scheme << "," << o.group << "," << num(o.result.tof_s) << ","
      << num(o.result.propellant_kg) << "," << num(o.result.dv_m_s) << "," << o.result.steps << ","
      << o.result.rejected;
    for (double v : {s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z, k.a_km, k.e, k.i * deg_per_rad,
                     k.raan * deg_per_rad, k.argp * deg_per_rad, k.ta * deg_per_rad, o.result.y[6]})
      f << "," << num(v);
    f << "\n";
  }
  write_file_atomic(path, f.str());
}

void write_samples_csv(const std::string& path, const BatchCaseOutput& o, bool with_ric) {
  std::ostringstream f;
  f << "t_s,x_km,y_km,z_km,vx_km_s,vy_km_s,vz_km_s,a_km,e,i_deg,raan_deg,argp_deg,ta_deg,mass_kg,alpha_deg,beta_deg,"
       "throttle";
  if (with_ric) f << ",ric_r_km,ric_i_km,ric_c_km,ric_vr_km_s,ric_vi_km_s,ric_vc_km_s";
  f << "\n";
  for (const batch::SampleRow& r : o.samples) {
    const auto& s = r.state;
    const auto& k = r.elements;
    f << num(r.t_s);
    for (double v : {s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z, k.a_km, k.e, k.i * deg_per_rad,
                     k.raan * deg_per_rad, k.argp * deg_per_rad, k.ta * deg_per_rad, r.mass_kg,
                     r.alpha_rad * deg_per_rad, r.beta_rad * deg_per_rad, r.throttle})
      f << "," << num(v);
    if (with_ric) {
      if (r.ric) {
        for (double v : {r.ric->pos_ric.x, r.ric->pos_ric.y, r.ric->pos_ric.z, r.ric->vel_ric.x, r.ric->vel_ric.y,
                         r.ric->vel_ric.z})
          f << "," << num(v);
      } else {
        f << ",,,,,,";
      }
    }
    f << "\n";
  }
  write_file_atomic(path, f.str());
}

}  // namespace

namespace {

/// The batch-engine groups of the file's valid cases (by prototype_key, in order of first
/// appearance) and every case's row fields known before flying (index, name, status of an input
/// error, law, scheme, group).
struct Grouping {
  std::vector<std::vector<std::size_t>> groups;
  std::vector<BatchCaseOutput> cases;
};

Grouping group_cases(const BatchFile& bf) {
  Grouping g;
  g.cases.resize(bf.cases.size());
  std::map<std::string, std::size_t> group_of;
  for (std::size_t i = 0; i < bf.cases.size(); ++i) {
    const BatchCaseEntry& e = bf.cases[i];
    BatchCaseOutput& o = g.cases[i];
    o.index = i;
    o.name = e.name;
    if (!e.spec) {
      o.error = e.error;
      o.status = "input_error: " + std::string(e.error ? e.error->what() : "unknown");
      continue;
    }
    o.law = std::string(law_name(e.spec->law));
    o.scheme = std::string(to_string(e.spec->scheme));
    const auto [it, fresh] = group_of.emplace(prototype_key(*e.spec), g.groups.size());
    if (fresh) g.groups.emplace_back();
    g.groups[it->second].push_back(i);
    o.group = it->second;
  }
  return g;
}

/// Flies the valid cases `which` (each group's members among them in one batch-engine call) into
/// res.cases (sized to the file). A lane's result does not depend on the other lanes, so flying
/// a subset gives each case the result the whole file gives it.
void fly_cases(const BatchFile& bf, const Grouping& g, const std::vector<std::size_t>& which, int threads,
               BatchRunResult& res) {
  std::vector<std::vector<std::size_t>> sub(g.groups.size());
  for (std::size_t i : which)
    if (bf.cases[i].spec) sub[g.cases[i].group].push_back(i);
  for (const std::vector<std::size_t>& idx : sub) {
    if (idx.empty()) continue;
    const BatchCaseSpec& c = *bf.cases[idx[0]].spec;
    // the law by the spec's alternative (studies/legs/law_spec.hpp core_law: what core flies)
    std::visit(
        [&]<class S>(const S&) {
          fly_scheme(
              bf, idx, [](const BatchCaseSpec& x) { return core_law(std::get<S>(x.law)); }, threads, res);
        },
        c.law);
  }
}

/// RIC of each recorded case against its reference's rows (flown by now).
void add_ric(const std::vector<std::optional<std::size_t>>& reference, std::vector<BatchCaseOutput>& cases) {
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (!reference[i]) continue;
    const std::vector<batch::SampleRow>& ref = cases[*reference[i]].samples;
    for (batch::SampleRow& r : cases[i].samples) {
      const std::optional<CartesianState<double>> c = state_at(ref, r.t_s);
      if (c) r.ric = relative_ric(c->r_km, c->v_km_s, r.state.r_km, r.state.v_km_s);
    }
  }
}

std::vector<std::optional<std::size_t>> references_of(const BatchFile& bf) {
  std::vector<std::optional<std::size_t>> r(bf.cases.size());
  for (std::size_t i = 0; i < bf.cases.size(); ++i)
    if (bf.cases[i].spec) r[i] = bf.cases[i].spec->reference;
  return r;
}

// ---- a case in the results store (studies/store/results_store.hpp) ------------------------------
// JSON: every value the writers use, doubles in nlohmann's shortest round-trip form (read back
// bit for bit; a value that is not finite is null and comes back as NaN, which the writers leave
// empty as they do any non-finite value). The samples carry no RIC: it is computed from the
// reference's stored samples when the outputs are written.

nlohmann::json dbl(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double dbl_of(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

std::string encode_case(const BatchCaseOutput& o, const std::optional<std::size_t>& reference) {
  nlohmann::json j;
  j["name"] = o.name;
  j["status"] = o.status;
  if (o.error) j["error"] = {o.error->where(), o.error->field(), o.error->value(), o.error->valid()};
  j["law"] = o.law;
  j["scheme"] = o.scheme;
  j["group"] = o.group;
  j["reference"] = reference ? nlohmann::json(*reference) : nlohmann::json(nullptr);
  if (!o.error) {
    const auto& s = o.final_state;
    const auto& k = o.final_elements;
    j["result"] = {dbl(o.result.tof_s), dbl(o.result.propellant_kg), dbl(o.result.dv_m_s),
                   o.result.steps,      o.result.rejected,           dbl(o.result.y[6])};
    j["final"] = {dbl(s.r_km.x), dbl(s.r_km.y), dbl(s.r_km.z), dbl(s.v_km_s.x), dbl(s.v_km_s.y), dbl(s.v_km_s.z),
                  dbl(k.a_km),   dbl(k.e),      dbl(k.i),      dbl(k.raan),     dbl(k.argp),     dbl(k.ta)};
    nlohmann::json rows = nlohmann::json::array();
    for (const batch::SampleRow& r : o.samples) {
      const auto& rs = r.state;
      const auto& re = r.elements;
      rows.push_back({dbl(r.t_s), dbl(rs.r_km.x), dbl(rs.r_km.y), dbl(rs.r_km.z), dbl(rs.v_km_s.x), dbl(rs.v_km_s.y),
                      dbl(rs.v_km_s.z), dbl(re.a_km), dbl(re.e), dbl(re.i), dbl(re.raan), dbl(re.argp), dbl(re.ta),
                      dbl(r.mass_kg), dbl(r.alpha_rad), dbl(r.beta_rad), dbl(r.throttle)});
    }
    j["samples"] = rows;
  }
  // Flag line first (run_study counts failures by it): an input error is the case's failure.
  return std::string(o.error ? "0" : "1") + "\n" + j.dump();
}

BatchCaseOutput decode_case(const StoredCase& c, std::optional<std::size_t>& reference) {
  const nlohmann::json j = nlohmann::json::parse(std::string_view(c.payload).substr(2));
  BatchCaseOutput o;
  o.index = c.index;
  o.name = j.at("name").get<std::string>();
  o.status = j.at("status").get<std::string>();
  if (j.contains("error")) {
    const auto& e = j["error"];
    o.error =
        InputError(e[0].get<std::string>(), e[1].get<std::string>(), e[2].get<std::string>(), e[3].get<std::string>());
  }
  o.law = j.at("law").get<std::string>();
  o.scheme = j.at("scheme").get<std::string>();
  o.group = j.at("group").get<std::size_t>();
  if (!j.at("reference").is_null()) reference = j["reference"].get<std::size_t>();
  if (!o.error) {
    const auto& r = j.at("result");
    o.result.tof_s = dbl_of(r[0]);
    o.result.propellant_kg = dbl_of(r[1]);
    o.result.dv_m_s = dbl_of(r[2]);
    o.result.steps = r[3].get<long>();
    o.result.rejected = r[4].get<long>();
    o.result.y[6] = dbl_of(r[5]);
    const auto& f = j.at("final");
    o.final_state.r_km = {dbl_of(f[0]), dbl_of(f[1]), dbl_of(f[2])};
    o.final_state.v_km_s = {dbl_of(f[3]), dbl_of(f[4]), dbl_of(f[5])};
    o.final_elements = {dbl_of(f[6]), dbl_of(f[7]), dbl_of(f[8]), dbl_of(f[9]), dbl_of(f[10]), dbl_of(f[11])};
    for (const auto& x : j.at("samples")) {
      batch::SampleRow r;
      r.t_s = dbl_of(x[0]);
      r.state.r_km = {dbl_of(x[1]), dbl_of(x[2]), dbl_of(x[3])};
      r.state.v_km_s = {dbl_of(x[4]), dbl_of(x[5]), dbl_of(x[6])};
      r.elements = {dbl_of(x[7]), dbl_of(x[8]), dbl_of(x[9]), dbl_of(x[10]), dbl_of(x[11]), dbl_of(x[12])};
      r.mass_kg = dbl_of(x[13]);
      r.alpha_rad = dbl_of(x[14]);
      r.beta_rad = dbl_of(x[15]);
      r.throttle = dbl_of(x[16]);
      o.samples.push_back(r);
    }
  }
  return o;
}

// ---- --oem: the recorded cases as CCSDS OEM 3.0 (studies/oem/) ------------------------------------

/// An OEM needs an absolute epoch and Earth-centred km and s: every recorded case must have an
/// epoch_utc and a forces preset (a {mu_km3_s2, re_km} point mass may be in canonical units).
void check_oem_cases(const BatchFile& bf, const std::string& file) {
  for (std::size_t i = 0; i < bf.cases.size(); ++i) {
    const BatchCaseEntry& e = bf.cases[i];
    if (!e.spec || e.spec->record_every_s <= 0.0) continue;
    if (e.spec->epoch_utc.empty())
      throw InputError(file, fmt::format("case[{}].epoch_utc", i), "missing",
                       fmt::format("--oem writes case '{}' (recorded) with absolute epochs: give it an epoch_utc, or "
                                   "drop --oem",
                                   e.name));
    if (e.spec->forces_key.rfind("preset=", 0) != 0)
      throw InputError(file, fmt::format("case[{}].forces", i), e.spec->forces_key,
                       fmt::format("--oem writes case '{}' (recorded) as Earth-centred km and km/s: it needs a forces "
                                   "preset (two-body, j2, ...), not a point mass that may be in canonical units",
                                   e.name));
  }
}

/// samples/<name>.oem of each recorded case, from the stored rows (as the CSV files are).
void write_case_oems(const BatchFile& bf, const std::vector<StoredCase>& rows, OutputFolder& folder) {
  const std::string created = oem_creation_date();
  for (const StoredCase& row : rows) {
    std::optional<std::size_t> reference;
    const BatchCaseOutput o = decode_case(row, reference);
    if (o.samples.empty() || o.index >= bf.cases.size() || !bf.cases[o.index].spec) continue;
    const BatchCaseSpec& c = *bf.cases[o.index].spec;
    OemMessage m;
    m.header.creation_date = created;
    m.header.originator = "lotus";
    m.header.comments = {fmt::format("lotus {} batch {}: case {} '{}', law {}, scheme {}, status {}", version(),
                                     bf.file, o.index, o.name, o.law, o.scheme, o.status),
                         fmt::format("the case's samples (record_every_s = {} s, and its end)", c.record_every_s)};
    OemSegment seg;
    seg.meta.object_name = o.name;
    seg.meta.object_id = o.name;
    for (const batch::SampleRow& r : o.samples)
      seg.states.push_back({c.epoch_tt_s + r.t_s, r.state.r_km, r.state.v_km_s, {}});
    drop_repeated_epochs(seg);  // the end sample may fall within a microsecond of the last one
    seg.meta.start_tt_s = seg.states.front().tt_s;
    seg.meta.stop_tt_s = seg.states.back().tt_s;
    if (seg.states.size() > 1) {
      seg.meta.interpolation = "HERMITE";
      seg.meta.interpolation_degree = static_cast<int>(std::min<std::size_t>(7, seg.states.size() - 1));
    }
    m.segments.push_back(std::move(seg));
    write_oem(folder, "samples/" + o.name + ".oem", m,
              "case '" + o.name + "' samples as CCSDS OEM 3.0 (GCRF, UTC, km and km/s)");
  }
}

/// The command that continues this run (printed when a signal stops it).
std::string resume_command(const BatchCommandOptions& opt, const std::string& dir) {
  std::vector<std::string> w{opt.program, "batch", opt.file, "--out", dir, "--resume"};
  if (opt.threads > 0) w.insert(w.end(), {"--threads", std::to_string(opt.threads)});
  if (opt.shard) w.insert(w.end(), {"--shard", opt.shard->text()});
  if (opt.json) w.push_back("--json");
  if (opt.oem) w.push_back("--oem");
  return shell_command(w);
}

}  // namespace

BatchRunResult run_batch(const BatchFile& bf, int threads) {
  const Grouping g = group_cases(bf);
  BatchRunResult res;
  res.cases = g.cases;
  std::vector<std::size_t> all(bf.cases.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  fly_cases(bf, g, all, threads, res);
  res.groups = g.groups.size();
  add_ric(references_of(bf), res.cases);
  return res;
}

int batch_command(const BatchCommandOptions& opt, std::ostream& out, std::ostream& err) {
  if (opt.threads < 0)
    throw InputError(kWhere, "--threads", std::to_string(opt.threads), "must be >= 0 (0: all cores)");
  const BatchFile bf = load_batch_file(opt.file);
  if (opt.oem) check_oem_cases(bf, opt.file);
  namespace fs = std::filesystem;
  const std::string dir = opt.out_dir.empty() ? "results/" + fs::path(opt.file).stem().string() : opt.out_dir;
  const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
  const Grouping g = group_cases(bf);
  const std::vector<std::optional<std::size_t>> refs = references_of(bf);

  // Case keys (studies/store/case_key.hpp): the canonical text of the case's own table and of
  // [defaults] (what it was resolved from), its index, name, group and reference, the lotus
  // version and the data files of its forces preset.
  const toml::table doc = toml::parse_file(opt.file);  // valid: load_batch_file read it
  const std::string defaults_text = doc["defaults"].as_table() ? canonical_toml(*doc["defaults"].as_table()) : "";
  const toml::array* case_arr = doc["case"].as_array();
  StudyDescription study;
  study.command = "batch";
  study.shard = opt.shard.value_or(Shard{});
  study.fields["version"] = std::string(version());
  study.fields["batch.file"] = opt.file;
  // The code: a resumed run must be flown by the build that began it (a dirty tree's edits since
  // then are not seen: the hash is the commit's).
  study.fields["git"] = std::string(build_info().git_hash) + (build_info().git_dirty == "true" ? "+dirty" : "");
  study.fields["batch.groups"] = std::to_string(g.groups.size());
  study.fields["input"] = sha256_hex(canonical_toml(doc));
  std::set<std::string> all_data;
  for (std::size_t i = 0; i < bf.cases.size(); ++i) {
    const BatchCaseEntry& e = bf.cases[i];
    std::vector<std::string> names;
    if (e.spec) {
      const std::string& fk = e.spec->forces_key;  // "preset=<name>;..." or "mu=..;re=.."
      if (fk.rfind("preset=", 0) == 0) names = data_files_of_preset(fk.substr(7, fk.find(';') - 7));
    }
    for (const std::string& n : names) all_data.insert(n);
    const toml::table* own = case_arr ? (*case_arr)[i].as_table() : nullptr;
    const std::string text = fmt::format("case {} name {} group {} reference {}\n", i, e.name, g.cases[i].group,
                                         refs[i] ? std::to_string(*refs[i]) : "none") +
                             "[defaults]\n" + defaults_text + "\n[case]\n" + (own ? canonical_toml(*own) : "") + "\n";
    study.keys.push_back(case_key("batch", text, data_file_hashes(names)));
  }
  for (const DataFileHash& h : data_file_hashes({all_data.begin(), all_data.end()}))
    study.fields["data." + h.name] = h.sha256;

  // Cases fly in order of their group, in blocks of up to opt.block_cases (one batch-engine call and
  // one store commit each); a block's results are each case's own, whatever the block.
  std::vector<std::size_t> order;
  for (const auto& grp : g.groups) order.insert(order.end(), grp.begin(), grp.end());
  for (std::size_t i = 0; i < bf.cases.size(); ++i)
    if (!bf.cases[i].spec) order.push_back(i);
  BatchRunResult flown_now;
  flown_now.cases = g.cases;
  std::size_t flown_cases = 0;
  const auto t0 = std::chrono::steady_clock::now();
  RunStudyOptions ro;
  ro.dir = dir;
  ro.resume = opt.resume;
  ro.progress = opt.progress;
  ro.json_progress = opt.json_progress;
  ro.threads = threads;
  ro.block_cases = std::max<std::size_t>(1, opt.block_cases);
  ro.order = order;
  ro.resume_command = resume_command(opt, dir);
  ro.label = "batch";
  // Before any case flies: the folder writable, locked for this run, no earlier files unless
  // --overwrite / --resume (studies/output/output_folder.hpp). The manifest goes last.
  OutputFolder folder(
      dir, folder_mode(opt.overwrite, opt.resume, kWhere), "batch",
      {"cases.csv", "summary.json", kStoreFile, std::string(kStoreFile) + "-wal", std::string(kStoreFile) + "-shm"});
  Manifest manifest("batch");
  manifest.add_input("cases", opt.file);
  for (const std::string& n : all_data) manifest.add_data_file(n);
  manifest.set_threads(threads);
  double wall_s = 0.0;
  return run_study(
      study, ro,
      [&](const std::vector<std::size_t>& block) {
        fly_cases(bf, g, block, opt.threads, flown_now);
        std::vector<std::string> payloads;
        for (std::size_t i : block) {
          BatchCaseOutput& o = flown_now.cases[i];
          payloads.push_back(encode_case(o, refs[i]));
          flown_cases += o.error ? 0 : 1;
          o.samples.clear();  // stored; the outputs are written from the store
          o.samples.shrink_to_fit();
        }
        return payloads;
      },
      [&](const std::map<std::string, std::string>& meta, const std::vector<StoredCase>& rows, std::ostream& msg) {
        wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!study.shard.whole()) {
          int code = 0;
          for (const StoredCase& c : rows) code = std::max(code, c.payload.compare(0, 2, "1\n") == 0 ? 0 : 2);
          msg << fmt::format(
              "lotus batch {} shard {}: {} of {} cases; {}/{} (join the shards with lotus merge OUT SHARD_DIR...)\n",
              opt.file, study.shard.text(), rows.size(), bf.cases.size(), dir, kStoreFile);
          return code;
        }
        // This process's figures (not in summary.json, which a resumed or merged run writes alike).
        const nlohmann::json run = {{"threads", threads},
                                    {"flown_now", flown_cases},
                                    {"wall_time_s", wall_s},
                                    {"cases_per_s", wall_s > 0.0 ? double(flown_cases) / wall_s : 0.0},
                                    {"lane_steps", flown_now.stats.lane_steps},
                                    {"idle_lane_fraction", flown_now.stats.idle_fraction()}};
        const int code = write_batch_outputs(dir, meta, rows, &msg, opt.json, &run, &err);
        for (const char* f : {"cases.csv", "summary.json"}) folder.record(f);
        if (fs::is_directory(dir + "/samples"))
          for (const auto& e : fs::directory_iterator(dir + "/samples"))
            folder.record("samples/" + e.path().filename().string());
        if (opt.oem) write_case_oems(bf, rows, folder);
        // (Not this process's count of flown cases: a resumed run's manifest equals an uninterrupted
        // one's but for the times; `--json` prints this process's figures.)
        manifest.details() = {{"cases", bf.cases.size()}, {"groups", g.groups.size()}};
        manifest.write(folder);  // last
        return code;
      },
      out, err);
}

int write_batch_outputs(const std::string& dir, const std::map<std::string, std::string>& meta,
                        const std::vector<StoredCase>& rows, std::ostream* msg, bool json, const nlohmann::json* run,
                        std::ostream* err) {
  namespace fs = std::filesystem;
  BatchRunResult r;
  std::vector<std::optional<std::size_t>> refs(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) r.cases.push_back(decode_case(rows[i], refs[i]));
  add_ric(refs, r.cases);
  r.groups = std::stoul(meta.at("batch.groups"));
  fs::create_directories(dir);
  write_cases_csv(dir + "/cases.csv", r);
  std::vector<std::string> sample_files;
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    const BatchCaseOutput& o = r.cases[i];
    if (o.samples.empty()) continue;
    fs::create_directories(dir + "/samples");
    write_samples_csv(dir + "/samples/" + o.name + ".csv", o, refs[i].has_value());
    sample_files.push_back("samples/" + o.name + ".csv");
  }

  std::map<std::string, std::size_t> counts;
  std::size_t errors = 0;
  for (const BatchCaseOutput& o : r.cases) {
    if (o.error) {
      ++errors;
      ++counts["input_error"];
    } else {
      ++counts[o.status];
    }
  }
  const std::size_t flown = r.cases.size() - errors;
  nlohmann::json outcomes = nlohmann::json::object();
  for (const auto& [k, v] : counts) outcomes[k] = v;
  nlohmann::json errs = nlohmann::json::array();
  for (const BatchCaseOutput& o : r.cases)
    if (o.error)  // valid UTF-8 whatever bytes the case file had (studies/output/manifest.hpp)
      errs.push_back({{"index", o.index},
                      {"name", valid_utf8(o.name)},
                      {"field", valid_utf8(o.error->field())},
                      {"message", valid_utf8(o.error->what())}});
  // Only what the cases give: the same for an uninterrupted, a resumed and a merged run (paths
  // relative to the output folder; this process's times and thread count are not in it).
  const nlohmann::json summary = {
      {"command", "batch"},
      {"file", meta.at("batch.file")},
      {"cases", r.cases.size()},
      {"flown", flown},
      {"input_errors", errors},
      {"outcomes", outcomes},
      {"groups", r.groups},
      {"errors", errs},
      {"files", {{"cases", "cases.csv"}, {"summary", "summary.json"}, {"samples", sample_files}}}};
  write_file_atomic(dir + "/summary.json",
                    summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");

  if (msg && json) {
    nlohmann::json j = summary;
    if (run) j["run"] = *run;
    *msg << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  } else if (msg && run) {
    std::string oc;
    for (const auto& [k, v] : counts) oc += fmt::format("{}{} {}", oc.empty() ? "" : ", ", k, v);
    const double wall_s = (*run)["wall_time_s"].get<double>();
    const int threads = (*run)["threads"].get<int>();
    const std::size_t now = (*run)["flown_now"].get<std::size_t>();
    *msg << fmt::format(
        "lotus batch: {} cases in {} group{} ({}); {} flown now in {:.3f} s on {} thread{}, {:.1f} cases/s\n",
        r.cases.size(), r.groups, r.groups == 1 ? "" : "s", oc, now, wall_s, threads, threads == 1 ? "" : "s",
        wall_s > 0.0 ? double(now) / wall_s : 0.0);
    *msg << fmt::format("files: {}/cases.csv, summary.json{}\n", dir,
                        sample_files.empty() ? "" : fmt::format(", samples/ ({} files)", sample_files.size()));
  }
  if (err)
    for (const BatchCaseOutput& o : r.cases)
      if (o.error) *err << "lotus batch: case " << o.index << " '" << o.name << "': " << o.error->what() << "\n";
  // the exit-code rule of `lotus` (studies/cli/cli_support.hpp): 2 when a case had bad input, 1
  // when a flown case failed (a guided case that did not converge, a coast that ended before its
  // time limit), else 0
  std::size_t failed = 0;
  for (const BatchCaseOutput& o : r.cases)
    if (!o.error && o.status != to_string(o.law == "coast" ? Outcome::time_limit : Outcome::converged)) ++failed;
  return errors > 0 ? 2 : failed > 0 ? 1 : 0;
}

}  // namespace lotus::studies
