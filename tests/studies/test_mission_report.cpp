// Writers of a mission run's outputs (studies/report/mission_report.hpp) on a small synthetic
// MissionResult: two phases (a transfer with a burn labelled as the paper's row 1, a chase with a
// final RIC offset), three burns, ten history rows with a repeated phase-boundary time.
// Sources: the values put in (round trips, exact or to the printed digits) and the paper's
// Table 2 and Table 3 (Sah et al. 2021, the shared paper folder, 000_7a72903728ac4460.txt).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/time/time.hpp"
#include "studies/oem/oem.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/output/sha256.hpp"
#include "studies/report/mission_report.hpp"

using namespace lotus;
using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {

constexpr double kIsp = 220.0;
const double kTimes[10] = {0, 1500, 3000, 4500, 6000, 6000, 7000, 8000, 8500, 9000};  // s from the epoch

CartesianState<double> chaser_at(int k) {
  // All 17 digits used, so that the OEM's rounding (10 decimals of km, 13 of km/s) is measured.
  return {{7000.0 + 1.2345678901234567 * k, -1000.5 + 0.1234567890123456 * k, 300.25 - std::sqrt(2.0) * k},
          {0.1234567890123 + 1.234567890123e-4 * k, 7.5 - std::sqrt(3e-12) * k, 1.0 + std::exp(-7.0) * k}};
}
CartesianState<double> target_at(int k) {
  CartesianState<double> s = chaser_at(k);
  s.r_km = s.r_km + Vec3<double>{0.001, -0.002, 0.0005};
  return s;
}

PhaseResult phase(const std::string& name, const std::string& kind, const std::string& method, double t0, double t1,
                  double dv, double prop) {
  PhaseResult p;
  p.name = name, p.kind = kind, p.method = method, p.t_start_s = t0, p.t_end_s = t1;
  p.dv_m_s = dv, p.propellant_kg = prop, p.mass_end_kg = 12.0 - prop;
  p.final_state = chaser_at(4);
  p.final_elements = {7046.14, 0.001, 98.3 * rad_per_deg, 10.0 * rad_per_deg, 20.0 * rad_per_deg, 30.0 * rad_per_deg};
  p.outcome = "completed";
  p.notes = {"note of " + name};
  return p;
}

BurnRecord burn(const std::string& label, double t_s, Vec3<double> vnc, double prop) {
  BurnRecord b;
  b.label = label, b.t_s = t_s, b.dv_vnc_m_s = vnc;
  b.dv_ric_m_s = {vnc.y, vnc.x, vnc.z};
  b.dv_eci_m_s = {vnc.z, vnc.y, vnc.x};
  b.dv_m_s = norm(vnc), b.propellant_kg = prop, b.burn_s = 100.0 * prop;
  return b;
}

MissionResult synthetic_result() {
  MissionResult r;
  r.scenario_name = "synthetic", r.scenario_file = "synthetic.toml";
  r.epoch_utc = "2022-01-20T06:15:00Z";  // the paper's epoch (Table 1)
  r.epoch_tt_s = iso8601_to_tt_s(r.epoch_utc);
  r.forces = "j2";
  PhaseResult transfer = phase("transfer", "transfer", "impulsive", 0.0, 6000.0, 32.4, 0.3);
  transfer.burns = {burn("paper:1 Tangent-dV1", 5400.0, {31.95, 0.0, 0.0}, 0.2),  // 07:45:00 UTC
                    burn("trim", 5700.0, {0.1, 0.2, -0.3}, 0.1)};
  PhaseResult chase = phase("chase", "chase", "cw-vbar", 6000.0, 9000.0, 0.5, 0.25);
  chase.burns = {burn("hop-1", 7000.0, {0.3, -0.4, 0.0}, 0.25)};
  chase.final_relative = RelativeState<double>{{-0.5, 1002.0, 0.04}, {0.001, -0.002, 0.0005}};
  r.phases = {transfer, chase};
  PhaseResult dag = phase("transfer", "transfer", "dag", 0.0, 86400.0, 35.0, 0.33);
  r.transfer_alternatives = {dag};
  for (int k = 0; k < 10; ++k) {
    HistoryRow h;
    h.t_s = kTimes[k];
    h.phase = k < 5 ? 0 : 1;
    h.chaser = chaser_at(k);
    h.chaser_elements = {6928.14 + k, 0.001, 95.0 * rad_per_deg, 0.1, 0.2, 0.3 + 0.1 * k};
    h.mass_kg = 12.0 - 0.01 * k;
    h.has_target = k < 8;  // joined from 8500 s
    h.target = target_at(k);
    h.relative = {{-1.0 * k, 2.0 * k, 0.5}, {0.01, -0.02, 0.0}};
    h.alpha_rad = 0.1 * k, h.beta_rad = -0.05 * k, h.throttle = k % 2;
    r.history.push_back(h);
  }
  r.status = "completed";
  r.dv_m_s = 32.9, r.propellant_kg = 0.55, r.total_impulse_n_s = 0.55 * kIsp * g0_m_s2;
  r.feasible = false;
  r.infeasible_reasons = {"total impulse 1186.6 N s > 1000 N s of the thruster"};
  return r;
}

Scenario synthetic_scenario() {
  Scenario s;
  s.file = "synthetic.toml", s.name = "synthetic", s.epoch_utc = "2022-01-20T06:15:00Z";
  s.chaser.propellant_kg = 0.5;
  s.thruster.isp_s = kIsp, s.thruster.total_impulse_n_s = 1000.0;
  s.target.name = "PSLV debris";
  PhaseSpec t;
  t.name = "transfer", t.kind = "transfer", t.method = "impulsive";
  PhaseSpec c;
  c.name = "chase", c.kind = "chase", c.method = "cw-vbar", c.hops_in_track_m = {5000.0, 1000.0};
  s.phases = {t, c};
  return s;
}

/// A fresh folder under the system's temporary directory, one per test (ctest runs tests of one
/// executable in parallel). Left in place after the test for inspection and plot_mission.py.
fs::path out_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() / (std::string("lotus_test_mission_report_") + info->name());
  fs::remove_all(d);
  std::printf("outputs in %s\n", d.string().c_str());
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
/// Splits a CSV line without quoted fields (the test's names hold no commas).
std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, sep);) out.push_back(f);
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}
/// CSV rows as maps header -> field.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  const auto ls = lines_of(p);
  const auto head = split(ls.at(0));
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t i = 1; i < ls.size(); ++i) {
    const auto f = split(ls[i]);
    EXPECT_EQ(f.size(), head.size()) << p << " line " << i;
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < head.size() && k < f.size(); ++k) row[head[k]] = f[k];
    rows.push_back(row);
  }
  return rows;
}

