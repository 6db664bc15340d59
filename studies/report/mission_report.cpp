#include "studies/report/mission_report.hpp"

#include "studies/report/csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <map>
#include <stdexcept>

#include "core/constants/constants.hpp"
#include "core/errors/input_error.hpp"
#include "core/time/time.hpp"
#include "core/version/version.hpp"
#include "studies/oem/oem.hpp"
#include "studies/output/manifest.hpp"

namespace lotus::studies {

namespace {
using nlohmann::json;
namespace fs = std::filesystem;

// ---- the paper's tables ------------------------------------------------------------------
// Sah, Srivastava & Das, "Design of Low Thrust Controlled Maneuvers to Chase and De-orbit the
// Space Debris" (2021; the shared paper folder, 000_7a72903728ac4460.txt), Table 2: "Over all dV
// requirement tabulation during the operations". Vx, Vy, Vz are the VNC components (STK's frame:
// velocity, orbit normal, co-normal), m/s; start times UTC.
struct PaperBurn {
  int sn;
  const char* segment;
  const char* start_utc;
  double vx_m_s, vy_m_s, vz_m_s;
  double dv_m_s() const { return std::sqrt(vx_m_s * vx_m_s + vy_m_s * vy_m_s + vz_m_s * vz_m_s); }
};
constexpr std::array<PaperBurn, 7> kPaperTable2{{
    {1, "Tangent-dV1", "2022-01-20T07:45:00Z", 31.9573, 0.0, 0.0},
    {2, "Tangent-dV2", "2022-01-20T08:25:08Z", 31.8226, 0.0, 0.0},
    {3, "Non-tangent-dV3", "2022-01-20T09:34:47Z", -13.9376, 433.119, 33.3713},
    {4, "Non-tangent-dV4", "2022-01-20T10:44:45Z", 75.1297, -32.1772, -12.7527},
    {5, "Non-tangent-dV5", "2022-01-20T20:44:45Z", 42.5346, 30.9693, -3.31569},
    {6, "Tangent-dV6", "2022-01-20T22:18:40Z", -115.849, 0.0, 0.0},
    {7, "Tangent-dV7", "2022-01-20T23:07:48Z", -117.634, 0.0, 0.0},
}};
// Same paper, Table 3: chaser - PSLV debris in the RIC frame at the end of the close-proximity
// operation, km (radial, in-track, cross-track).
struct PaperRic {
  const char* axis;
  double desired_km, achieved_km, difference_km;
};
constexpr std::array<PaperRic, 3> kPaperTable3{{
    {"Radial", 0.0, -1.30732e-7, -1.30732e-7},
    {"In-track", 0.001, 0.00100145, 1.4538e-6},
    {"Cross-track", 0.0, -3.9958e-5, -3.9958e-5},
}};

/// A burn labelled "paper:N rest" is compared with paper row N; returns the row (or null) and
/// the label to print (without the prefix).
std::pair<const PaperBurn*, std::string> paper_match(const std::string& label) {
  const std::string prefix = "paper:";
  if (!label.starts_with(prefix)) return {nullptr, label};
  const std::size_t space = label.find(' ');
  const char* end = label.data() + (space == std::string::npos ? label.size() : space);
  int n = 0;
  const auto [p, ec] = std::from_chars(label.data() + prefix.size(), end, n);
  if (ec != std::errc{} || p != end || n < 1 || n > int(kPaperTable2.size())) return {nullptr, label};
  return {&kPaperTable2[n - 1], space == std::string::npos ? "" : label.substr(space + 1)};
}

// ---- JSON --------------------------------------------------------------------------------
double finite(double v, const std::string& field) {
  if (!std::isfinite(v))
    throw std::logic_error(
        fmt::format("mission_json: {} = {} is not finite (a bug in whatever filled the "
                    "MissionResult; outputs never carry NaN or inf)",
                    field, v));
  return v;
}
json vec_json(const Vec3<double>& v, const std::string& field) {
  return json::array({finite(v.x, field + "[0]"), finite(v.y, field + "[1]"), finite(v.z, field + "[2]")});
}
std::string utc(double epoch_tt_s, double t_s, const std::string& field, int decimals = 3) {
  return format_iso8601_tt_s(epoch_tt_s + finite(t_s, field), decimals);
}

json phase_json(const PhaseResult& p, double epoch_tt_s, const std::string& at) {
  const auto f = [&](double v, const char* name) { return finite(v, at + "." + name); };
  json burns = json::array();
  for (std::size_t k = 0; k < p.burns.size(); ++k) {
    const BurnRecord& b = p.burns[k];
    const std::string bt = fmt::format("{}.burns[{}].", at, k);
    burns.push_back({{"label", b.label},
                     {"start_utc", utc(epoch_tt_s, b.t_s, bt + "start_utc")},
                     {"dv_m_s", finite(b.dv_m_s, bt + "dv_m_s")},
                     {"dv_ric_m_s", vec_json(b.dv_ric_m_s, bt + "dv_ric_m_s")},
                     {"dv_vnc_m_s", vec_json(b.dv_vnc_m_s, bt + "dv_vnc_m_s")},
                     {"propellant_kg", finite(b.propellant_kg, bt + "propellant_kg")},
                     {"burn_s", finite(b.burn_s, bt + "burn_s")}});
  }
  const Keplerian<double>& k = p.final_elements;
  json ric = nullptr;
  if (p.final_relative)
    ric = {{"position_m", vec_json(p.final_relative->pos_ric, at + ".final_ric.position_m")},
           {"velocity_m_s", vec_json(p.final_relative->vel_ric, at + ".final_ric.velocity_m_s")}};
  return {{"name", p.name},
          {"method", p.method},
          {"kind", p.kind},
          {"start_utc", utc(epoch_tt_s, p.t_start_s, at + ".start_utc")},
          {"end_utc", utc(epoch_tt_s, p.t_end_s, at + ".end_utc")},
          {"duration_s", f(p.t_end_s - p.t_start_s, "duration_s")},
          {"delta_v_m_s", f(p.dv_m_s, "delta_v_m_s")},
          {"burns", burns},
          {"propellant_kg", f(p.propellant_kg, "propellant_kg")},
          {"mass_end_kg", f(p.mass_end_kg, "mass_end_kg")},
          {"final_elements",
           {{"a_km", f(k.a_km, "final_elements.a_km")},
            {"e", f(k.e, "final_elements.e")},
            {"i_deg", f(k.i * deg_per_rad, "final_elements.i_deg")},
            {"raan_deg", f(k.raan * deg_per_rad, "final_elements.raan_deg")},
            {"argp_deg", f(k.argp * deg_per_rad, "final_elements.argp_deg")},
            {"ta_deg", f(k.ta * deg_per_rad, "final_elements.ta_deg")}}},
          {"final_ric", ric},
          {"outcome", p.outcome},
          {"notes", p.notes}};
}

// ---- text helpers ------------------------------------------------------------------------
constexpr const char* kWhere = "write_mission_outputs";

/// A file's text is built in memory and written by close_out through OutputFolder::write: a
/// temporary file, every write checked, fsync, rename (studies/output/atomic_write.hpp). A full
/// disk or a lost folder is an OutputError naming the file and the OS reason, and the previous
/// file of that name (a good summary.json) stays whole.
std::ostringstream open_out(OutputFolder&, const std::string&) { return std::ostringstream(); }
void close_out(std::ostringstream& os, OutputFolder& dir, const std::string& name) { dir.write(name, os.str()); }
/// A markdown table cell: '|' escaped.
std::string md(const std::string& s) {
  std::string o;
  for (char c : s) o += (c == '|') ? std::string("\\|") : std::string(1, c);
  return o;
}
std::string phase_name(const MissionResult& r, int index) {
  return (index >= 0 && std::size_t(index) < r.phases.size()) ? r.phases[index].name : fmt::format("#{}", index);
}

// ---- table 2 -----------------------------------------------------------------------------
void write_table2(const MissionResult& r, OutputFolder& dir) {
  std::ostringstream m = open_out(dir, "table2_delta_v.md"), c = open_out(dir, "table2_delta_v.csv");
  m << "Table 2 layout (Sah et al. 2021, \"Over all dV requirement\"): every burn, Vx Vy Vz = VNC "
       "(velocity, normal, co-normal) in m/s, beside the paper's row where the label is \"paper:N ...\"; "
       "diff = lotus - paper.\n\n"
       "| SN | phase | segment | start (UTC) | Vx (m/s) | Vy (m/s) | Vz (m/s) | abs dV (m/s) | propellant (kg) "
       "| paper SN | paper start (UTC) | paper Vx | paper Vy | paper Vz | paper abs dV (m/s) | abs dV diff (m/s) "
       "| start diff (s) |\n"
       "|---|---|---|---|---:|---:|---:|---:|---:|---|---|---:|---:|---:|---:|---:|---:|\n";
  c << "sn,phase,segment,start_utc,vx_m_s,vy_m_s,vz_m_s,dv_m_s,propellant_kg,paper_sn,paper_start_utc,"
       "paper_vx_m_s,paper_vy_m_s,paper_vz_m_s,paper_dv_m_s,dv_diff_m_s,start_diff_s\n";
  int sn = 0;
  // The markdown table lists each burn of 0.1 m/s or more; the many small ones (V-bar hops,
  // terminal guidance, station keeping) are summed into one row per phase. The CSV has them all.
  constexpr double kSmall_m_s = 0.1;
  for (const PhaseResult& p : r.phases) {
    int n_small = 0;
    double dv_small = 0.0, prop_small = 0.0;
    for (const BurnRecord& b : p.burns) {
      const auto [paper, segment] = paper_match(b.label);
      const std::string start = format_iso8601_tt_s(r.epoch_tt_s + b.t_s, 3);
      const Vec3<double>& v = b.dv_vnc_m_s;
      const bool small = !paper && b.dv_m_s < kSmall_m_s;
      if (small) {
        ++n_small;
        dv_small += b.dv_m_s;
        prop_small += b.propellant_kg;
      } else {
        m << fmt::format("| {} | {} | {} | {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {:.4f} |", sn + 1, md(p.name),
                         md(segment), start, v.x, v.y, v.z, b.dv_m_s, b.propellant_kg);
      }
      ++sn;
      c << fmt::format("{},{},{},{},{},{},{},{},{},", sn, csv_field(p.name), csv_field(segment), start, v.x, v.y, v.z,
                       b.dv_m_s, b.propellant_kg);
      if (paper) {
        double dt_s = std::round((r.epoch_tt_s + b.t_s - iso8601_to_tt_s(paper->start_utc)) * 10.0) / 10.0;
        if (dt_s == 0.0) dt_s = 0.0;  // no "-0.0"
        if (!small)
          m << fmt::format(" {} | {} | {} | {} | {} | {:.4f} | {:+.4f} | {:+.1f} |\n", paper->sn, paper->start_utc,
                           paper->vx_m_s, paper->vy_m_s, paper->vz_m_s, paper->dv_m_s(), b.dv_m_s - paper->dv_m_s(),
                           dt_s);
        c << fmt::format("{},{},{},{},{},{},{},{}\n", paper->sn, paper->start_utc, paper->vx_m_s, paper->vy_m_s,
                         paper->vz_m_s, paper->dv_m_s(), b.dv_m_s - paper->dv_m_s(), dt_s);
      } else {
        if (!small) m << "  |  |  |  |  |  |  |  |\n";
        c << ",,,,,,,\n";
      }
    }
    if (n_small > 0)
      m << fmt::format(
          "| | {} | {} burns under {} m/s (hops, terminal guidance, station keeping) | | | | | {:.4f} "
          "| {:.4f} |  |  |  |  |  |  |  |  |\n",
          md(p.name), n_small, kSmall_m_s, dv_small, prop_small);
  }
  close_out(m, dir, "table2_delta_v.md");
  close_out(c, dir, "table2_delta_v.csv");
}

// ---- table 3 -----------------------------------------------------------------------------
/// Writes table3_ric.{md,csv} for the last chase phase with a final_relative; false when none.
bool write_table3(const Scenario& s, const MissionResult& r, OutputFolder& dir) {
  const PhaseResult* chase = nullptr;
  for (const PhaseResult& p : r.phases)
    if (p.kind == "chase") chase = &p;
  if (!chase || !chase->final_relative) return false;
  const PhaseSpec* spec = nullptr;
  for (const PhaseSpec& ps : s.phases)
    if (ps.name == chase->name) spec = &ps;
  if (!spec || spec->hops_in_track_m.empty())
    throw std::logic_error(fmt::format("{}: chase phase '{}' has no spec with hops_in_track_m in scenario '{}'", kWhere,
                                       chase->name, s.name));
  const Vec3<double>& pos_m = chase->final_relative->pos_ric;
  const Vec3<double>& vel_m_s = chase->final_relative->vel_ric;
  const std::array<double, 3> desired_km{0.0, spec->hops_in_track_m.back() * 1e-3, 0.0};
  const std::array<double, 3> achieved_km{pos_m.x * 1e-3, pos_m.y * 1e-3, pos_m.z * 1e-3};
  const std::array<double, 3> vel_mm_s{vel_m_s.x * 1e3, vel_m_s.y * 1e3, vel_m_s.z * 1e3};

  std::ostringstream m = open_out(dir, "table3_ric.md"), c = open_out(dir, "table3_ric.csv");
  m << fmt::format(
           "Table 3 layout (Sah et al. 2021): chaser - target in the target's RIC frame at the end of "
           "phase '{}' ({} UTC), km; difference = achieved - desired.\n\n",
           md(chase->name), format_iso8601_tt_s(r.epoch_tt_s + chase->t_end_s, 3))
    << "| RIC frame | Desired (km) | Achieved (km) | Difference (km) | Paper desired (km) | Paper achieved (km) "
       "| Paper difference (km) | Rel. velocity (mm/s) |\n"
       "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  c << "axis,desired_km,achieved_km,difference_km,paper_desired_km,paper_achieved_km,paper_difference_km,"
       "velocity_mm_s\n";
  for (int k = 0; k < 3; ++k) {
    const PaperRic& p = kPaperTable3[k];
    const double diff = achieved_km[k] - desired_km[k];
    m << fmt::format("| {} | {:.6g} | {:.6g} | {:.6g} | {} | {} | {} | {:.6g} |\n", p.axis, desired_km[k],
                     achieved_km[k], diff, p.desired_km, p.achieved_km, p.difference_km, vel_mm_s[k]);
    c << fmt::format("{},{},{},{},{},{},{},{}\n", p.axis, desired_km[k], achieved_km[k], diff, p.desired_km,
                     p.achieved_km, p.difference_km, vel_mm_s[k]);
  }
  m << fmt::format("\nRelative speed: {:.6g} mm/s; distance {:.6g} m.\n", norm(vel_m_s) * 1e3, norm(pos_m));
  close_out(m, dir, "table3_ric.md");
  close_out(c, dir, "table3_ric.csv");
  return true;
}

// ---- budget ------------------------------------------------------------------------------
/// "needs X of Y unit: factor f, margin (or short by) d unit".
std::string verdict_line(const char* what, double need, double have, const char* unit) {
  const std::string factor = have > 0.0 ? fmt::format("{:.3f}", need / have) : std::string("n/a");
  return fmt::format("- {}: needs {:.6g} {} of {:.6g} {} ({} x what is available; {} {:.4g} {})\n", what, need, unit,
                     have, unit, factor, need <= have ? "margin" : "short by", std::abs(have - need), unit);
}

void write_budget(const Scenario& s, const MissionResult& r, OutputFolder& dir) {
  const double isp_g0 = s.thruster.isp_s * g0_m_s2;  // N s per kg of propellant
  const double load_kg = s.chaser.propellant_kg, capacity_n_s = s.thruster.total_impulse_n_s;
  std::ostringstream m = open_out(dir, "budget.md");
  m << fmt::format(
           "Budget of '{}': impulse = propellant x Isp x g0 (Isp {} s, g0 {} m/s^2); the thruster "
           "delivers {} N s in all, the chaser carries {} kg of propellant ({:.6g} N s at this Isp).\n\n",
           md(r.scenario_name), s.thruster.isp_s, g0_m_s2, capacity_n_s, load_kg, load_kg * isp_g0)
    << "| phase | kind | method | dV (m/s) | propellant (kg) | impulse (N s) | cum. dV (m/s) | cum. propellant (kg) "
       "| cum. impulse (N s) | cum. impulse / thruster total (%) | cum. propellant / load (%) |\n"
       "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  const auto pct = [](double x, double of) {
    return of > 0.0 ? fmt::format("{:.1f}", 100.0 * x / of) : std::string("n/a");
  };
  double dv = 0.0, prop = 0.0;
  for (const PhaseResult& p : r.phases) {
    dv += p.dv_m_s;
    prop += p.propellant_kg;
    m << fmt::format("| {} | {} | {} | {:.4f} | {:.6g} | {:.6g} | {:.4f} | {:.6g} | {:.6g} | {} | {} |\n", md(p.name),
                     p.kind, p.method, p.dv_m_s, p.propellant_kg, p.propellant_kg * isp_g0, dv, prop, prop * isp_g0,
                     pct(prop * isp_g0, capacity_n_s), pct(prop, load_kg));
  }
  m << fmt::format("| **total** | | | {:.4f} | {:.6g} | {:.6g} | | | | {} | {} |\n\n", r.dv_m_s, r.propellant_kg,
                   r.total_impulse_n_s, pct(r.total_impulse_n_s, capacity_n_s), pct(r.propellant_kg, load_kg));
  m << (r.feasible ? "**Verdict: feasible.**\n\n" : "**Verdict: infeasible.**\n\n");
  for (const std::string& why : r.infeasible_reasons) m << "- " << why << "\n";
  if (!r.infeasible_reasons.empty()) m << "\n";
  m << verdict_line("total impulse", r.total_impulse_n_s, capacity_n_s, "N s")
    << verdict_line("propellant", r.propellant_kg, load_kg, "kg");
  if (!r.transfer_alternatives.empty()) {
    m << "\nTransfer alternatives (flown from the same start, not part of the sequence):\n\n"
         "| phase | method | dV (m/s) | propellant (kg) | impulse (N s) | outcome |\n|---|---|---:|---:|---:|---|\n";
    for (const PhaseResult& p : r.transfer_alternatives)
      m << fmt::format("| {} | {} | {:.4f} | {:.6g} | {:.6g} | {} |\n", md(p.name), p.method, p.dv_m_s, p.propellant_kg,
                       p.propellant_kg * isp_g0, md(p.outcome));
  }
  close_out(m, dir, "budget.md");
}

// ---- history and OEM ---------------------------------------------------------------------
void write_history(const MissionResult& r, OutputFolder& dir) {
  std::ostringstream c = open_out(dir, "history.csv");
  c << "t_s,utc,phase,a_km,e,i_deg,raan_deg,argp_deg,ta_deg,x_km,y_km,z_km,vx_km_s,vy_km_s,vz_km_s,mass_kg,"
       "ric_r_m,ric_i_m,ric_c_m,ric_vr_m_s,ric_vi_m_s,ric_vc_m_s,alpha_deg,beta_deg,throttle\n";
  for (const HistoryRow& h : r.history) {
    const Keplerian<double>& k = h.chaser_elements;
    const Vec3<double>&p = h.chaser.r_km, &v = h.chaser.v_km_s;
    c << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},", h.t_s,
                     format_iso8601_tt_s(r.epoch_tt_s + h.t_s, 3), csv_field(phase_name(r, h.phase)), k.a_km, k.e,
                     k.i * deg_per_rad, k.raan * deg_per_rad, k.argp * deg_per_rad, k.ta * deg_per_rad, p.x, p.y, p.z,
                     v.x, v.y, v.z, h.mass_kg);
    if (h.has_target) {
      const Vec3<double>&rp = h.relative.pos_ric, &rv = h.relative.vel_ric;
      c << fmt::format("{},{},{},{},{},{},", rp.x, rp.y, rp.z, rv.x, rv.y, rv.z);
    } else {
      c << ",,,,,,";
    }
    c << fmt::format("{},{},{}\n", h.alpha_rad * deg_per_rad, h.beta_rad * deg_per_rad, h.throttle);
  }
  close_out(c, dir, "history.csv");
}

