#include "studies/pareto/pareto_command.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <span>
#include <sstream>
#include <thread>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/elements/mean_elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "core/propulsion/thruster.hpp"
#include "core/time/time.hpp"
#include "optim/moo/pareto.hpp"
#include "optim/nlopt/nlopt_solver.hpp"
#include "studies/forces/presets.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/guided_leg.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/scenario/scenario_file.hpp"
#include "studies/report/csv.hpp"

namespace lotus::studies {

namespace {

namespace fs = std::filesystem;
constexpr const char* kWhere = "lotus pareto";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kWeightLo = 0.2, kWeightHi = 3.0;

std::array<double, 2> eta_bounds(const std::string& law) {
  return law == "dag" ? std::array<double, 2>{0.0, 0.95} : std::array<double, 2>{0.0, 0.9};
}

/// A flag's value: "V" (lo = hi = V) or "LO:HI"; "" is not given.
struct Range {
  bool given = false;
  double lo = 0.0, hi = 0.0;
  bool variable() const { return given && hi > lo; }
};

/// Parses `text` of `flag` and checks lo_min <= LO (strictly when lo_open) and LO <= HI <= hi_max;
/// anything else is an InputError naming the flag, the value and `valid`.
Range parse_range(const std::string& flag, const std::string& text, double lo_min, bool lo_open, double hi_max,
                  const std::string& valid) {
  Range r;
  if (text.empty()) return r;
  auto number = [&](const std::string& part) {
    std::size_t used = 0;
    double v = kNaN;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      throw InputError(kWhere, flag, text, valid);
    }
    if (used != part.size() || !std::isfinite(v)) throw InputError(kWhere, flag, text, valid);
    return v;
  };
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) {
    r.lo = r.hi = number(text);
  } else {
    if (text.find(':', colon + 1) != std::string::npos) throw InputError(kWhere, flag, text, valid);
    r.lo = number(text.substr(0, colon));
    r.hi = number(text.substr(colon + 1));
  }
  const bool lo_ok = lo_open ? r.lo > lo_min : r.lo >= lo_min;
  if (!lo_ok || !(r.lo <= r.hi) || !(r.hi <= hi_max)) throw InputError(kWhere, flag, text, valid);
  r.given = true;
  return r;
}

/// Everything a leg needs, fixed for the study (as mission_runner.cpp sets up its compare legs,
/// through studies/mission/leg_setup.hpp).
struct LegSetup {
  PhaseSpec phase;
  ForceModel forces;         ///< the chaser's
  ForceModel target_forces;  ///< the same preset with the debris's body
  FlightContext fc;
  double epoch_tt_s = 0.0;
  ThrusterSpec thruster;     ///< the scenario's (rated thrust)
  LegStart start;            ///< the nominal start (no delay)
  Body debris_at_start;      ///< the debris at the nominal start
  Keplerian<double> target{};  ///< a, e, i and the epoch's RAAN
  double sample_s = 0.0;     ///< the history is not used: one sample per leg at most
  double mu = 0.0, re_km = 0.0, j2 = 0.0;
  bool has_j2 = false;
  bool qlaw_moving = false;  ///< the Q-law aims at the moving node (asked and J2 on)
  double chaser_a_km = 0.0, chaser_i_rad = 0.0;  ///< for the bounds
  Range thrust, delay;       ///< --thrust-n [N], --start-delay-days [d]
};

void validate(const ParetoOptions& opt) {
  if (opt.laws.empty()) throw InputError(kWhere, "laws", "none", "dag and/or qlaw");
  for (const std::string& l : opt.laws)
    if (l != "dag" && l != "qlaw") throw InputError(kWhere, "law", l, "dag | qlaw");
  if (opt.population < 4 || opt.population % 2 != 0)
    throw InputError(kWhere, "--population", std::to_string(opt.population), "an even number >= 4");
  if (opt.eps_points < 0) throw InputError(kWhere, "--eps-points", std::to_string(opt.eps_points), "a number >= 0");
  if (opt.eps_max_evaluations < 1)
    throw InputError(kWhere, "--eps-evaluations", std::to_string(opt.eps_max_evaluations), "a number >= 1");
  require_positive(kWhere, "--hv-reference[0] (tof, d)", opt.hv_reference[0]);
  require_positive(kWhere, "--hv-reference[1] (propellant, kg)", opt.hv_reference[1]);
  if (opt.threads < 0) throw InputError(kWhere, "--threads", std::to_string(opt.threads), "a number >= 0 (0: all cores)");
  if (opt.qlaw_node != "moving" && opt.qlaw_node != "fixed")
    throw InputError(kWhere, "--qlaw-node", opt.qlaw_node,
                     "moving (the debris's node moving at its J2 rate, as lotus run) | fixed (the epoch's RAAN held)");
}