/// The OEM read back by the strict reader (studies/oem/) against the history rows: segment k holds
/// the rows rows_of[k].second in order, with the values to the printed precision, and its COMMENT
/// names phase rows_of[k].first.
void check_oem(const fs::path& p, const MissionResult& r, bool target,
               const std::vector<std::pair<int, std::vector<int>>>& rows_of) {
  const OemMessage o = read_oem_file(p.string());
  EXPECT_EQ(o.header.version, "3.0");
  EXPECT_EQ(o.header.originator, "lotus");
  ASSERT_EQ(o.segments.size(), rows_of.size()) << p;
  double err_km = 0.0, err_t = 0.0;
  for (std::size_t k = 0; k < rows_of.size(); ++k) {
    const OemSegment& g = o.segments[k];
    EXPECT_EQ(g.meta.center_name, "EARTH");
    EXPECT_EQ(g.meta.ref_frame, "GCRF");
    EXPECT_EQ(g.meta.time_system, "UTC");
    const std::string& phase = r.phases.at(static_cast<std::size_t>(rows_of[k].first)).name;
    EXPECT_EQ(g.meta.comments.at(0).rfind("phase " + phase + " (", 0), 0u) << g.meta.comments.at(0);
    const std::vector<int>& rows = rows_of[k].second;
    ASSERT_EQ(g.states.size(), rows.size()) << p << " segment " << k;
    for (std::size_t j = 0; j < rows.size(); ++j) {
      const HistoryRow& h = r.history[static_cast<std::size_t>(rows[j])];
      const CartesianState<double>& s = target ? h.target : h.chaser;
      err_km = std::max({err_km, norm(g.states[j].r_km - s.r_km), norm(g.states[j].v_km_s - s.v_km_s)});
      err_t = std::max(err_t, std::abs(g.states[j].tt_s - (r.epoch_tt_s + h.t_s)));
    }
  }
  std::printf("%s: %zu segments, max |number - input| %.2e (km, km/s), max |epoch - input| %.2e s\n",
              p.filename().string().c_str(), o.segments.size(), err_km, err_t);
  EXPECT_LT(err_km, 1e-9);  // written with 10 (13) decimals of km (km/s)
  EXPECT_LT(err_t, 1e-6);   // epochs have 6 decimals of the second
  EXPECT_EQ(oem_epoch_text(o.segments[0].meta.start_tt_s, "UTC", 0), "2022-01-20T06:15:00");
  // The phase boundary at 6000 s: both segments hold it.
  EXPECT_EQ(o.segments[0].meta.stop_tt_s, o.segments[1].meta.start_tt_s);
}

}  // namespace