void write_json(const json& j, OutputFolder& dir, const std::string& name) {
  std::ostringstream o = open_out(dir, name);
  o << j.dump(2) << "\n";
  close_out(o, dir, name);
}
}  // namespace

nlohmann::json mission_json(const MissionResult& r) {
  const double epoch = finite(r.epoch_tt_s, "epoch_tt_s");
  json phases = json::array(), alternatives = json::array();
  for (std::size_t k = 0; k < r.phases.size(); ++k)
    phases.push_back(phase_json(r.phases[k], epoch, fmt::format("phases[{}]", k)));
  for (std::size_t k = 0; k < r.transfer_alternatives.size(); ++k)
    alternatives.push_back(phase_json(r.transfer_alternatives[k], epoch, fmt::format("transfer_alternatives[{}]", k)));
  json sweep = json::array();
  for (std::size_t k = 0; k < r.capture_sweep.size(); ++k) {
    const CaptureSweepRow& w = r.capture_sweep[k];
    const std::string at = fmt::format("capture_sweep[{}].", k);
    sweep.push_back({{"debris_mass_kg", finite(w.debris_mass_kg, at + "debris_mass_kg")},
                     {"debris_area_m2", finite(w.debris_area_m2, at + "debris_area_m2")},
                     {"deorbit_delta_v_m_s", finite(w.deorbit_dv_m_s, at + "deorbit_delta_v_m_s")},
                     {"deorbit_propellant_kg", finite(w.deorbit_propellant_kg, at + "deorbit_propellant_kg")},
                     {"deorbit_impulse_n_s", finite(w.deorbit_impulse_n_s, at + "deorbit_impulse_n_s")},
                     {"decay_days", finite(w.decay_days, at + "decay_days")},
                     {"outcome", w.outcome}});
  }
  return {{"scenario", r.scenario_name},
          {"file", r.scenario_file},
          {"capture_sweep", sweep},
          {"epoch_utc", r.epoch_utc},
          {"forces", r.forces},
          {"phases", phases},
          {"transfer_alternatives", alternatives},
          {"status", r.status},
          {"delta_v_m_s", finite(r.dv_m_s, "delta_v_m_s")},
          {"propellant_kg", finite(r.propellant_kg, "propellant_kg")},
          {"total_impulse_n_s", finite(r.total_impulse_n_s, "total_impulse_n_s")},
          {"feasible", r.feasible},
          {"infeasible_reasons", r.infeasible_reasons}};
}

