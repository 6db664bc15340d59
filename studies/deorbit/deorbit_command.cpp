#include "studies/deorbit/deorbit_command.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/errors/input_error.hpp"
#include "core/time/time.hpp"
#include "studies/deorbit/deorbit_trade.hpp"
#include "studies/forces/presets.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/scenario/scenario_file.hpp"

namespace lotus::studies {

namespace {
constexpr const char* kWhere = "lotus deorbit";
constexpr double kYear_s = 365.25 * 86400.0;

/// "yes" (re-entered within the rule), "no" (still up at the rule's end, or re-entered later),
/// "unknown" (the decay span ended before the rule's).
std::string rule_met(const DeorbitRow& r, double years, double span_s) {
  if (r.outcome.rfind("failed", 0) == 0) return "no";
  if (r.reentered) return r.reentry_s <= years * kYear_s ? "yes" : "no";
  return span_s >= years * kYear_s ? "no" : "unknown";
}
}  // namespace

int deorbit_command(const DeorbitCommandOptions& opt, std::ostream& out, std::ostream& log) {
  if (opt.rule_years != 5.0 && opt.rule_years != 25.0)
    throw InputError(kWhere, "--rule", to_text(opt.rule_years), "5 or 25 (years to re-entry)");
  if (!(opt.decay_days > 0.0 && opt.decay_days <= 25 * 365.25))
    throw InputError(kWhere, "--decay-days", to_text(opt.decay_days), "in (0, 9131.25] days (25 years)");
  for (const std::string& l : opt.laws)
    if (l != "dag" && l != "qlaw") throw InputError(kWhere, "--laws", l, "dag, qlaw (comma-separated) or none");
  Manifest manifest("deorbit");
  DeorbitSetup setup;
  setup.scenario = load_scenario(opt.file);
  manifest.add_input("scenario", opt.file);
  const Scenario& sc = setup.scenario;
  setup.forces = opt.forces.value_or(sc.propagator.forces);
  setup.epoch_tt_s = iso8601_to_tt_s(sc.epoch_utc);
  setup.chaser_mass_kg = sc.chaser.dry_mass_kg + sc.chaser.propellant_kg;
  setup.decay_span_s = opt.decay_days * 86400.0;
  for (const PhaseSpec& p : sc.phases)
    if (p.kind == "decay") {
      setup.entry_altitude_km = p.end_altitude_km;
      break;
    }
  OutputFolder folder(opt.out_dir, opt.overwrite ? FolderMode::overwrite : FolderMode::fresh, "deorbit");
  manifest.add_preset_data(setup.forces);

  // The debris's orbit at the epoch (lotus run's set-up).
  const ForceModel fm_target = stack_forces(setup, sc.target.drag_area_m2);
  const double mu = fm_target.gravity.model.mu_km3_s2;
  FlightContext fc;
  fc.epoch_tt_s = setup.epoch_tt_s;
  fc.settings.rtol = sc.propagator.rtol;
  fc.settings.atol = sc.propagator.atol;
  setup.start = mean_start(sc.target.orbit, initial_state(sc, sc.target.orbit, "target.orbit", setup.epoch_tt_s, mu),
                           fc, fm_target, mu, sc.propagator.semi_major_axis == "mean");

  struct Job {
    DeorbitPlan plan;
    double mass, area;
    std::size_t forces;
  };
  std::vector<double> areas = sc.sweep.debris_area_m2, masses = sc.sweep.debris_mass_kg;
  if (std::find(areas.begin(), areas.end(), sc.target.drag_area_m2) == areas.end())
    areas.push_back(sc.target.drag_area_m2);
  std::vector<ForceModel> forces;
  forces.reserve(areas.size());
  for (double a : areas) forces.push_back(stack_forces(setup, a));
  auto forces_of = [&](double a) {
    return static_cast<std::size_t>(std::find(areas.begin(), areas.end(), a) - areas.begin());
  };
  std::vector<Job> jobs;
  std::vector<std::pair<double, double>> debris;
  for (double m : masses)
    for (double a : sc.sweep.debris_area_m2) debris.emplace_back(m, a);
  const std::pair<double, double> nominal{sc.target.mass_kg, sc.target.drag_area_m2};
  if (std::find(debris.begin(), debris.end(), nominal) == debris.end()) debris.push_back(nominal);
  for (const auto& [m, a] : debris) {
    for (double h : opt.perigees_km) jobs.push_back({{"single-burn", h}, m, a, forces_of(a)});
    for (double h : opt.circles_km) jobs.push_back({{"hohmann", h}, m, a, forces_of(a)});
  }
  for (const std::string& l : opt.laws)
    for (double h : opt.circles_km) jobs.push_back({{l, h}, nominal.first, nominal.second, forces_of(nominal.second)});
  // Check every plan before the work (a bad altitude is an InputError, exit 2).
  const double alt0 = norm(setup.start.r_km) - fm_target.gravity.model.re_km;
  for (const Job& j : jobs)
    if (!(j.plan.altitude_km > 0.0 && j.plan.altitude_km < alt0))
      throw InputError(kWhere, j.plan.method == "single-burn" ? "--perigees-km" : "--circles-km",
                       to_text(j.plan.altitude_km), fmt::format("altitudes in (0, {:.1f}) km", alt0));

  std::vector<DeorbitRow> rows(jobs.size());
  {
    std::unique_ptr<tbb::global_control> gc;
    if (opt.threads > 0)
      gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, opt.threads);
    tbb::parallel_for(std::size_t(0), jobs.size(), [&](std::size_t k) {
      rows[k] = fly_deorbit(setup, jobs[k].plan, jobs[k].mass, jobs[k].area, forces[jobs[k].forces]);
    });
  }
  if (!opt.quiet)
    for (const DeorbitRow& r : rows)
      log << fmt::format("deorbit: {} {:g} km, debris {:g} kg {:g} m^2: {:.2f} m/s, {:.3f} kg, {} after {:.2f} d\n",
                         r.plan.method, r.plan.altitude_km, r.debris_mass_kg, r.debris_area_m2, r.dv_m_s,
                         r.propellant_kg, r.outcome, r.reentry_s / 86400.0);