TEST(MissionReport, JsonHasEveryKeyAndTheValues) {
  const MissionResult r = synthetic_result();
  const nlohmann::json j = mission_json(r);
  const std::set<std::string> top{"scenario",
                                  "file",
                                  "epoch_utc",
                                  "forces",
                                  "phases",
                                  "transfer_alternatives",
                                  "capture_sweep",
                                  "status",
                                  "delta_v_m_s",
                                  "propellant_kg",
                                  "total_impulse_n_s",
                                  "feasible",
                                  "infeasible_reasons"};
  const std::set<std::string> phase_keys{"name",           "method",      "kind",    "start_utc",     "end_utc",
                                         "duration_s",     "delta_v_m_s", "burns",   "propellant_kg", "mass_end_kg",
                                         "final_elements", "final_ric",   "outcome", "notes"};
  const std::set<std::string> burn_keys{"label",      "start_utc",     "dv_m_s", "dv_ric_m_s",
                                        "dv_vnc_m_s", "propellant_kg", "burn_s"};
  const auto keys = [](const nlohmann::json& o) {
    std::set<std::string> k;
    for (const auto& [key, v] : o.items()) k.insert(key);
    return k;
  };
  EXPECT_EQ(keys(j), top);
  ASSERT_EQ(j["phases"].size(), 2u);
  ASSERT_EQ(j["transfer_alternatives"].size(), 1u);
  for (const auto& p : j["phases"]) EXPECT_EQ(keys(p), phase_keys);
  EXPECT_EQ(keys(j["transfer_alternatives"][0]), phase_keys);
  for (const auto& b : j["phases"][0]["burns"]) EXPECT_EQ(keys(b), burn_keys);
  EXPECT_EQ(keys(j["phases"][0]["final_elements"]),
            (std::set<std::string>{"a_km", "e", "i_deg", "raan_deg", "argp_deg", "ta_deg"}));

  // Values: exact copies of the inputs, or converted (rad -> deg, TT s -> UTC text) to 1e-12.
  EXPECT_EQ(j["scenario"], "synthetic");
  EXPECT_EQ(j["file"], "synthetic.toml");
  EXPECT_EQ(j["epoch_utc"], "2022-01-20T06:15:00Z");
  EXPECT_EQ(j["forces"], "j2");
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["delta_v_m_s"], 32.9);
  EXPECT_EQ(j["propellant_kg"], 0.55);
  EXPECT_EQ(j["total_impulse_n_s"], r.total_impulse_n_s);
  EXPECT_EQ(j["feasible"], false);
  EXPECT_EQ(j["infeasible_reasons"][0], r.infeasible_reasons[0]);
  const auto& p0 = j["phases"][0];
  EXPECT_EQ(p0["name"], "transfer");
  EXPECT_EQ(p0["method"], "impulsive");
  EXPECT_EQ(p0["kind"], "transfer");
  EXPECT_EQ(p0["start_utc"], "2022-01-20T06:15:00.000Z");
  EXPECT_EQ(p0["end_utc"], "2022-01-20T07:55:00.000Z");  // + 6000 s
  EXPECT_EQ(p0["duration_s"], 6000.0);
  EXPECT_EQ(p0["delta_v_m_s"], 32.4);
  EXPECT_EQ(p0["propellant_kg"], 0.3);
  EXPECT_DOUBLE_EQ(p0["mass_end_kg"].get<double>(), 11.7);
  EXPECT_EQ(p0["outcome"], "completed");
  EXPECT_EQ(p0["notes"][0], "note of transfer");
  EXPECT_TRUE(p0["final_ric"].is_null());
  EXPECT_EQ(p0["final_elements"]["a_km"], 7046.14);
  EXPECT_NEAR(p0["final_elements"]["i_deg"].get<double>(), 98.3, 1e-12);
  EXPECT_NEAR(p0["final_elements"]["raan_deg"].get<double>(), 10.0, 1e-12);
  EXPECT_NEAR(p0["final_elements"]["argp_deg"].get<double>(), 20.0, 1e-12);
  EXPECT_NEAR(p0["final_elements"]["ta_deg"].get<double>(), 30.0, 1e-12);
  const auto& b0 = p0["burns"][0];
  EXPECT_EQ(b0["label"], "paper:1 Tangent-dV1");
  EXPECT_EQ(b0["start_utc"], "2022-01-20T07:45:00.000Z");  // the paper's dV1 time
  EXPECT_EQ(b0["dv_m_s"], 31.95);
  EXPECT_EQ(b0["dv_vnc_m_s"], (nlohmann::json{31.95, 0.0, 0.0}));
  EXPECT_EQ(b0["dv_ric_m_s"], (nlohmann::json{0.0, 31.95, 0.0}));
  EXPECT_EQ(b0["propellant_kg"], 0.2);
  EXPECT_DOUBLE_EQ(b0["burn_s"].get<double>(), 20.0);
  const auto& ric = j["phases"][1]["final_ric"];
  EXPECT_EQ(ric["position_m"], (nlohmann::json{-0.5, 1002.0, 0.04}));
  EXPECT_EQ(ric["velocity_m_s"], (nlohmann::json{0.001, -0.002, 0.0005}));
  EXPECT_EQ(j["transfer_alternatives"][0]["method"], "dag");
  std::printf("%s\n", j["phases"][0]["burns"][0].dump().c_str());
}