LegSetup set_up(const Scenario& sc, const ParetoOptions& opt) {
  if (sc.phases.empty() || sc.phases.front().kind != "transfer")
    throw InputError(sc.file, "phase[0].kind", sc.phases.empty() ? "no phase" : sc.phases.front().kind,
                     "transfer (lotus pareto flies the scenario's first phase, its transfer leg)");
  LegSetup s;
  s.phase = sc.phases.front();
  s.phase.compare.clear();
  // The optional decision variables (checked first: they need only the scenario).
  s.thrust = parse_range("--thrust-n", opt.thrust_n, 0.0, true, sc.thruster.thrust_n,
                         fmt::format("a thrust level F or a range LO:HI [N] with 0 < LO <= HI <= {:g} (the scenario's "
                                     "rated thrust thruster.thrust_n: a throttle in (0, 1])", sc.thruster.thrust_n));
  const double max_delay_days = s.phase.law.max_duration_s / 86400.0;
  s.delay = parse_range("--start-delay-days", opt.start_delay_days, 0.0, false, max_delay_days,
                        fmt::format("a delay D or a range LO:HI [d] with 0 <= LO <= HI <= {:g} (the law's "
                                    "max_duration_s)", max_delay_days));
  s.epoch_tt_s = iso8601_to_tt_s(sc.epoch_utc);
  const std::string forces = opt.forces.value_or(sc.propagator.forces);
  const std::string where = opt.forces ? std::string(kWhere) + ": --forces" : sc.file + ": propagator.forces";
  s.forces = force_preset(forces, s.epoch_tt_s, {sc.chaser.cd, sc.chaser.drag_area_m2, sc.chaser.cr, sc.chaser.srp_area_m2},
                          where, sc.propagator.hpop_degree);
  s.target_forces = force_preset(forces, s.epoch_tt_s, {sc.target.cd, sc.target.drag_area_m2, sc.target.cr,
                                                        sc.target.srp_area_m2}, where, sc.propagator.hpop_degree);
  s.mu = s.forces.gravity.model.mu_km3_s2;
  s.re_km = s.forces.gravity.model.re_km;
  s.j2 = s.forces.gravity.model.j[2];
  s.has_j2 = has_j2(s.forces);
  s.qlaw_moving = s.has_j2 && opt.qlaw_node == "moving";
  s.thruster = sc.thruster;
  s.fc.epoch_tt_s = s.epoch_tt_s;
  s.fc.settings.rtol = sc.propagator.rtol;
  s.fc.settings.atol = sc.propagator.atol;
  const bool mean_planning = sc.propagator.semi_major_axis == "mean";
  const OrbitSpec& o = sc.chaser.orbit;
  // With mean planning the osculating a at the epoch is chosen so that the orbit's mean a is the
  // scenario's a_km (leg_setup.hpp mean_start; a TLE is taken as it is).
  const CartesianState<double> st =
      mean_start(o, initial_state(sc, o, "chaser.orbit", s.epoch_tt_s, s.mu), s.fc, s.forces, s.mu, mean_planning);
  Body b{0.0, st, sc.chaser.dry_mass_kg + sc.chaser.propellant_kg};
  if (s.phase.coast_before_s > 0.0) b = coast_to(s.fc, s.forces, b, s.phase.coast_before_s);
  s.start = {b.t_s, b.s, b.mass_kg};
  const Keplerian<double> k0 = cartesian_to_keplerian(st, s.mu);
  const bool chaser_tle = o.tle_line1 && o.tle_line2;
  s.chaser_a_km = chaser_tle ? k0.a_km : o.a_km;
  s.chaser_i_rad = chaser_tle ? k0.i : o.i_deg * rad_per_deg;
  const OrbitSpec& t = sc.target.orbit;
  const CartesianState<double> t0 = initial_state(sc, t, "target.orbit", s.epoch_tt_s, s.mu);
  if (t.tle_line1 && t.tle_line2) {
    const Keplerian<double> kt = cartesian_to_keplerian(t0, s.mu);
    s.target = {kt.a_km, kt.e, kt.i, kt.raan, 0.0, 0.0};
  } else {
    s.target = {t.a_km, t.e, t.i_deg * rad_per_deg, t.raan_deg * rad_per_deg, 0.0, 0.0};
  }
  // The debris as lotus run flies it (mean start), to the nominal start of the leg.
  s.debris_at_start = {0.0, mean_start(t, t0, s.fc, s.target_forces, s.mu, mean_planning), sc.target.mass_kg};
  if (s.start.t_s > 0.0) s.debris_at_start = coast_to(s.fc, s.target_forces, s.debris_at_start, s.start.t_s);
  s.sample_s = s.phase.law.max_duration_s + s.phase.coast_before_s + (s.delay.given ? s.delay.hi * 86400.0 : 0.0) + 86400.0;
  return s;
}