// ---- capture sweep ------------------------------------------------------------------------
static bool write_capture_sweep(const MissionResult& r, OutputFolder& dir) {
  if (r.capture_sweep.empty()) return false;
  std::ostringstream m = open_out(dir, "capture_sweep.md"), c = open_out(dir, "capture_sweep.csv");
  m << "Capture sweep: the debris's mass and area (not given by the paper) against the de-orbit's cost and the "
       "days from the 250 km circle to re-entry; each case flown from the state at capture.\n\n"
       "| debris mass (kg) | debris area (m^2) | de-orbit dV (m/s) | propellant (kg) | impulse (N s) | decay (days) "
       "| outcome |\n|---:|---:|---:|---:|---:|---:|---|\n";
  c << "debris_mass_kg,debris_area_m2,deorbit_dv_m_s,deorbit_propellant_kg,deorbit_impulse_n_s,decay_days,outcome\n";
  for (const CaptureSweepRow& w : r.capture_sweep) {
    m << fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.0f} | {:.2f} | {} |\n", w.debris_mass_kg, w.debris_area_m2,
                     w.deorbit_dv_m_s, w.deorbit_propellant_kg, w.deorbit_impulse_n_s, w.decay_days, md(w.outcome));
    c << fmt::format("{},{},{},{},{},{},{}\n", w.debris_mass_kg, w.debris_area_m2, w.deorbit_dv_m_s,
                     w.deorbit_propellant_kg, w.deorbit_impulse_n_s, w.decay_days, csv_field(w.outcome));
  }
  close_out(m, dir, "capture_sweep.md");
  close_out(c, dir, "capture_sweep.csv");
  return true;
}

