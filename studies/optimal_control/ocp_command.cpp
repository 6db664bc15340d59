#include "studies/optimal_control/ocp_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/elements/mean_elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "core/time/time.hpp"
#include "optim/collocation/low_thrust_ocp.hpp"
#include "studies/forces/presets.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/scenario/scenario_file.hpp"
#include "studies/start/start_reader.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"

namespace lotus::studies {

namespace {

namespace fs = std::filesystem;
constexpr const char* kWhere = "lotus ocp";

/// Where the solution thrusts: time averages over the segments (each segment's control at its
/// midpoint) of eta |u| (thrust), eta u_i (in-track), eta u_c (cross-track), in 12 bins of the
/// argument of latitude from the ascending node (bin 0: [0, 30) deg), and of eta |u| in four
/// quarters of the time of flight; the shares of the impulse in each RIC axis.
nlohmann::json structure(const optim::OcpTrajectory& t) {
  constexpr int nb = 12;
  std::array<double, nb> thr{}, in{}, cr{}, cnt{};
  std::array<double, 4> quarter{}, qcnt{};
  double sr = 0.0, si = 0.0, sc = 0.0, sn = 0.0;
  const std::size_t segs = (t.t_s.size() - 1) / 2;
  for (std::size_t k = 0; k < segs; ++k) {
    const std::size_t j = 2 * k + 1;
    const ModifiedEquinoctial<double>& m = t.mee[j];
    const double theta = std::fmod(std::fmod(m.L - std::atan2(m.k, m.h), two_pi) + two_pi, two_pi);
    const int b = std::min(nb - 1, static_cast<int>(theta / two_pi * nb));
    const Vec3<double>& u = t.dir_ric[j];
    const double e = t.throttle[j], nu = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
    thr[b] += e * nu, in[b] += e * u.y, cr[b] += e * u.z, cnt[b] += 1.0;
    const int q = std::min(3, static_cast<int>(4 * k / segs));
    quarter[q] += e * nu, qcnt[q] += 1.0;
    sr += e * std::abs(u.x), si += e * std::abs(u.y), sc += e * std::abs(u.z), sn += e * nu;
  }
  auto avg = [](auto v, auto c) {
    std::vector<double> r;
    for (std::size_t i = 0; i < v.size(); ++i) r.push_back(c[i] > 0.0 ? v[i] / c[i] : 0.0);
    return r;
  };
  return {{"arg_lat_bins_deg", "12 bins of 30 deg from the ascending node"},
          {"thrust_by_arg_lat", avg(thr, cnt)},
          {"in_track_by_arg_lat", avg(in, cnt)},
          {"cross_track_by_arg_lat", avg(cr, cnt)},
          {"thrust_by_quarter_of_tof", avg(quarter, qcnt)},
          {"share_radial", sn > 0.0 ? sr / sn : 0.0},
          {"share_in_track", sn > 0.0 ? si / sn : 0.0},
          {"share_cross_track", sn > 0.0 ? sc / sn : 0.0}};
}

std::string join(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + fmt::format("{:g}", v[i]);
  return s;
}

}  // namespace

int ocp_command(const OcpCommandOptions& opt, std::ostream& out, std::ostream& log) {
  if (opt.forces != "j2" && opt.forces != "two-body") throw InputError(kWhere, "--forces", opt.forces, "j2 | two-body");
  if (opt.raan != "free" && opt.raan != "moving") throw InputError(kWhere, "--raan", opt.raan, "free | moving");
  if (opt.tof_days.empty())
    throw InputError(kWhere, "--tof-days", "(empty)",
                     "a comma-separated list of times of flight in days, each in (0, 30]");
  for (double t : opt.tof_days)
    if (!(t > 0.0 && t <= 30.0))
      throw InputError(kWhere, "--tof-days", join(opt.tof_days), "each time of flight in (0, 30] days");
  if (opt.nodes_per_rev < 4 || opt.nodes_per_rev > 200)
    throw InputError(kWhere, "--nodes-per-rev", std::to_string(opt.nodes_per_rev), "an integer in 4 ... 200");
  if (opt.max_iter < 1) throw InputError(kWhere, "--max-iter", std::to_string(opt.max_iter), "an integer >= 1");
  std::vector<double> tofs = opt.tof_days;
  std::sort(tofs.begin(), tofs.end());
  tofs.erase(std::unique(tofs.begin(), tofs.end()), tofs.end());

  const Scenario sc = load_scenario(opt.file);
  // Before any solve: the folder writable, locked, no earlier files unless --overwrite.
  OutputFolder folder(opt.out_dir, folder_mode(opt.overwrite, false, kWhere), "ocp",
                      {"front_optimal_control.csv", "ocp_summary.json"});
  Manifest manifest("ocp");
  manifest.add_input("scenario", opt.file);
  if (sc.phases.empty() || sc.phases.front().kind != "transfer")
    throw InputError(sc.file, "phase[0].kind", sc.phases.empty() ? "no phase" : sc.phases.front().kind,
                     "transfer (lotus ocp solves the scenario's first phase, its transfer leg)");
  const OrbitSpec& o = sc.chaser.orbit;
  const OrbitSpec& t = sc.target.orbit;
  if (!o.is_elements() || !t.is_elements())
    throw InputError(sc.file, !o.is_elements() ? "chaser.orbit" : "target.orbit",
                     !o.is_elements() ? start_form(o) : start_form(t),
                     "orbital elements (a_km, e, i_deg, ...): lotus ocp takes no TLE or Cartesian start");
  const PhaseSpec& ph = sc.phases.front();
  const double epoch_tt_s = iso8601_to_tt_s(sc.epoch_utc);
  const ForceModel forces =
      force_preset(opt.forces, epoch_tt_s, {sc.chaser.cd, sc.chaser.drag_area_m2, sc.chaser.cr, sc.chaser.srp_area_m2},
                   std::string(kWhere) + ": --forces", sc.propagator.hpop_degree);
  const double mu = forces.gravity.model.mu_km3_s2, re_km = forces.gravity.model.re_km;
  const double j2 = opt.forces == "j2" ? forces.gravity.model.j[2] : 0.0;

  // The start, as lotus pareto's legs (pareto_command.cpp set_up).
  FlightContext fc;
  fc.epoch_tt_s = epoch_tt_s;
  fc.settings.rtol = sc.propagator.rtol;
  fc.settings.atol = sc.propagator.atol;
  const CartesianState<double> st = mean_start(o, initial_state(sc, o, "chaser.orbit", epoch_tt_s, mu), fc, forces, mu,
                                               sc.propagator.semi_major_axis == "mean");
  Body b{0.0, st, sc.chaser.dry_mass_kg + sc.chaser.propellant_kg};
  if (ph.coast_before_s > 0.0) b = coast_to(fc, forces, b, ph.coast_before_s);

  optim::LowThrustOcp base;
  base.mu_km3_s2 = mu;
  base.re_km = re_km;
  base.j2 = j2;
  base.start = b.s;
  base.mass_kg = b.mass_kg;
  base.thrust_n = sc.thruster.thrust_n;
  base.isp_s = sc.thruster.isp_s;
  base.target.a_km = t.a_km;
  base.target.e = t.e;
  base.target.i_rad = t.i_deg * rad_per_deg;
  base.target.a_tol_km = ph.law.a_tol_km;
  base.target.e_tol = ph.law.e_tol;
  base.target.i_tol_rad = ph.law.i_tol_deg * rad_per_deg;
  base.target.mean_j2 = j2 > 0.0;
  const bool moving = opt.raan == "moving";
  const double node_rate = j2 > 0.0 ? j2_node_rate_rad_s(mu, re_km, j2, t.a_km, t.e, t.i_deg * rad_per_deg) : 0.0;
  const Keplerian<double> k0 = cartesian_to_keplerian(b.s, mu);
  const double period_s = two_pi * std::sqrt(k0.a_km * k0.a_km * k0.a_km / mu);

  const double c_m_s = sc.thruster.isp_s * g0_m_s2;
  const double di = std::abs(t.i_deg - o.i_deg) * rad_per_deg;
  const double imp_dv = hohmann_plane_change_optimal(mu, o.a_km, t.a_km, di).total_km_s() * 1e3;
  const double edel_dv = edelbaum_dv(mu, o.a_km, t.a_km, di) * 1e3;
  auto prop = [&](double dv) { return base.mass_kg * (1.0 - std::exp(-dv / c_m_s)); };
  if (!opt.quiet)
    log << fmt::format(
        "ocp: {} ({} forces, RAAN {}), start mass {:.3f} kg, {} times of flight, {} segments per "
        "revolution; impulsive optimum {:.2f} m/s ({:.4f} kg), Edelbaum {:.2f} m/s ({:.4f} kg)\n",
        opt.file, opt.forces, opt.raan, base.mass_kg, tofs.size(), opt.nodes_per_rev, imp_dv, prop(imp_dv), edel_dv,
        prop(edel_dv));

  struct Row {
    double tof_d;
    optim::OcpSolution s;
    double solve_s;
    std::string guess;
    std::array<double, 4> reflown{};
    double reflown_mass_kg = 0.0;
    int segments = 0;
    double alternative_dv_m_s = 0.0;  ///< the other start's result (NaN: none)
    std::string alternative_status{};
  };
  std::vector<Row> rows;
  const optim::LowThrustOcp* prev_ocp = nullptr;
  optim::LowThrustOcp prev_store;
  optim::OcpTrajectory prev_traj;
  bool all_ok = true;
  const auto t_all = std::chrono::steady_clock::now();
  for (double tof_d : tofs) {
    optim::LowThrustOcp p = base;
    p.tof_s = tof_d * 86400.0;
    p.segments = std::max(4, static_cast<int>(std::ceil(p.tof_s / period_s * opt.nodes_per_rev)));
    if (moving) {
      p.target.raan_on = true;
      p.target.raan_rad = t.raan_deg * rad_per_deg + node_rate * (b.t_s + p.tof_s);
      p.target.raan_tol_rad = ph.law.i_tol_deg * rad_per_deg;
    }
    optim::OcpOptions oo;
    oo.max_iter = opt.max_iter;
    const auto t0 = std::chrono::steady_clock::now();
    Row row{tof_d, {}, 0.0, "", {}, 0.0, p.segments, 0.0, ""};
    // Both starts (the problem has local optima: measured up to 0.4 % apart), the better
    // converged one kept.
    row.s = optim::solve_low_thrust_ocp(p, optim::steering_guess(p), oo);
    row.guess = "steering";
    row.alternative_dv_m_s = std::numeric_limits<double>::quiet_NaN();
    if (prev_ocp) {
      optim::OcpSolution w = optim::solve_low_thrust_ocp(p, optim::warm_guess(p, *prev_ocp, prev_traj), oo);
      const bool better = w.converged && (!row.s.converged || w.propellant_kg < row.s.propellant_kg);
      row.alternative_dv_m_s = better ? row.s.dv_m_s : w.dv_m_s;
      row.alternative_status = std::string(optim::to_string(better ? row.s.status : w.status));
      if (better) {
        row.s = std::move(w);
        row.guess = "warm";
      }
    }
    row.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const optim::ReflownEnd re = optim::reflow_controls(p, row.s.traj);
    row.reflown = optim::terminal_elements(p, cartesian_to_mee(re.state, mu));
    row.reflown_mass_kg = re.mass_kg;
    if (row.s.converged) {
      prev_store = p;
      prev_ocp = &prev_store;
      prev_traj = row.s.traj;
    } else {
      all_ok = false;
    }
    if (!opt.quiet)
      log << fmt::format(
          "ocp: tof {:.3f} d: {} ({} guess), {:.4f} kg, {:.2f} m/s, {:.2f} revolutions, thrust "
          "fraction {:.3f}, {} iterations, {:.1f} s; reflown a {:+.3f} km, i {:+.5f} deg\n",
          tof_d, optim::to_string(row.s.status), row.guess, row.s.propellant_kg, row.s.dv_m_s, row.s.revolutions,
          row.s.thrust_fraction, row.s.iterations, row.solve_s, row.reflown[0] - row.s.final_a_km,
          (row.reflown[2] - row.s.final_i_rad) * deg_per_rad);
    rows.push_back(std::move(row));
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();

  const std::string csv = (fs::path(opt.out_dir) / "front_optimal_control.csv").string();
  {
    std::ostringstream f;
    f << "tof_d,propellant_kg,dv_m_s,revolutions,thrust_fraction,status,solve_s\n";
    for (const Row& r : rows)
      f << fmt::format("{},{},{},{},{},{},{:.3f}\n", r.tof_d, r.s.propellant_kg, r.s.dv_m_s, r.s.revolutions,
                       r.s.thrust_fraction, optim::to_string(r.s.status), r.solve_s);
    folder.write("front_optimal_control.csv", f.str());  // atomic, checked (OutputError)
  }
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["file"] = sc.file;
  j["forces"] = opt.forces;
  j["raan"] = opt.raan;
  j["method"] = "Hermite-Simpson collocation (separated) in modified equinoctial elements, Ipopt (exact Hessian)";
  j["nodes_per_rev"] = opt.nodes_per_rev;
  j["start_mass_kg"] = base.mass_kg;
  j["thrust_n"] = base.thrust_n;
  j["isp_s"] = base.isp_s;
  j["start_osculating"] = {
      {"a_km", k0.a_km}, {"e", k0.e}, {"i_deg", k0.i * deg_per_rad}, {"raan_deg", k0.raan * deg_per_rad}};
  j["target"] = {{"a_km", t.a_km},
                 {"e", t.e},
                 {"i_deg", t.i_deg},
                 {"a_tol_km", ph.law.a_tol_km},
                 {"e_tol", ph.law.e_tol},
                 {"i_tol_deg", ph.law.i_tol_deg},
                 {"elements", j2 > 0.0 ? "first-order J2 mean" : "osculating"},
                 {"raan_deg_at_epoch", t.raan_deg},
                 {"node_rate_deg_day", node_rate * deg_per_rad * 86400.0}};
  j["impulsive_optimum"] = {{"dv_m_s", imp_dv}, {"propellant_kg", prop(imp_dv)}};
  j["edelbaum"] = {{"dv_m_s", edel_dv}, {"propellant_kg", prop(edel_dv)}};
  j["total_s"] = total_s;
  nlohmann::json ra = nlohmann::json::array();
  for (const Row& r : rows)
    ra.push_back(
        {{"tof_d", r.tof_d},
         {"status", std::string(optim::to_string(r.s.status))},
         {"converged", r.s.converged},
         {"guess", r.guess},
         {"other_guess",
          {{"dv_m_s", std::isnan(r.alternative_dv_m_s) ? nlohmann::json() : nlohmann::json(r.alternative_dv_m_s)},
           {"status", r.alternative_status}}},
         {"segments", r.segments},
         {"iterations", r.s.iterations},
         {"max_violation", r.s.max_violation},
         {"propellant_kg", r.s.propellant_kg},
         {"dv_m_s", r.s.dv_m_s},
         {"revolutions", r.s.revolutions},
         {"thrust_fraction", r.s.thrust_fraction},
         {"solve_s", r.solve_s},
         {"final",
          {{"a_km", r.s.final_a_km},
           {"e", r.s.final_e},
           {"i_deg", r.s.final_i_rad * deg_per_rad},
           {"raan_deg", r.s.final_raan_rad * deg_per_rad}}},
         {"reflown_dop853",
          {{"a_km", r.reflown[0]},
           {"e", r.reflown[1]},
           {"i_deg", r.reflown[2] * deg_per_rad},
           {"raan_deg", r.reflown[3] * deg_per_rad},
           {"mass_kg", r.reflown_mass_kg},
           {"da_km", r.reflown[0] - r.s.final_a_km},
           {"de", r.reflown[1] - r.s.final_e},
           {"di_deg", (r.reflown[2] - r.s.final_i_rad) * deg_per_rad}}},
         {"structure", structure(r.s.traj)}});
  j["rows"] = ra;
  j["files"] = {"front_optimal_control.csv", "ocp_summary.json"};
  folder.write("ocp_summary.json", j.dump(2) + "\n");
  manifest.details() = {{"scenario", sc.name},
                        {"forces", opt.forces},
                        {"raan", opt.raan},
                        {"nodes_per_rev", opt.nodes_per_rev},
                        {"tof_days", tofs}};
  manifest.write(folder);  // last
  if (opt.json) {
    out << j.dump(2) << "\n";
  } else {
    out << fmt::format("lotus ocp: {} ({} forces, RAAN {}), {:.1f} s\n", sc.name, opt.forces, opt.raan, total_s);
    out << "  tof_d  propellant_kg  dv_m_s  revolutions  thrust_fraction  status\n";
    for (const Row& r : rows)
      out << fmt::format("  {:5.2f}  {:13.4f}  {:6.2f}  {:11.2f}  {:15.3f}  {}\n", r.tof_d, r.s.propellant_kg,
                         r.s.dv_m_s, r.s.revolutions, r.s.thrust_fraction, optim::to_string(r.s.status));
    out << "  written: " << csv << ", ocp_summary.json\n";
  }
  return all_ok ? 0 : 1;
}

}  // namespace lotus::studies