std::vector<ParetoVariable> variables_of(const LegSetup& s, const std::string& law) {
  const std::array<double, 2> eb = eta_bounds(law);
  std::vector<ParetoVariable> v = {{"eta_min", eb[0], eb[1]}, {"w_e", kWeightLo, kWeightHi}, {"w_i", kWeightLo, kWeightHi}};
  if (s.thrust.variable()) v.push_back({"thrust_n", s.thrust.lo, s.thrust.hi});
  if (s.delay.variable()) v.push_back({"start_delay_days", s.delay.lo, s.delay.hi});
  return v;
}

/// The value of variable `name` of a leg (for x vectors from legs).
double value_of(const ParetoLeg& l, const std::string& name) {
  if (name == "eta_min") return l.eta_min;
  if (name == "w_e") return l.w_e;
  if (name == "w_i") return l.w_i;
  if (name == "thrust_n") return l.thrust_n;
  return l.start_delay_days;
}

/// One leg with x in the layout of `vars`. A flight that throws (anything but bad input) is a
/// failed evaluation (NaN objectives).
ParetoLeg fly_case(const LegSetup& s, const std::string& law, const std::vector<ParetoVariable>& vars, const double* x) {
  ParetoLeg leg;
  leg.w_a = 1.0;
  leg.thrust_n = s.thrust.given ? s.thrust.lo : s.thruster.thrust_n;
  leg.start_delay_days = s.delay.given ? s.delay.lo : 0.0;
  for (std::size_t j = 0; j < vars.size(); ++j) {
    const std::string& n = vars[j].name;
    if (n == "eta_min") leg.eta_min = x[j];
    else if (n == "w_e") leg.w_e = x[j];
    else if (n == "w_i") leg.w_i = x[j];
    else if (n == "thrust_n") leg.thrust_n = x[j];
    else leg.start_delay_days = x[j];
  }
  PhaseSpec ph = s.phase;
  ph.law.eta_min = leg.eta_min;
  ph.law.w_a = 1.0;
  ph.law.w_e = leg.w_e;
  ph.law.w_i = leg.w_i;
  ThrusterSpec th = s.thruster;
  th.thrust_n = leg.thrust_n;  // the mass flow follows: mdot = F / (Isp g0) (fly_transfer_leg)
  try {
    LegStart start = s.start;
    Body debris = s.debris_at_start;
    if (leg.start_delay_days > 0.0) {
      // Both coast to the delayed start under the leg's forces.
      const double t1 = s.start.t_s + leg.start_delay_days * 86400.0;
      const Body c = coast_to(s.fc, s.forces, Body{s.start.t_s, s.start.state, s.start.mass_kg}, t1);
      start = {c.t_s, c.s, c.mass_kg};
      debris = coast_to(s.fc, s.target_forces, debris, t1);
    }
    // The debris's node at the start and its secular J2 rate (leg_setup.hpp; without J2 the
    // scenario's RAAN and no rate).
    const NodeTarget nt = moving_node_target(s.target, debris.s, s.forces);
    const bool moving = law == "qlaw" && s.qlaw_moving;
    const LegOutput out = fly_transfer_leg(law, ph, s.forces, s.epoch_tt_s, th, start, moving ? nt.target : s.target, {},
                                           s.sample_s, 30.0, moving ? nt.raan_rate_rad_s : kNaN);
    leg.leg_days = (out.result.t_end_s - out.result.t_start_s) / 86400.0;
    leg.tof_days = leg.start_delay_days + leg.leg_days;
    leg.propellant_kg = out.result.propellant_kg;
    leg.dv_m_s = out.result.dv_m_s;
    leg.outcome = out.result.outcome;
    leg.t_end_s = out.result.t_end_s;
    leg.final_state = out.result.final_state;
    // Plane error at the stop: the chaser's (mean) plane against the debris's, node moved at the
    // secular rate: h_debris = (sin i sin W, -sin i cos W, cos i).
    const CartesianState<double> sp = s.has_j2 ? mean_state_j2(leg.final_state, s.mu, s.re_km, s.j2) : leg.final_state;
    const Vec3<double> hc = unit(cross(sp.r_km, sp.v_km_s));
    const double node = nt.target.raan + (s.has_j2 ? nt.raan_rate_rad_s * (leg.t_end_s - start.t_s) : 0.0);
    const double it = s.target.i;
    const Vec3<double> hd{std::sin(it) * std::sin(node), -std::sin(it) * std::cos(node), std::cos(it)};
    leg.plane_error_deg = std::atan2(norm(cross(hc, hd)), dot(hc, hd)) * deg_per_rad;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    leg.tof_days = leg.leg_days = leg.propellant_kg = leg.dv_m_s = leg.plane_error_deg = kNaN;
    leg.outcome = std::string("failed: ") + e.what();
  }
  return leg;
}

