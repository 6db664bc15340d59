#include "studies/chase/chase_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/time/time.hpp"
#include "optim/chase/chase_hops.hpp"
#include "optim/moo/pareto.hpp"
#include "studies/forces/presets.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/scenario/scenario_file.hpp"

namespace lotus::studies {

namespace {

constexpr const char* kWhere = "lotus chase";

ForceModel scenario_forces(const Scenario& sc, const std::string& preset, double epoch_tt_s, const BodyProperties& b) {
  ForceModel fm = force_preset(preset, epoch_tt_s, b, sc.file + ": propagator.forces", sc.propagator.hpop_degree);
  if (!fm.field) {  // the scenario's GM and Re for the point-mass and zonal presets (as lotus run)
    if (sc.propagator.mu_km3_s2 > 0.0) fm.gravity.model.mu_km3_s2 = sc.propagator.mu_km3_s2;
    if (sc.propagator.re_km > 0.0) fm.gravity.model.re_km = sc.propagator.re_km;
  }
  return fm;
}

std::string join(const std::vector<double>& v, const char* fmt_spec) {
  std::string s;
  for (double x : v) {
    if (!s.empty()) s += ';';
    s += fmt::format(fmt::runtime(fmt_spec), x);
  }
  return s;
}

}  // namespace

int chase_command(const ChaseCommandOptions& opt, std::ostream& out, std::ostream& log) {
  if (opt.max_outside < 1 || opt.max_outside > 5)
    throw InputError(kWhere, "--max-outside", std::to_string(opt.max_outside), "1 ... 5");
  if (opt.max_inside < 1 || opt.max_inside > 5)
    throw InputError(kWhere, "--max-inside", std::to_string(opt.max_inside), "1 ... 5");
  require_positive(kWhere, "--keep-out-m", opt.keep_out_m);
  if (!(opt.abort_horizon_h >= 0.0 && opt.abort_horizon_h <= 240.0))
    throw InputError(kWhere, "--abort-horizon-h", to_text(opt.abort_horizon_h), "0 ... 240 hours");
  for (double c : opt.time_caps_h)
    if (!(c > 0.0 && c < 1000.0)) throw InputError(kWhere, "--time-caps-h", to_text(c), "hours in (0, 1000)");
  Manifest manifest("chase");
  const Scenario sc = load_scenario(opt.file);
  manifest.add_input("scenario", opt.file);
  const PhaseSpec* chase = nullptr;
  for (const PhaseSpec& p : sc.phases)
    if (p.kind == "chase" && !chase) chase = &p;
  if (!chase || chase->hops_in_track_m.size() < 2)
    throw InputError(sc.file, "phase.kind", chase ? "chase" : "missing",
                     "a chase phase with at least two hops_in_track_m (the first and the last hold point)");
  optim::ChaseSettings s;
  s.start_m = std::abs(chase->hops_in_track_m.front());
  s.final_m = std::abs(chase->hops_in_track_m.back());
  s.keep_out_m = opt.keep_out_m;
  s.corridor_half_angle_deg = opt.corridor_deg;
  s.abort_horizon_s = opt.abort_horizon_h * 3600.0;
  // Bad settings (a sphere beyond the start, a corridor angle out of range) before any work.
  (void)optim::chase_cw_problem({optim::Approach::vbar_behind, 1, 1}, s, 1e-3);
  OutputFolder folder(opt.out_dir, opt.overwrite ? FolderMode::overwrite : FolderMode::fresh, "chase");

  const std::string preset = opt.forces.value_or(sc.propagator.forces);
  const double epoch_tt = iso8601_to_tt_s(sc.epoch_utc);
  optim::ChaseStart st;
  st.flight.epoch_tt_s = epoch_tt;
  st.flight.settings.rtol = sc.propagator.rtol;
  st.flight.settings.atol = sc.propagator.atol;
  st.flight.chaser_forces = scenario_forces(
      sc, preset, epoch_tt, {sc.chaser.cd, sc.chaser.drag_area_m2, sc.chaser.cr, sc.chaser.srp_area_m2});
  st.flight.target_forces = scenario_forces(
      sc, preset, epoch_tt, {sc.target.cd, sc.target.drag_area_m2, sc.target.cr, sc.target.srp_area_m2});
  manifest.add_preset_data(preset);
  st.mu_km3_s2 = st.flight.target_forces.gravity.model.mu_km3_s2;
  FlightContext fc;
  fc.epoch_tt_s = epoch_tt;
  fc.settings = st.flight.settings;
  st.target = mean_start(sc.target.orbit, initial_state(sc, sc.target.orbit, "target.orbit", epoch_tt, st.mu_km3_s2),
                         fc, st.flight.target_forces, st.mu_km3_s2, sc.propagator.semi_major_axis == "mean");
  st.target_mass_kg = sc.target.mass_kg;
  st.chaser_mass_kg = sc.chaser.dry_mass_kg + sc.chaser.propellant_kg;

  std::vector<double> caps_s = {1e12};
  for (double c : opt.time_caps_h) caps_s.push_back(c * 3600.0);
  struct Row {
    optim::ChaseConfig config;
    double cap_s;
    optim::ChasePlan plan;
  };
  std::vector<Row> rows;
  for (optim::Approach ap : {optim::Approach::vbar_behind, optim::Approach::vbar_ahead, optim::Approach::rbar_below})
    for (int no = 1; no <= opt.max_outside; ++no)
      for (int ni = 1; ni <= opt.max_inside; ++ni)
        for (double cap : caps_s) {
          optim::ChaseSettings sk = s;
          sk.max_time_s = cap;
          const optim::ChaseConfig cfg{ap, no, ni};
          // The optimum without the bound (the first cap) starts the bounded solves.
          const optim::ChasePlan* free_plan = nullptr;
          if (cap < 1e11) {
            for (auto it = rows.rbegin(); it != rows.rend(); ++it)
              if (it->config.approach == ap && it->config.hops_outside == no && it->config.hops_inside == ni &&
                  it->cap_s > 1e11) {
                free_plan = it->plan.accepted() ? &it->plan : nullptr;
                break;
              }
          }
          Row r{cfg, cap, {}};
          if (free_plan && free_plan->time_s <= cap) {
            r.plan = *free_plan;  // the bound is not active: the same optimum
            r.plan.settings.max_time_s = cap;
            r.plan.message = "accepted (bound inactive: the optimum without the bound)";
          } else {
            if (free_plan) sk.warm_start = optim::decision_vector(*free_plan);
            r.plan = optim::solve_chase(st, cfg, sk);
          }
          if (!opt.quiet)
            log << fmt::format("chase: {} {}+{} hops, bound {}: {} ({:.4f} m/s, {:.2f} h)\n", optim::to_string(ap), no,
                               ni, cap < 1e11 ? fmt::format("{:g} h", cap / 3600.0) : std::string("none"),
                               r.plan.message, r.plan.dv_m_s, r.plan.time_s / 3600.0);
          rows.push_back(std::move(r));
        }

  // The front: accepted plans no other accepted plan beats in both delta-v and time.
  optim::PointSet pts;
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].plan.accepted()) {
      pts.push_back({rows[k].plan.dv_m_s, rows[k].plan.time_s});
      idx.push_back(k);
    }
  std::vector<std::size_t> front;
  for (std::size_t a = 0; a < pts.size(); ++a) {
    bool dominated = false;
    for (std::size_t b = 0; b < pts.size() && !dominated; ++b)
      dominated = b != a && (optim::dominates(pts[b], pts[a]) || (pts[b] == pts[a] && b < a));
    if (!dominated) front.push_back(idx[a]);
  }
  std::sort(front.begin(), front.end(),
            [&](std::size_t a, std::size_t b) { return rows[a].plan.time_s < rows[b].plan.time_s; });

  const std::string header =
      "approach,hops_outside,hops_inside,time_cap_h,status,accepted,message,dv_m_s,dv_cw_m_s,time_h,hold_m,"
      "duration_orbits,hop_dv_m_s,abort_min_m,corridor,final_ric_m,ipopt_iterations,corrections\n";
  auto csv_row = [&](const Row& r) {
    const optim::ChasePlan& p = r.plan;
    std::vector<double> orbits, hop_dv, abort_min;
    for (double d : p.duration_s) orbits.push_back(d / p.period_s);
    double corridor = -1e300;
    for (const optim::HopRecord& h : p.hops) {
      hop_dv.push_back(h.dv_m_s);
      if (!h.inside) abort_min.push_back(h.abort_min_m);
      if (h.inside) corridor = std::max(corridor, h.corridor);
    }
    return fmt::format("{},{},{},{},{},{},{},{:.6f},{:.6f},{:.6f},{},{},{},{},{:.5f},{:.5f};{:.5f};{:.5f},{},{}\n",
                       optim::to_string(r.config.approach), r.config.hops_outside, r.config.hops_inside,
                       r.cap_s < 1e11 ? fmt::format("{:g}", r.cap_s / 3600.0) : std::string("none"),
                       optim::to_string(p.status), p.accepted() ? 1 : 0, p.message, p.dv_m_s, p.dv_cw_m_s,
                       p.time_s / 3600.0, join(p.hold_m, "{:.3f}"), join(orbits, "{:.5f}"), join(hop_dv, "{:.5f}"),
                       join(abort_min, "{:.3f}"), corridor, p.final_pos_m.x, p.final_pos_m.y, p.final_pos_m.z,
                       p.iterations, p.corrections);
  };
  std::string all = header, fr = header;
  for (const Row& r : rows) all += csv_row(r);
  for (std::size_t k : front) fr += csv_row(rows[k]);
  folder.write("chase_plans.csv", all, "every solve of the chase hop problem, with its status");
  folder.write("chase_front.csv", fr, "the accepted plans no other accepted plan beats in delta-v and time");

  nlohmann::json j;
  j["scenario"] = sc.name;
  j["file"] = sc.file;
  j["forces"] = preset;
  j["settings"] = {{"start_m", s.start_m},
                   {"final_m", s.final_m},
                   {"keep_out_m", s.keep_out_m},
                   {"corridor_half_angle_deg", s.corridor_half_angle_deg},
                   {"abort_horizon_s", s.abort_horizon_s},
                   {"time_caps_h", opt.time_caps_h},
                   {"max_outside", opt.max_outside},
                   {"max_inside", opt.max_inside},
                   {"chaser_mass_kg", st.chaser_mass_kg},
                   {"debris_mass_kg", st.target_mass_kg},
                   {"differential_in_track_m_s2", optim::differential_in_track_m_s2(st)}};
  j["solves"] = rows.size();
  j["accepted"] = idx.size();
  nlohmann::json best = nlohmann::json::object();
  for (optim::Approach ap : {optim::Approach::vbar_behind, optim::Approach::vbar_ahead, optim::Approach::rbar_below}) {
    const Row* b = nullptr;
    for (const Row& r : rows)
      if (r.config.approach == ap && r.plan.accepted() && (!b || r.plan.dv_m_s < b->plan.dv_m_s)) b = &r;
    if (b)
      best[std::string(optim::to_string(ap))] = {{"dv_m_s", b->plan.dv_m_s},
                                                 {"time_h", b->plan.time_s / 3600.0},
                                                 {"hops_outside", b->config.hops_outside},
                                                 {"hops_inside", b->config.hops_inside},
                                                 {"hold_m", b->plan.hold_m}};
  }
  j["least_propellant_per_approach"] = best;
  // The scenario's own hops (lotus run's chase after the phasing: V-bar holds at |hops_in_track_m|,
  // each hop hop_duration_s, or 0.4 orbits) flown by the same machinery, every hop's one-day free
  // drift measured (a sphere of 1.06 x final_m stands in for "none": every hop but the last is
  // then checked), against the keep-out sphere and corridor of this run.
  {
    std::vector<double> holds;
    for (double h : chase->hops_in_track_m) holds.push_back(std::abs(h));
    optim::ChaseSettings sb = s;
    sb.keep_out_m = 1.06 * s.final_m;
    const optim::ChaseConfig cb{optim::Approach::vbar_behind, static_cast<int>(holds.size()) - 2, 1};
    const double a_km = cartesian_to_keplerian(st.target, st.mu_km3_s2).a_km;
    const double period = two_pi * std::sqrt(a_km * a_km * a_km / st.mu_km3_s2);
    const std::vector<double> durations(holds.size() - 1,
                                        chase->hop_duration_s > 0.0 ? chase->hop_duration_s : 0.4 * period);
    nlohmann::json mj;
    if (cb.hops_outside >= 1) {
      const optim::ChasePlan m = optim::fly_chase_plan(st, cb, sb, holds, durations);
      nlohmann::json hops = nlohmann::json::array();
      for (const optim::HopRecord& h : m.hops)
        hops.push_back(
            {{"from_m", h.from_m},
             {"to_m", h.to_m},
             {"dv_m_s", h.dv_m_s},
             {"drift_min_m", h.inside ? nlohmann::json("not measured (last hop)") : nlohmann::json(h.abort_min_m)},
             {"ends_inside_keep_out", h.to_m < s.keep_out_m}});
      mj = {{"dv_m_s", m.dv_m_s}, {"time_h", m.time_s / 3600.0}, {"hops", hops}, {"box_met", m.box_met}};
    } else {
      mj = "fewer than three hold points: not compared";
    }
    j["scenario_hops"] = mj;
  }
  nlohmann::json fj = nlohmann::json::array();
  for (std::size_t k : front)
    fj.push_back({{"approach", std::string(optim::to_string(rows[k].config.approach))},
                  {"hops_outside", rows[k].config.hops_outside},
                  {"hops_inside", rows[k].config.hops_inside},
                  {"dv_m_s", rows[k].plan.dv_m_s},
                  {"time_h", rows[k].plan.time_s / 3600.0}});
  j["front"] = fj;
  j["status"] = idx.empty() ? "no plan accepted" : "completed";
  folder.write("chase_summary.json", j.dump(2) + "\n", "settings, the best plan per approach, the front");
  manifest.details() = {{"scenario", sc.name}, {"forces", preset}};
  manifest.write(folder);
  if (opt.json) {
    out << j.dump(2) << "\n";
  } else {
    out << fmt::format("lotus chase: {} ({}), forces {}: {} solves, {} accepted, {} on the front\n", sc.name, sc.file,
                       preset, rows.size(), idx.size(), front.size());
    for (std::size_t k : front)
      out << fmt::format("  {:12s} {}+{} hops  {:8.4f} m/s  {:6.2f} h\n", optim::to_string(rows[k].config.approach),
                         rows[k].config.hops_outside, rows[k].config.hops_inside, rows[k].plan.dv_m_s,
                         rows[k].plan.time_s / 3600.0);
    out << "  files: " << opt.out_dir << "\n";
  }
  return idx.empty() ? 1 : 0;
}

}  // namespace lotus::studies