void write_mission_outputs(const Scenario& s, const MissionResult& r, OutputFolder& dir) {
  const json summary = mission_json(r);  // first: a bug in r stops before any file is written
  std::map<std::string, std::string> what;
  const auto listed = [&](const char* name, const char* description) { what[name] = description; };
  write_json(summary, dir, "summary.json");
  listed("summary.json", "run summary: phases, burns, costs, final states, verdict (same as lotus run --json)");
  write_table2(r, dir);
  listed("table2_delta_v.md", "every burn (VNC components, m/s) beside the paper's Table 2");
  listed("table2_delta_v.csv", "table2_delta_v.md as CSV, full precision");
  if (write_table3(s, r, dir)) {
    listed("table3_ric.md", "final chaser - target RIC offset of the last chase phase beside the paper's Table 3");
    listed("table3_ric.csv", "table3_ric.md as CSV, full precision");
  }
  write_budget(s, r, dir);
  listed("budget.md", "per-phase dV, propellant and impulse against the thruster and tank; feasibility verdict");
  if (write_capture_sweep(r, dir)) {
    listed("capture_sweep.md", "debris mass and area swept: de-orbit cost and days to re-entry");
    listed("capture_sweep.csv", "capture_sweep.md as CSV, full precision");
  }
  write_history(r, dir);
  listed("history.csv", "time history: chaser elements, GCRF state, mass, RIC offset to the target, thrust angles");
  const std::string created = oem_creation_date();
  for (const bool target : {false, true}) {
    const OemMessage m = mission_oem(s, r, target, created);
    if (m.segments.empty()) continue;
    const char* name = target ? "target.oem" : "chaser.oem";
    write_oem(dir, name, m);
    listed(name, target ? "target ephemeris while separate, CCSDS OEM 3.0, GCRF, UTC, km and km/s; a segment per "
                          "phase"
                        : "chaser ephemeris, CCSDS OEM 3.0, GCRF, UTC, km and km/s; a segment per phase and between "
                          "impulses (adjacent segments share the epoch of an impulse or the join)");
  }
  for (const auto& [name, description] : what) dir.describe(name, description);
}