/// Legs for k decision vectors stored back to back, in parallel, by index.
std::vector<ParetoLeg> fly_batch(const LegSetup& s, const std::string& law, const std::vector<ParetoVariable>& vars,
                                 std::span<const double> xs) {
  const std::size_t n = vars.size(), k = xs.size() / n;
  std::vector<ParetoLeg> legs(k);
  tbb::parallel_for(std::size_t(0), k, [&](std::size_t i) { legs[i] = fly_case(s, law, vars, xs.data() + n * i); });
  return legs;
}

constexpr const char* kLegCsvHeader =
    "eta_min,w_a,w_e,w_i,thrust_n,start_delay_days,tof_days,leg_days,propellant_kg,dv_m_s,plane_error_deg";

std::string leg_csv(const ParetoLeg& l) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{}", l.eta_min, l.w_a, l.w_e, l.w_i, l.thrust_n, l.start_delay_days,
                     l.tof_days, l.leg_days, l.propellant_kg, l.dv_m_s, l.plane_error_deg);
}

/// kLegCsvHeader with each name prefixed.
std::string prefixed_header(const std::string& prefix) {
  std::string out, name;
  std::stringstream in(kLegCsvHeader);
  while (std::getline(in, name, ',')) out += (out.empty() ? "" : ",") + prefix + name;
  return out;
}

nlohmann::json leg_json(const ParetoLeg& l) {
  return {{"eta_min", l.eta_min},   {"w_a", l.w_a},
          {"w_e", l.w_e},           {"w_i", l.w_i},
          {"thrust_n", l.thrust_n}, {"start_delay_days", l.start_delay_days},
          {"tof_days", l.tof_days}, {"leg_days", l.leg_days},
          {"propellant_kg", l.propellant_kg}, {"dv_m_s", l.dv_m_s},
          {"plane_error_deg", l.plane_error_deg}, {"outcome", l.outcome}};
}

nlohmann::json range_json(const Range& r, double dflt) {
  if (!r.given) return {{"value", dflt}, {"variable", false}};
  if (!r.variable()) return {{"value", r.lo}, {"variable", false}};
  return {{"range", {r.lo, r.hi}}, {"variable", true}};
}

void log_line(const std::function<void(const std::string&)>& log, const std::string& s) {
  if (log) log(s);
}