TEST(MissionReport, NonFiniteNumberThrowsNamingTheField) {
  MissionResult r = synthetic_result();
  r.phases[1].dv_m_s = std::numeric_limits<double>::quiet_NaN();
  try {
    mission_json(r);
    ADD_FAILURE() << "no exception for a NaN phase dv";
  } catch (const std::logic_error& e) {
    std::printf("%s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("phases[1].delta_v_m_s"), std::string::npos) << e.what();
  }
  r = synthetic_result();
  r.phases[0].burns[1].dv_vnc_m_s.z = std::numeric_limits<double>::infinity();
  try {
    mission_json(r);
    ADD_FAILURE() << "no exception for an infinite burn component";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("phases[0].burns[1].dv_vnc_m_s[2]"), std::string::npos) << e.what();
  }
  // write_mission_outputs stops before writing anything.
  const fs::path d = out_dir();
  EXPECT_THROW(write_mission_outputs(synthetic_scenario(), r, d.string()), std::logic_error);
  EXPECT_FALSE(fs::exists(d / "summary.json"));
}

TEST(MissionReport, WritesEveryFile) {
  const MissionResult r = synthetic_result();
  const Scenario s = synthetic_scenario();
  const fs::path d = out_dir();
  write_mission_outputs(s, r, d.string());

  // summary.json is mission_json; the manifest (studies/output/manifest.hpp) lists every file
  // written, and only those, each but itself with its SHA-256 (the folder's lock file,
  // studies/output/output_folder.hpp, is not an output).
  EXPECT_EQ(nlohmann::json::parse(slurp(d / "summary.json")), mission_json(r));
  const auto manifest = nlohmann::json::parse(slurp(d / "manifest.json"));
  std::set<std::string> listed, present;
  for (const auto& f : manifest["outputs"]) {
    const std::string name = f["file"].get<std::string>();
    listed.insert(name);
    EXPECT_FALSE(f["description"].get<std::string>().empty()) << name;
    if (name != "manifest.json") {
      EXPECT_EQ(f["sha256"], lotus::studies::sha256_hex(slurp(d / name))) << name;
    }
  }
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename() != ".lotus.lock") present.insert(e.path().filename().string());
  EXPECT_EQ(listed, present);
  EXPECT_EQ(listed.size(), 10u);
  EXPECT_EQ(manifest["run"]["scenario_file"], "synthetic.toml");
  EXPECT_EQ(manifest["run"]["forces"], "j2");
  EXPECT_FALSE(manifest["lotus_version"].get<std::string>().empty());

  // Table 2: the paper's row 1 (Sah et al. 2021, Table 2: 31.9573 m/s) beside lotus' 31.95 m/s.
  const std::string t2 = slurp(d / "table2_delta_v.md");
  std::printf("%s\n", t2.c_str());
  EXPECT_NE(t2.find("| 1 | transfer | Tangent-dV1 | 2022-01-20T07:45:00.000Z | 31.9500 | 0.0000 | 0.0000 | 31.9500 |"),
            std::string::npos);
  EXPECT_NE(t2.find("| 31.9573 | -0.0073 | +0.0 |"), std::string::npos);  // paper |dV|, lotus - paper, start diff
  const auto t2c = read_csv(d / "table2_delta_v.csv");
  ASSERT_EQ(t2c.size(), 3u);
  EXPECT_EQ(t2c[0].at("paper_sn"), "1");
  EXPECT_NEAR(std::stod(t2c[0].at("paper_dv_m_s")), 31.9573, 1e-12);
  EXPECT_NEAR(std::stod(t2c[0].at("dv_diff_m_s")), 31.95 - 31.9573, 1e-12);
  EXPECT_NEAR(std::stod(t2c[0].at("start_diff_s")), 0.0, 1e-6);
  EXPECT_EQ(t2c[1].at("segment"), "trim");
  EXPECT_EQ(t2c[1].at("paper_dv_m_s"), "");  // not a paper burn
  EXPECT_EQ(t2c[2].at("phase"), "chase");
  EXPECT_EQ(std::stod(t2c[1].at("vz_m_s")), -0.3);  // shortest round trip: exact

  // Table 3: the chase's final offset (-0.5, 1002, 0.04) m in km against desired (0, 1 km, 0) (the
  // last hop, 1000 m), beside the paper's Table 3 achieved values.
  const auto t3 = read_csv(d / "table3_ric.csv");
  ASSERT_EQ(t3.size(), 3u);
  const double want_achieved[3] = {-0.5e-3, 1.002, 0.04e-3}, want_desired[3] = {0.0, 1.0, 0.0};
  const double paper_achieved[3] = {-1.30732e-7, 0.00100145, -3.9958e-5};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(std::stod(t3[k].at("desired_km")), want_desired[k], 1e-15);
    EXPECT_NEAR(std::stod(t3[k].at("achieved_km")), want_achieved[k], 1e-15);
    EXPECT_NEAR(std::stod(t3[k].at("difference_km")), want_achieved[k] - want_desired[k], 1e-15);
    EXPECT_EQ(std::stod(t3[k].at("paper_achieved_km")), paper_achieved[k]);
  }
  const std::string t3m = slurp(d / "table3_ric.md");
  std::printf("%s\n", t3m.c_str());
  EXPECT_NE(t3m.find("| In-track | 1 | 1.002 | 0.002 | 0.001 | 0.00100145 | 1.4538e-06 | -2 |"), std::string::npos);
  EXPECT_NE(t3m.find("Relative speed: 2.29129 mm/s"), std::string::npos);  // sqrt(1 + 4 + 0.25) mm/s

  // Budget: 0.55 kg x 220 s x 9.80665 = 1186.60 N s against 1000 N s: short by 186.6 N s, factor 1.187.
  const std::string b = slurp(d / "budget.md");
  std::printf("%s\n", b.c_str());
  EXPECT_NE(b.find("**Verdict: infeasible.**"), std::string::npos);
  EXPECT_NE(b.find("- " + r.infeasible_reasons[0]), std::string::npos);
  EXPECT_NE(b.find("(1.187 x what is available; short by 186.6 N s)"), std::string::npos);
  EXPECT_NE(b.find("(1.100 x what is available; short by 0.05 kg)"), std::string::npos);

  // history.csv: the header and one row per HistoryRow; RIC columns empty once the bodies joined.
  const auto hl = lines_of(d / "history.csv");
  EXPECT_EQ(hl.at(0),
            "t_s,utc,phase,a_km,e,i_deg,raan_deg,argp_deg,ta_deg,x_km,y_km,z_km,vx_km_s,vy_km_s,vz_km_s,"
            "mass_kg,ric_r_m,ric_i_m,ric_c_m,ric_vr_m_s,ric_vi_m_s,ric_vc_m_s,alpha_deg,beta_deg,throttle");
  EXPECT_EQ(hl.size(), 1u + r.history.size());
  const auto h = read_csv(d / "history.csv");
  ASSERT_EQ(h.size(), 10u);
  EXPECT_EQ(h[5].at("phase"), "chase");
  EXPECT_EQ(std::stod(h[3].at("x_km")), r.history[3].chaser.r_km.x);  // shortest round trip: exact
  EXPECT_NEAR(std::stod(h[3].at("i_deg")), 95.0, 1e-12);
  EXPECT_EQ(std::stod(h[7].at("ric_i_m")), 14.0);
  EXPECT_EQ(h[8].at("ric_i_m"), "");
  EXPECT_EQ(h[4].at("utc"), "2022-01-20T07:55:00.000Z");

  // OEMs: a segment per phase, meeting at 6000 s, where the history has the last row of the
  // transfer (row 4) and the first of the chase (row 5); the chaser's chase splits at its burn at
  // 7000 s (row 6: the history has one row there, so the state does not jump); the target's ends
  // at its last row (joined from 8500 s).
  check_oem(d / "chaser.oem", r, false, {{0, {0, 1, 2, 3, 4}}, {1, {5, 6}}, {1, {6, 7, 8, 9}}});
  check_oem(d / "target.oem", r, true, {{0, {0, 1, 2, 3, 4}}, {1, {5, 6, 7}}});
  EXPECT_EQ(read_oem_file((d / "target.oem").string()).segments.at(0).meta.object_name, "PSLV debris");
}

TEST(MissionReport, NoChasePhaseNoTable3AndBadFolderIsAnOutputError) {
  MissionResult r = synthetic_result();
  r.phases[1].kind = "capture";
  const fs::path d = out_dir();
  write_mission_outputs(synthetic_scenario(), r, d.string());
  EXPECT_FALSE(fs::exists(d / "table3_ric.md"));
  EXPECT_FALSE(fs::exists(d / "table3_ric.csv"));
  EXPECT_TRUE(fs::exists(d / "budget.md"));
  // An out_dir that is a file: an OutputError naming it (studies/output/output_folder.hpp).
  EXPECT_THROW(write_mission_outputs(synthetic_scenario(), r, (d / "budget.md").string()), lotus::studies::OutputError);
}