  std::string csv =
      "method,altitude_km,debris_mass_kg,debris_area_m2,dv_m_s,propellant_kg,manoeuvre_h,reentry_d,outcome,"
      "leg_outcome,rule_5yr,rule_25yr\n";
  for (const DeorbitRow& r : rows)
    csv += fmt::format("{},{:g},{:g},{:g},{:.6f},{:.6f},{:.4f},{:.4f},{},{},{},{}\n", r.plan.method, r.plan.altitude_km,
                       r.debris_mass_kg, r.debris_area_m2, r.dv_m_s, r.propellant_kg, r.manoeuvre_s / 3600.0,
                       r.reentry_s / 86400.0, r.outcome, r.leg_outcome, rule_met(r, 5.0, setup.decay_span_s),
                       rule_met(r, 25.0, setup.decay_span_s));
  folder.write("deorbit_trade.csv", csv, "every de-orbit plan for every debris, with the disposal rules");

  // The scenario debris's front among the plans that meet the rule.
  std::vector<std::size_t> ok;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (rows[k].debris_mass_kg == nominal.first && rows[k].debris_area_m2 == nominal.second &&
        rule_met(rows[k], opt.rule_years, setup.decay_span_s) == "yes")
      ok.push_back(k);
  std::vector<std::size_t> front;
  for (std::size_t a : ok) {
    bool dominated = false;
    for (std::size_t b : ok)
      dominated = dominated ||
                  (b != a && rows[b].propellant_kg <= rows[a].propellant_kg && rows[b].reentry_s <= rows[a].reentry_s &&
                   (rows[b].propellant_kg < rows[a].propellant_kg || rows[b].reentry_s < rows[a].reentry_s));
    if (!dominated) front.push_back(a);
  }
  std::sort(front.begin(), front.end(),
            [&](std::size_t a, std::size_t b) { return rows[a].reentry_s < rows[b].reentry_s; });
  std::string fcsv = "method,altitude_km,dv_m_s,propellant_kg,reentry_d\n";
  nlohmann::json fj = nlohmann::json::array();
  for (std::size_t k : front) {
    const DeorbitRow& r = rows[k];
    fcsv += fmt::format("{},{:g},{:.6f},{:.6f},{:.4f}\n", r.plan.method, r.plan.altitude_km, r.dv_m_s, r.propellant_kg,
                        r.reentry_s / 86400.0);
    fj.push_back({{"method", r.plan.method},
                  {"altitude_km", r.plan.altitude_km},
                  {"dv_m_s", r.dv_m_s},
                  {"propellant_kg", r.propellant_kg},
                  {"reentry_d", r.reentry_s / 86400.0}});
  }
  folder.write("deorbit_front.csv", fcsv, "the scenario debris's plans meeting the rule, non-dominated");

  // Per debris: the least propellant that meets the rule.
  nlohmann::json per = nlohmann::json::array();
  bool all_met = true;
  for (const auto& [m, a] : debris) {
    const DeorbitRow* best = nullptr;
    for (const DeorbitRow& r : rows)
      if (r.debris_mass_kg == m && r.debris_area_m2 == a && rule_met(r, opt.rule_years, setup.decay_span_s) == "yes" &&
          (!best || r.propellant_kg < best->propellant_kg))
        best = &r;
    all_met = all_met && best;
    per.push_back({{"debris_mass_kg", m},
                   {"debris_area_m2", a},
                   {"cheapest", best ? nlohmann::json{{"method", best->plan.method},
                                                      {"altitude_km", best->plan.altitude_km},
                                                      {"propellant_kg", best->propellant_kg},
                                                      {"dv_m_s", best->dv_m_s},
                                                      {"reentry_d", best->reentry_s / 86400.0}}
                                     : nlohmann::json("no plan meets the rule")}});
  }
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["file"] = sc.file;
  j["forces"] = setup.forces;
  j["rule_years"] = opt.rule_years;
  j["decay_days"] = opt.decay_days;
  j["entry_altitude_km"] = setup.entry_altitude_km;
  j["chaser_mass_kg"] = setup.chaser_mass_kg;
  j["start_altitude_km"] = alt0;
  j["nominal_debris"] = {nominal.first, nominal.second};
  j["rows"] = rows.size();
  j["front"] = fj;
  j["cheapest_per_debris"] = per;
  j["status"] = all_met ? "completed" : "some debris has no plan meeting the rule";
  folder.write("deorbit_summary.json", j.dump(2) + "\n", "settings, the front, the cheapest plan per debris");
  manifest.details() = {{"scenario", sc.name}, {"forces", setup.forces}};
  manifest.write(folder);
  if (opt.json) {
    out << j.dump(2) << "\n";
  } else {
    out << fmt::format("lotus deorbit: {} ({}), forces {}, {}-year rule: {} rows\n", sc.name, sc.file, setup.forces,
                       opt.rule_years, rows.size());
    for (std::size_t k : front)
      out << fmt::format("  {:12s} {:6g} km  {:8.3f} m/s  {:7.4f} kg  re-entry after {:9.3f} d\n", rows[k].plan.method,
                         rows[k].plan.altitude_km, rows[k].dv_m_s, rows[k].propellant_kg, rows[k].reentry_s / 86400.0);
    out << "  files: " << opt.out_dir << "\n";
  }
  return all_met ? 0 : 1;
}

}  // namespace lotus::studies