std::size_t threads_of(const ParetoOptions& opt) {
  return static_cast<std::size_t>(opt.threads > 0 ? opt.threads
                                                  : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

}  // namespace

std::vector<ParetoVariable> pareto_variables(const ParetoOptions& opt, const std::string& law) {
  validate(opt);
  if (law != "dag" && law != "qlaw") throw InputError(kWhere, "law", law, "dag | qlaw");
  return variables_of(set_up(load_scenario(opt.file), opt), law);
}

std::vector<ParetoLeg> fly_pareto_legs(const ParetoOptions& opt, const std::string& law,
                                       const std::vector<std::vector<double>>& xs) {
  validate(opt);
  if (law != "dag" && law != "qlaw") throw InputError(kWhere, "law", law, "dag | qlaw");
  const LegSetup setup = set_up(load_scenario(opt.file), opt);
  const std::vector<ParetoVariable> vars = variables_of(setup, law);
  std::vector<double> flat;
  for (const std::vector<double>& x : xs) {
    if (x.size() != vars.size())
      throw InputError("fly_pareto_legs", "x", std::to_string(x.size()) + " values",
                       std::to_string(vars.size()) + " (pareto_variables)");
    for (std::size_t j = 0; j < x.size(); ++j)
      require_in_range("fly_pareto_legs", "x." + vars[j].name, x[j], vars[j].lo, vars[j].hi, "must lie in the box");
    flat.insert(flat.end(), x.begin(), x.end());
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads_of(opt));
  return fly_batch(setup, law, vars, flat);
}

ParetoResult run_pareto(const ParetoOptions& opt, const std::function<void(const std::string&)>& log) {
  // ---- options ----
  validate(opt);
  const Scenario sc = load_scenario(opt.file);
  const LegSetup setup = set_up(sc, opt);

  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads_of(opt));

  ParetoResult res;
  res.scenario = opt.file;
  res.forces = opt.forces.value_or(sc.propagator.forces);
  res.start_mass_kg = setup.start.mass_kg;
  res.isp_s = sc.thruster.isp_s;
  res.rated_thrust_n = sc.thruster.thrust_n;
  res.qlaw_node = opt.qlaw_node;
  res.hv_reference = opt.hv_reference;
  {
    const double di = std::abs(setup.target.i - setup.chaser_i_rad);
    // Rocket equation mp = m0 (1 - exp(-dv / (Isp g0))) (core/propulsion/thruster.hpp).
    const Thruster thruster(sc.thruster.thrust_n, sc.thruster.isp_s);
    res.impulsive_dv_m_s = hohmann_plane_change_optimal(setup.mu, setup.chaser_a_km, setup.target.a_km, di).total_km_s() * 1e3;
    res.edelbaum_dv_m_s = edelbaum_dv(setup.mu, setup.chaser_a_km, setup.target.a_km, di) * 1e3;
    res.impulsive_propellant_kg = thruster.propellant_for_dv_kg(res.start_mass_kg, res.impulsive_dv_m_s);
    res.edelbaum_propellant_kg = thruster.propellant_for_dv_kg(res.start_mass_kg, res.edelbaum_dv_m_s);
    const NodeTarget nt = moving_node_target(setup.target, setup.debris_at_start.s, setup.forces);
    res.debris_node_rate_deg_day = setup.has_j2 ? nt.raan_rate_rad_s * 86400.0 * deg_per_rad : 0.0;
  }
  log_line(log, fmt::format("pareto: {} ({} forces), start mass {:.3f} kg; impulsive optimum {:.2f} m/s ({:.4f} kg), "
                            "Edelbaum {:.2f} m/s ({:.4f} kg); Q-law node {}{}", opt.file, res.forces, res.start_mass_kg,
                            res.impulsive_dv_m_s, res.impulsive_propellant_kg, res.edelbaum_dv_m_s,
                            res.edelbaum_propellant_kg, opt.qlaw_node,
                            setup.has_j2 ? fmt::format(" (debris node {:+.4f} deg/day)", res.debris_node_rate_deg_day)
                                         : std::string(" (no J2: the node does not move)")));

  // ---- NSGA-II per law ----
  for (const std::string& law : opt.laws) {
    LawFront lf;
    lf.law = law;
    lf.eta_bounds = eta_bounds(law);
    lf.variables = variables_of(setup, law);
    lf.node = law == "dag" ? "free" : setup.qlaw_moving ? "moving" : "fixed";
    const std::vector<ParetoVariable>& vars = lf.variables;
    std::vector<ParetoLeg> flown;  // in NSGA-II's evaluation order (= its history)
    std::size_t generation = 0;
    optim::ProblemDefinition def;
    def.name = "pareto " + law;
    for (const ParetoVariable& v : vars) {
      def.lower.push_back(v.lo);
      def.upper.push_back(v.hi);
    }
    def.n_objectives = 2;
    def.n_inequalities = 1;
    auto fitness_of = [](const ParetoLeg& l) {
      if (!std::isfinite(l.tof_days) || !std::isfinite(l.propellant_kg)) return std::vector<double>{kNaN, kNaN, kNaN};
      return std::vector<double>{l.tof_days, l.propellant_kg, l.converged() ? 0.0 : 1.0};
    };
    def.fitness = [&](std::span<const double> x) { return fitness_of(fly_case(setup, law, vars, x.data())); };
    def.batch_fitness = [&](std::span<const double> xs) {
      std::vector<ParetoLeg> legs = fly_batch(setup, law, vars, xs);
      std::vector<double> f;
      std::size_t ok = 0;
      for (ParetoLeg& l : legs) {
        const std::vector<double> v = fitness_of(l);
        f.insert(f.end(), v.begin(), v.end());
        ok += l.converged();
        l.generation = generation;
        flown.push_back(l);
      }
      log_line(log, fmt::format("{}: generation {}/{}: {} legs, {} converged", law, generation, opt.generations,
                                legs.size(), ok));
      ++generation;
      return f;
    };
    const optim::Problem problem(std::move(def));
    optim::Nsga2Options no;
    no.population = opt.population;
    no.generations = opt.generations;
    no.seed = opt.seed;
    // The scenario's own settings (rated thrust, no delay), clamped into the box.
    const LawSpec& base = setup.phase.law;
    ParetoLeg base_leg;
    base_leg.eta_min = base.eta_min;
    base_leg.w_e = base.w_e / base.w_a;
    base_leg.w_i = base.w_i / base.w_a;
    base_leg.thrust_n = sc.thruster.thrust_n;
    base_leg.start_delay_days = 0.0;
    std::vector<double> x0;
    for (const ParetoVariable& v : vars) x0.push_back(std::clamp(value_of(base_leg, v.name), v.lo, v.hi));
    no.initial = {x0};
    const optim::Nsga2Result nr = optim::nsga2(problem, no);
    lf.final_population_front = nr.front.size();
    lf.evaluations = flown.size();
    // The archive: every converged leg, filtered.
    std::vector<ParetoLeg> ok;
    for (const ParetoLeg& l : flown)
      if (l.converged()) ok.push_back(l);
    lf.converged = ok.size();
    optim::PointSet pts;
    for (const ParetoLeg& l : ok) pts.push_back({l.tof_days, l.propellant_kg});
    for (std::size_t i : optim::non_dominated_filter(pts)) lf.front.push_back(ok[i]);
    std::stable_sort(lf.front.begin(), lf.front.end(), [](const ParetoLeg& a, const ParetoLeg& b) {
      return a.tof_days != b.tof_days ? a.tof_days < b.tof_days : a.propellant_kg < b.propellant_kg;
    });
    optim::PointSet fp;
    for (const ParetoLeg& l : lf.front) fp.push_back({l.tof_days, l.propellant_kg});
    lf.hypervolume = optim::hypervolume_2d(fp, opt.hv_reference);
    log_line(log, fmt::format("{}: {} legs flown, {} converged; front {} points (final population {}), hypervolume "
                              "{:.4f} d kg", law, lf.evaluations, lf.converged, lf.front.size(),
                              lf.final_population_front, lf.hypervolume));
    res.laws.push_back(std::move(lf));
  }

  // ---- epsilon-constraint refinement (all laws' eps problems in parallel, each serial) ----
  struct EpsTask {
    std::size_t law;
    EpsConstraintPoint p;
  };
  std::vector<EpsTask> tasks;
  for (std::size_t li = 0; li < res.laws.size(); ++li) {
    const LawFront& lf = res.laws[li];
    if (lf.front.empty() || opt.eps_points == 0) continue;
    const double lo = lf.front.front().tof_days, hi = lf.front.back().tof_days;
    const int n = hi > lo ? opt.eps_points : 1;
    for (int k = 0; k < n; ++k) {
      EpsTask t;
      t.law = li;
      t.p.eps_days = n > 1 ? lo + (hi - lo) * k / (n - 1) : lo;
      if (k == n - 1) t.p.eps_days = hi;
      // The front by tof has propellant decreasing: its last point with tof <= eps.
      for (const ParetoLeg& l : lf.front)
        if (l.tof_days <= t.p.eps_days) t.p.start = l;
      tasks.push_back(t);
    }
  }
  if (!tasks.empty())
    log_line(log, fmt::format("epsilon-constraint: {} COBYLA searches of up to {} legs each", tasks.size(),
                              opt.eps_max_evaluations));
  tbb::parallel_for(std::size_t(0), tasks.size(), [&](std::size_t ti) {
    EpsTask& t = tasks[ti];
    const std::string& law = res.laws[t.law].law;
    const std::vector<ParetoVariable>& vars = res.laws[t.law].variables;
    const std::size_t n = vars.size();
    ParetoLeg best = t.p.start;
    const double eps = t.p.eps_days;
    auto fitness = [&](std::span<const double> u) {
      std::vector<double> x(n);
      for (std::size_t j = 0; j < n; ++j) x[j] = vars[j].lo + std::clamp(u[j], 0.0, 1.0) * (vars[j].hi - vars[j].lo);
      const ParetoLeg l = fly_case(setup, law, vars, x.data());
      if (!std::isfinite(l.tof_days) || !std::isfinite(l.propellant_kg)) return std::vector<double>{kNaN, kNaN, kNaN};
      if (l.converged() && l.tof_days <= eps && l.propellant_kg < best.propellant_kg) best = l;
      return std::vector<double>{l.propellant_kg, l.tof_days - eps, l.converged() ? 0.0 : 1.0};
    };
    const optim::Problem p({.name = fmt::format("eps {} {}", law, eps), .lower = std::vector<double>(n, 0.0),
                            .upper = std::vector<double>(n, 1.0), .n_objectives = 1, .n_inequalities = 2,
                            .fitness = fitness});
    optim::NloptOptions no;
    no.algorithm = "LN_COBYLA";
    for (const ParetoVariable& v : vars)
      no.x0.push_back(std::clamp((value_of(t.p.start, v.name) - v.lo) / (v.hi - v.lo), 0.0, 1.0));
    no.max_evaluations = opt.eps_max_evaluations;
    no.initial_step = 0.05;
    no.xtol_rel = 1e-4;
    no.ftol_rel = 1e-7;
    no.constraint_tol = 0.0;
    const optim::NloptResult r = optim::nlopt_solve(p, no);
    t.p.best = best;
    t.p.nlopt_status = std::string(optim::to_string(r.status));
    t.p.evaluations = r.evaluations;
  });
  for (EpsTask& t : tasks) res.laws[t.law].eps.push_back(t.p);

  // ---- files ----
  fs::create_directories(opt.out_dir);
  nlohmann::json laws = nlohmann::json::array();
  for (LawFront& lf : res.laws) {
    lf.front_csv = opt.out_dir + "/front_" + lf.law + ".csv";
    lf.eps_csv = opt.out_dir + "/eps_" + lf.law + ".csv";
    {
      std::ofstream f(lf.front_csv);
      f << "law," << kLegCsvHeader << ",outcome,generation\n";
      for (const ParetoLeg& l : lf.front)
        f << fmt::format("{},{},{},{}\n", lf.law, leg_csv(l), csv_field(l.outcome), l.generation);
    }
    {
      std::ofstream f(lf.eps_csv);
      f << "law,eps_days," << prefixed_header("start_") << "," << kLegCsvHeader
        << ",improvement_kg,nlopt_status,evaluations\n";
      for (const EpsConstraintPoint& e : lf.eps)
        f << fmt::format("{},{},{},{},{},{},{}\n", lf.law, e.eps_days, leg_csv(e.start), leg_csv(e.best),
                         e.start.propellant_kg - e.best.propellant_kg, e.nlopt_status, e.evaluations);
    }
    nlohmann::json eps = nlohmann::json::array();
    for (const EpsConstraintPoint& e : lf.eps)
      eps.push_back({{"eps_days", e.eps_days}, {"start", leg_json(e.start)}, {"best", leg_json(e.best)},
                     {"improvement_kg", e.start.propellant_kg - e.best.propellant_kg}, {"nlopt_status", e.nlopt_status},
                     {"evaluations", e.evaluations}});
    nlohmann::json vars = nlohmann::json::array();
    for (const ParetoVariable& v : lf.variables) vars.push_back({{"name", v.name}, {"bounds", {v.lo, v.hi}}});
    nlohmann::json j = {{"law", lf.law},
                        {"node", lf.node},
                        {"variables", vars},
                        {"eta_min_bounds", lf.eta_bounds},
                        {"weight_bounds", {kWeightLo, kWeightHi}},
                        {"legs_flown", lf.evaluations},
                        {"legs_converged", lf.converged},
                        {"front_size", lf.front.size()},
                        {"final_population_front_size", lf.final_population_front},
                        {"hypervolume_d_kg", lf.hypervolume},
                        {"front_csv", lf.front_csv},
                        {"eps_csv", lf.eps_csv},
                        {"eps", eps}};
    if (!lf.front.empty()) {
      j["fastest"] = leg_json(lf.front.front());
      j["least_propellant"] = leg_json(lf.front.back());
      j["tof_days_range"] = {lf.front.front().tof_days, lf.front.back().tof_days};
      j["propellant_kg_range"] = {lf.front.back().propellant_kg, lf.front.front().propellant_kg};
      double pe_lo = 1e300, pe_hi = -1e300;
      for (const ParetoLeg& l : lf.front) pe_lo = std::min(pe_lo, l.plane_error_deg), pe_hi = std::max(pe_hi, l.plane_error_deg);
      j["plane_error_deg_range"] = {pe_lo, pe_hi};
    }
    laws.push_back(j);
  }
  nlohmann::json var_names = nlohmann::json::array();
  if (!res.laws.empty())
    for (const ParetoVariable& v : res.laws.front().variables) var_names.push_back(v.name);
  res.summary_json = opt.out_dir + "/summary.json";
  const nlohmann::json summary = {
      {"command", "lotus pareto"},
      {"scenario", res.scenario},
      {"forces", res.forces},
      {"population", opt.population},
      {"generations", opt.generations},
      {"seed", opt.seed},
      {"eps_points", opt.eps_points},
      {"eps_max_evaluations", opt.eps_max_evaluations},
      {"objectives", {"tof_days", "propellant_kg"}},
      {"tof_days", "start_delay_days + leg_days (from the nominal start to the arrival)"},
      {"decision_variables", var_names},
      {"qlaw_node", {{"asked", opt.qlaw_node},
                     {"in_effect", setup.qlaw_moving ? "moving" : "fixed"},
                     {"debris_node_rate_deg_day", res.debris_node_rate_deg_day}}},
      {"thrust_n", range_json(setup.thrust, sc.thruster.thrust_n)},
      {"rated_thrust_n", res.rated_thrust_n},
      {"start_delay_days", range_json(setup.delay, 0.0)},
      {"start_mass_kg", res.start_mass_kg},
      {"isp_s", res.isp_s},
      {"hv_reference", {{"tof_days", res.hv_reference[0]}, {"propellant_kg", res.hv_reference[1]}}},
      {"bounds",
       {{"impulsive_optimum_dv_m_s", res.impulsive_dv_m_s},
        {"impulsive_optimum_propellant_kg", res.impulsive_propellant_kg},
        {"edelbaum_dv_m_s", res.edelbaum_dv_m_s},
        {"edelbaum_propellant_kg", res.edelbaum_propellant_kg}}},
      {"laws", laws},
      {"summary_json", res.summary_json},
      {"figure", opt.out_dir + "/pareto.png (studies/pareto/plot_pareto.py " + opt.out_dir + ")"}};
  std::ofstream(res.summary_json) << summary.dump(2) << "\n";
  return res;
}