void write_mission_manifest(const Scenario& s, const MissionResult& r, OutputFolder& dir, Manifest& m) {
  if (!s.file.empty() && fs::is_regular_file(s.file)) m.add_input("scenario", s.file);
  const std::string forces = r.forces.empty() ? s.propagator.forces : r.forces;
  m.add_preset_data(forces);
  m.details() = {{"scenario", s.name}, {"scenario_file", s.file}, {"forces", forces}, {"status", r.status}};
  m.write(dir);
}

void write_mission_outputs(const Scenario& s, const MissionResult& r, const std::string& out_dir) {
  (void)mission_json(r);  // a bug in r stops before the folder is touched
  OutputFolder dir(out_dir, FolderMode::resume, "run", run_output_names());
  Manifest m("run");
  write_mission_outputs(s, r, dir);
  write_mission_manifest(s, r, dir, m);
}

// ---- OEM -------------------------------------------------------------------------------------
namespace {
/// Text as COMMENT lines of at most 240 characters (KVN lines have at most 254).
void comment_lines(const std::string& text, std::vector<std::string>& out) {
  constexpr std::size_t kWidth = 240;
  std::string rest = text;
  while (rest.size() > kWidth) {
    std::size_t cut = rest.rfind(' ', kWidth);
    if (cut == std::string::npos || cut == 0) cut = kWidth;
    out.push_back(rest.substr(0, cut));
    rest = rest.substr(cut + (rest[cut] == ' ' ? 1 : 0));
  }
  out.push_back(rest);
}
bool same_state(const CartesianState<double>& a, const CartesianState<double>& b) {
  return a.r_km.x == b.r_km.x && a.r_km.y == b.r_km.y && a.r_km.z == b.r_km.z && a.v_km_s.x == b.v_km_s.x &&
         a.v_km_s.y == b.v_km_s.y && a.v_km_s.z == b.v_km_s.z;
}
}  // namespace