int pareto_command(const ParetoOptions& opt, std::ostream& out, std::ostream& err) {
  std::function<void(const std::string&)> log;
  if (!opt.quiet) log = [&err](const std::string& line) { err << line << std::endl; };
  const ParetoResult r = run_pareto(opt, log);
  bool all = true;
  for (const LawFront& lf : r.laws) all = all && !lf.front.empty();
  if (opt.json) {
    std::ifstream f(r.summary_json);
    out << nlohmann::json::parse(f).dump(2) << "\n";
  } else {
    out << fmt::format("lotus pareto {} ({} forces): impulsive optimum {:.2f} m/s = {:.4f} kg, Edelbaum {:.2f} m/s = "
                       "{:.4f} kg (from {:.3f} kg at Isp {:.0f} s)\n", r.scenario, r.forces, r.impulsive_dv_m_s,
                       r.impulsive_propellant_kg, r.edelbaum_dv_m_s, r.edelbaum_propellant_kg, r.start_mass_kg, r.isp_s);
    for (const LawFront& lf : r.laws) {
      std::string names;
      for (const ParetoVariable& v : lf.variables) names += (names.empty() ? "" : ", ") + v.name;
      out << fmt::format("  {:4s} (node {}; x = {}): front {} points of {} converged legs ({} flown), hypervolume "
                         "{:.4f} d kg against ({:g} d, {:g} kg)", lf.law, lf.node, names, lf.front.size(), lf.converged,
                         lf.evaluations, lf.hypervolume, r.hv_reference[0], r.hv_reference[1]);
      if (!lf.front.empty())
        out << fmt::format("; tof {:.3f}..{:.3f} d, propellant {:.4f}..{:.4f} kg", lf.front.front().tof_days,
                           lf.front.back().tof_days, lf.front.back().propellant_kg, lf.front.front().propellant_kg);
      out << "\n";
      for (const EpsConstraintPoint& e : lf.eps)
        out << fmt::format("        eps {:.3f} d: {:.4f} kg at {:.3f} d (start {:.4f} kg; COBYLA {}, {} legs)\n",
                           e.eps_days, e.best.propellant_kg, e.best.tof_days, e.start.propellant_kg, e.nlopt_status,
                           e.evaluations);
    }
    out << "results in " << opt.out_dir << " (figure: python3 studies/pareto/plot_pareto.py " << opt.out_dir << ")\n";
  }
  return all ? 0 : 1;
}

}  // namespace lotus::studies