OemMessage mission_oem(const Scenario& s, const MissionResult& r, bool target, const std::string& creation_date) {
  OemMessage m;
  m.header.creation_date = creation_date;
  m.header.originator = "lotus";
  m.header.comments = {
      fmt::format("lotus {}: scenario '{}', forces {}; {} ephemeris", version(), r.scenario_name, r.forces,
                  target ? "target" : "chaser"),
      target ? std::string("one segment per mission phase while the target flies on its own (until the join)")
             : std::string("one segment per piece of a phase: a new segment at every phase boundary and every "
                           "impulse; at an impulse (and at the join) two segments share the epoch, the first ending "
                           "with the state before it, the next starting with the state after it")};
  // The instants where the chaser's state jumps: every burn of the flown phases (the history holds
  // the states just before and after it at that time) and the join at the end of a capture.
  std::vector<double> jumps, cuts;
  for (const PhaseResult& p : r.phases) {
    if (!target) {
      for (const BurnRecord& b : p.burns) jumps.push_back(b.t_s);
      if (p.kind == "capture") jumps.push_back(p.t_end_s);
    }
    if (&p != &r.phases.back()) cuts.push_back(p.t_end_s);
  }
  cuts.insert(cuts.end(), jumps.begin(), jumps.end());
  std::sort(jumps.begin(), jumps.end());
  std::sort(cuts.begin(), cuts.end());
  const auto in = [](const std::vector<double>& v, double t) { return std::binary_search(v.begin(), v.end(), t); };

  // The history's rows grouped by time: a group's first row is the state just before that instant,
  // its last the state just after (equal but at a jump).
  struct Point {
    double t_s;
    const CartesianState<double>* before;
    const CartesianState<double>* after;
  };
  std::vector<Point> pts;
  for (const HistoryRow& h : r.history) {
    if (target && !h.has_target) continue;
    const CartesianState<double>* st = target ? &h.target : &h.chaser;
    if (!pts.empty() && h.t_s < pts.back().t_s)
      throw std::logic_error(fmt::format("mission_oem: history row at {} s after one at {} s (rows are in time order)",
                                         h.t_s, pts.back().t_s));
    if (!pts.empty() && h.t_s == pts.back().t_s)
      pts.back().after = st;
    else
      pts.push_back({h.t_s, st, st});
  }
  if (pts.empty()) return m;

  const auto phase_at = [&](double t0, double t1) -> const PhaseResult* {
    const double mid = 0.5 * (t0 + t1);
    for (const PhaseResult& p : r.phases)
      if (mid < p.t_end_s || (t0 == t1 && t0 == p.t_end_s && &p == &r.phases.back())) return &p;
    return r.phases.empty() ? nullptr : &r.phases.back();
  };
  const auto labels_at = [&](double t) {
    std::string out;
    for (const PhaseResult& p : r.phases)
      for (const BurnRecord& b : p.burns)
        if (b.t_s == t) out += (out.empty() ? "" : ", ") + b.label;
    for (const PhaseResult& p : r.phases)
      if (p.kind == "capture" && p.t_end_s == t) out += (out.empty() ? "" : ", ") + std::string("the join");
    return out;
  };
  std::vector<OemSegment> segs;
  OemSegment cur;
  const auto add = [&](double t, const CartesianState<double>& st) {
    cur.states.push_back({r.epoch_tt_s + t, st.r_km, st.v_km_s, {}});
  };
  const auto close = [&](double t0, double t1) {
    OemMetadata& md = cur.meta;
    md.time_system = "UTC";
    drop_repeated_epochs(cur);  // lines within 0.5 us of each other print at one epoch
    md.object_name = target ? s.target.name : std::string("chaser");
    md.object_id = r.scenario_name + (target ? "-target" : "-chaser");
    md.center_name = "EARTH";
    md.ref_frame = "GCRF";
    md.start_tt_s = cur.states.front().tt_s;
    md.stop_tt_s = cur.states.back().tt_s;
    if (cur.states.size() > 1) {
      md.interpolation = "HERMITE";
      md.interpolation_degree = static_cast<int>(std::min<std::size_t>(7, cur.states.size() - 1));
    }
    if (const PhaseResult* p = phase_at(t0, t1))
      comment_lines(fmt::format("phase {} ({}, {})", p->name, p->kind, p->method), md.comments);
    if (in(jumps, t0)) comment_lines("starts after: " + labels_at(t0), md.comments);
    if (in(jumps, t1) && t1 > t0) comment_lines("ends before: " + labels_at(t1), md.comments);
    segs.push_back(std::move(cur));
    cur = OemSegment{};
  };
  double seg_start = pts.front().t_s;
  add(pts.front().t_s, *pts.front().after);
  for (std::size_t k = 1; k < pts.size(); ++k) {
    const Point& p = pts[k];
    if (in(cuts, p.t_s)) {
      add(p.t_s, *p.before);
      close(seg_start, p.t_s);
      seg_start = p.t_s;
      add(p.t_s, *p.after);
    } else {
      add(p.t_s, *p.after);
    }
  }
  // A last segment of one line is the state after an impulse at the very end (or a run that
  // stopped there): kept, without interpolation keywords.
  if (!(cur.states.size() == 1 && !segs.empty() && same_state(*pts.back().before, *pts.back().after))) {
    close(seg_start, pts.back().t_s);
  }
  m.segments = std::move(segs);
  return m;
}

std::vector<std::string> run_output_names() {
  return {"summary.json",     "table2_delta_v.md", "table2_delta_v.csv", "table3_ric.md", "table3_ric.csv", "budget.md",
          "capture_sweep.md", "capture_sweep.csv", "history.csv",        "chaser.oem",    "target.oem"};
}

}  // namespace lotus::studies
