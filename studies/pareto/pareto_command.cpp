#include "studies/pareto/pareto_command.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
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
#include "studies/legs/leg_laws.hpp"
#include "studies/legs/transfer_leg.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/guided_leg.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/scenario/scenario_file.hpp"
#include "studies/report/csv.hpp"
#include "studies/output/atomic_write.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/pareto/pareto_journal.hpp"
#include "studies/progress/progress.hpp"
#include "studies/store/journal.hpp"
#include "studies/store/study.hpp"

namespace lotus::studies {

namespace {

namespace fs = std::filesystem;
constexpr const char* kWhere = "lotus pareto";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kWeightLo = 0.2, kWeightHi = 3.0;

std::array<double, 2> eta_bounds(const std::string& law) {
  return law == "dag" ? std::array<double, 2>{0.0, 0.95} : std::array<double, 2>{0.0, 0.9};
}
constexpr const char* kLawsValid = "dag | qlaw | qlaw-keplerian | kluever";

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

/// Everything a leg needs, fixed for the study: the transfer leg's set-up shared by every command
/// (studies/legs/transfer_leg.hpp make_transfer_leg), the node the Q-law aims at, and the ranges
/// of the optional decision variables.
struct LegSetup : TransferLeg {
  bool qlaw_moving = false;  ///< the Q-law aims at the moving node (asked and J2 on)
  Range thrust, delay;       ///< --thrust-n [N], --start-delay-days [d]
};

void validate(const ParetoOptions& opt) {
  if (opt.laws.empty()) throw InputError(kWhere, "--laws", "none", std::string("one or more of ") + kLawsValid);
  for (std::size_t i = 0; i < opt.laws.size(); ++i) {
    const std::string& l = opt.laws[i];
    if (!is_leg_law(l)) throw InputError(kWhere, "--laws", l, kLawsValid);
    if (std::find(opt.laws.begin(), opt.laws.begin() + static_cast<long>(i), l) !=
        opt.laws.begin() + static_cast<long>(i))
      throw InputError(kWhere, "--laws", l, "each law once");
  }
  if (opt.population < 4 || opt.population % 2 != 0)
    throw InputError(kWhere, "--population", std::to_string(opt.population), "an even number >= 4");
  if (opt.eps_points < 0) throw InputError(kWhere, "--eps-points", std::to_string(opt.eps_points), "a number >= 0");
  if (opt.eps_max_evaluations < 1)
    throw InputError(kWhere, "--eps-evaluations", std::to_string(opt.eps_max_evaluations), "a number >= 1");
  if (opt.hv_reference[0] != 0.0 || opt.hv_reference[1] != 0.0) {  // {0, 0}: derived (hv_reference_of)
    require_positive(kWhere, "--hv-reference[0] (tof, d)", opt.hv_reference[0]);
    require_positive(kWhere, "--hv-reference[1] (propellant, kg)", opt.hv_reference[1]);
  }
  if (opt.threads < 0)
    throw InputError(kWhere, "--threads", std::to_string(opt.threads), "a number >= 0 (0: all cores)");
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
                                     "rated thrust thruster.thrust_n: a throttle in (0, 1])",
                                     sc.thruster.thrust_n));
  const double max_delay_days = s.phase.law.max_duration_s / 86400.0;
  s.delay = parse_range("--start-delay-days", opt.start_delay_days, 0.0, false, max_delay_days,
                        fmt::format("a delay D or a range LO:HI [d] with 0 <= LO <= HI <= {:g} (the law's "
                                    "max_duration_s)",
                                    max_delay_days));
  const std::string forces = opt.forces.value_or(sc.propagator.forces);
  const std::string where = opt.forces ? std::string(kWhere) + ": --forces" : sc.file + ": propagator.forces";
  static_cast<TransferLeg&>(s) = make_transfer_leg(sc, 0, forces, where);
  s.qlaw_moving = s.has_j2 && opt.qlaw_node == "moving";
  return s;
}

/// The hypervolume reference (pareto_command.hpp): given, or derived from the problem alone.
std::array<double, 2> derived_or_given(const ParetoOptions& opt, const Scenario& sc, const LegSetup& s,
                                       std::string& source) {
  if (opt.hv_reference[0] != 0.0 || opt.hv_reference[1] != 0.0) {
    source = "given: --hv-reference";
    return opt.hv_reference;
  }
  const double limit_s = s.phase.law.max_duration_s;
  const double delay_days = s.delay.given ? s.delay.hi : 0.0;
  const double thrust_n = s.thrust.given ? s.thrust.hi : sc.thruster.thrust_n;
  const double mdot_kg_s = thrust_n / (sc.thruster.isp_s * g0_m_s2);
  const double burn_kg = mdot_kg_s * limit_s, m0 = s.start.mass_kg;
  source = fmt::format(
      "derived: tof = start delay {:g} d + the law's time limit {:g} d; propellant = min(F / (Isp g0) x time limit "
      "= {:g} N / ({:g} s x {:g} m/s^2) x {:g} s = {:.6g} kg, start mass {:.6g} kg): every converged leg lies "
      "inside",
      delay_days, limit_s / 86400.0, thrust_n, sc.thruster.isp_s, g0_m_s2, limit_s, burn_kg, m0);
  return {delay_days + limit_s / 86400.0, std::min(burn_kg, m0)};
}

std::vector<ParetoVariable> variables_of(const LegSetup& s, const std::string& law) {
  const std::array<double, 2> eb = eta_bounds(law);
  std::vector<ParetoVariable> v = {{"w_e", kWeightLo, kWeightHi}, {"w_i", kWeightLo, kWeightHi}};
  // the coasting threshold, for the laws that have one (Kluever's always thrusts)
  if (has_threshold(leg_law_settings(s.phase.law, law))) v.insert(v.begin(), {"eta_min", eb[0], eb[1]});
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

/// The design of x in the layout of `vars` (w_a = 1; the thrust and the delay fixed unless
/// variables), as a leg with its parameters filled in.
ParetoLeg leg_of(const LegSetup& s, const std::vector<ParetoVariable>& vars, const double* x) {
  ParetoLeg leg;
  leg.w_a = 1.0;
  leg.thrust_n = s.thrust.given ? s.thrust.lo : s.thruster.thrust_n;
  leg.start_delay_days = s.delay.given ? s.delay.lo : 0.0;
  for (std::size_t j = 0; j < vars.size(); ++j) {
    const std::string& n = vars[j].name;
    if (n == "eta_min")
      leg.eta_min = x[j];
    else if (n == "w_e")
      leg.w_e = x[j];
    else if (n == "w_i")
      leg.w_i = x[j];
    else if (n == "thrust_n")
      leg.thrust_n = x[j];
    else
      leg.start_delay_days = x[j];
  }
  return leg;
}

/// Legs for k decision vectors stored back to back, flown on the batch engine's SIMD lanes
/// (fly_legs: one call for the whole population, the moving node's re-flights as rounds over it),
/// by index. A case that cannot be flown (anything but bad input) is a failed evaluation (NaN
/// objectives).
std::vector<ParetoLeg> fly_batch(const LegSetup& s, const std::string& law, const std::vector<ParetoVariable>& vars,
                                 std::span<const double> xs) {
  const std::size_t n = vars.size(), k = xs.size() / n;
  std::vector<ParetoLeg> legs(k);
  std::vector<LegDesign> designs(k);
  for (std::size_t i = 0; i < k; ++i) {
    legs[i] = leg_of(s, vars, xs.data() + n * i);
    // the mass flow follows the thrust: mdot = F / (Isp g0) (fly_legs)
    designs[i] = {legs[i].eta_min, 1.0, legs[i].w_e, legs[i].w_i, legs[i].thrust_n, legs[i].start_delay_days * 86400.0};
  }
  const LawSettings spec = leg_law_settings(s.phase.law, law);
  const std::vector<LegFlight> flights = fly_legs(s, spec, holds_node(spec) && s.qlaw_moving, designs);
  for (std::size_t i = 0; i < k; ++i) {
    ParetoLeg& leg = legs[i];
    const LegFlight& f = flights[i];
    if (!f.failure.empty()) {
      leg.tof_days = leg.leg_days = leg.propellant_kg = leg.dv_m_s = leg.plane_error_deg = kNaN;
      leg.outcome = "failed: " + f.failure;
      continue;
    }
    leg.leg_days = (f.t_end_s - f.start.t_s) / 86400.0;
    leg.tof_days = leg.start_delay_days + leg.leg_days;
    leg.propellant_kg = f.propellant_kg;
    leg.dv_m_s = f.dv_m_s;
    leg.outcome = f.outcome == Outcome::converged ? "completed" : std::string(to_string(f.outcome));
    leg.t_end_s = f.t_end_s;
    leg.final_state = f.final_state;
    // Plane error at the stop: the chaser's (mean) plane against the debris's, node moved at the
    // secular rate: h_debris = (sin i sin W, -sin i cos W, cos i).
    const NodeTarget& nt = f.node;
    const CartesianState<double> sp = s.has_j2 ? mean_state_j2(leg.final_state, s.mu, s.re_km, s.j2) : leg.final_state;
    const Vec3<double> hc = unit(cross(sp.r_km, sp.v_km_s));
    const double node = nt.target.raan + (s.has_j2 ? nt.raan_rate_rad_s * (leg.t_end_s - f.start.t_s) : 0.0);
    const double it = s.target.i;
    const Vec3<double> hd{std::sin(it) * std::sin(node), -std::sin(it) * std::cos(node), std::cos(it)};
    leg.plane_error_deg = std::atan2(norm(cross(hc, hd)), dot(hc, hd)) * deg_per_rad;
  }
  return legs;
}

/// One leg with x in the layout of `vars` (fly_batch with one case).
ParetoLeg fly_case(const LegSetup& s, const std::string& law, const std::vector<ParetoVariable>& vars,
                   const double* x) {
  return fly_batch(s, law, vars, std::span<const double>(x, vars.size())).front();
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
  return {{"eta_min", l.eta_min},
          {"w_a", l.w_a},
          {"w_e", l.w_e},
          {"w_i", l.w_i},
          {"thrust_n", l.thrust_n},
          {"start_delay_days", l.start_delay_days},
          {"tof_days", l.tof_days},
          {"leg_days", l.leg_days},
          {"propellant_kg", l.propellant_kg},
          {"dv_m_s", l.dv_m_s},
          {"plane_error_deg", l.plane_error_deg},
          {"outcome", l.outcome}};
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
  return static_cast<std::size_t>(
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

/// Sequential searches (COBYLA: one leg per evaluation) run at once with their legs flown in
/// lockstep on the batch engine: each search runs in a thread of its own and asks for its legs
/// through evaluate(); whenever every unfinished search waits for a leg, fly() flies all the
/// waiting legs together (SIMD lanes) and each search goes on with its own. A search's course
/// depends only on its own legs, and each leg is flown as alone (fly_legs), so the results are
/// those of the searches run one by one, whatever the grouping.
class Lockstep {
 public:
  struct Request {
    std::size_t task;
    std::vector<double> x;
  };
  explicit Lockstep(std::size_t n) : pending_(n), answers_(n), live_(n) {}

  /// Called by search `task`: blocks until its leg is flown.
  ParetoLeg evaluate(std::size_t task, std::vector<double> x) {
    std::unique_lock<std::mutex> lock(m_);
    pending_[task] = std::move(x);
    ++waiting_;
    coordinator_.notify_one();
    searches_.wait(lock, [&] { return answers_[task].has_value(); });
    ParetoLeg l = std::move(*answers_[task]);
    answers_[task].reset();
    return l;
  }

  /// Runs search(i) for every i in threads of their own and serves their legs with
  /// fly(requests) -> legs (by request) until all have ended; rethrows the first exception.
  template <class Search, class Fly>
  void run(Search&& search, Fly&& fly) {
    const std::size_t n = pending_.size();
    std::vector<std::exception_ptr> errors(n + 1);
    std::vector<std::thread> threads;
    threads.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      threads.emplace_back([&, i] {
        try {
          search(i);
        } catch (...) {
          errors[i] = std::current_exception();
        }
        std::lock_guard<std::mutex> lock(m_);
        --live_;
        coordinator_.notify_one();
      });
    for (;;) {
      std::vector<Request> reqs;
      {
        std::unique_lock<std::mutex> lock(m_);
        coordinator_.wait(lock, [&] { return live_ == 0 || waiting_ == live_; });
        if (live_ == 0) break;
        for (std::size_t i = 0; i < n; ++i)
          if (pending_[i]) reqs.push_back({i, std::move(*pending_[i])}), pending_[i].reset();
        waiting_ = 0;
      }
      std::vector<ParetoLeg> legs;
      try {
        legs = fly(reqs);
      } catch (...) {
        // the searches go on with failed legs (they end within their budgets); rethrown below
        if (!errors[n]) errors[n] = std::current_exception();
        legs.assign(reqs.size(), ParetoLeg{});
        for (ParetoLeg& l : legs) l.tof_days = l.propellant_kg = kNaN, l.outcome = "failed";
      }
      {
        std::lock_guard<std::mutex> lock(m_);
        for (std::size_t k = 0; k < reqs.size(); ++k) answers_[reqs[k].task] = std::move(legs[k]);
      }
      searches_.notify_all();
    }
    for (std::thread& t : threads) t.join();
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
  }

 private:
  std::mutex m_;
  std::condition_variable coordinator_, searches_;
  std::vector<std::optional<std::vector<double>>> pending_;
  std::vector<std::optional<ParetoLeg>> answers_;
  std::size_t live_;
  std::size_t waiting_ = 0;
};

}  // namespace

std::vector<ParetoVariable> pareto_variables(const ParetoOptions& opt, const std::string& law) {
  validate(opt);
  if (!is_leg_law(law)) throw InputError(kWhere, "law", law, kLawsValid);
  return variables_of(set_up(load_scenario(opt.file), opt), law);
}

std::vector<ParetoLeg> fly_pareto_legs(const ParetoOptions& opt, const std::string& law,
                                       const std::vector<std::vector<double>>& xs) {
  validate(opt);
  if (!is_leg_law(law)) throw InputError(kWhere, "law", law, kLawsValid);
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

std::array<double, 2> hv_reference_of(const ParetoOptions& opt, std::string* source) {
  validate(opt);
  const Scenario sc = load_scenario(opt.file);
  const LegSetup setup = set_up(sc, opt);
  std::string words;
  const std::array<double, 2> ref = derived_or_given(opt, sc, setup, words);
  if (source) *source = words;
  return ref;
}

ParetoResult run_pareto(const ParetoOptions& opt, const std::function<void(const std::string&)>& log,
                        const ParetoHooks& hooks) {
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
  res.hv_reference = derived_or_given(opt, sc, setup, res.hv_reference_source);
  {
    const double di = std::abs(setup.target.i - setup.chaser_i_rad);
    // Rocket equation mp = m0 (1 - exp(-dv / (Isp g0))) (core/propulsion/thruster.hpp).
    const Thruster thruster(sc.thruster.thrust_n, sc.thruster.isp_s);
    res.impulsive_dv_m_s =
        hohmann_plane_change_optimal(setup.mu, setup.chaser_a_km, setup.target.a_km, di).total_km_s() * 1e3;
    res.edelbaum_dv_m_s = edelbaum_dv(setup.mu, setup.chaser_a_km, setup.target.a_km, di) * 1e3;
    res.impulsive_propellant_kg = thruster.propellant_for_dv_kg(res.start_mass_kg, res.impulsive_dv_m_s);
    res.edelbaum_propellant_kg = thruster.propellant_for_dv_kg(res.start_mass_kg, res.edelbaum_dv_m_s);
    const NodeTarget nt = moving_node_target(setup.target, setup.debris_at_start.s, setup.forces);
    res.debris_node_rate_deg_day = setup.has_j2 ? nt.raan_rate_rad_s * 86400.0 * deg_per_rad : 0.0;
  }
  log_line(log, fmt::format("pareto: {} ({} forces), start mass {:.3f} kg; impulsive optimum {:.2f} m/s ({:.4f} kg), "
                            "Edelbaum {:.2f} m/s ({:.4f} kg); Q-law node {}{}",
                            opt.file, res.forces, res.start_mass_kg, res.impulsive_dv_m_s, res.impulsive_propellant_kg,
                            res.edelbaum_dv_m_s, res.edelbaum_propellant_kg, opt.qlaw_node,
                            setup.has_j2 ? fmt::format(" (debris node {:+.4f} deg/day)", res.debris_node_rate_deg_day)
                                         : std::string(" (no J2: the node does not move)")));

  // ---- NSGA-II per law ----
  for (const std::string& law : opt.laws) {
    LawFront lf;
    lf.law = law;
    lf.eta_bounds = eta_bounds(law);
    lf.variables = variables_of(setup, law);
    lf.node = !holds_node(leg_law_settings(setup.phase.law, law)) ? "free" : setup.qlaw_moving ? "moving" : "fixed";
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
    if (hooks.progress) hooks.progress->start("pareto " + law, opt.population * (opt.generations + 1));
    def.batch_fitness = [&](std::span<const double> xs) {
      // A stored generation is replayed, a new one flown and stored (studies/pareto/pareto_journal.hpp).
      const std::string label = fmt::format("{} generation {}", law, generation);
      const std::optional<std::string> was = hooks.journal ? hooks.journal->replay(label) : std::nullopt;
      std::vector<ParetoLeg> legs =
          was ? decode_generation(*was, {xs.begin(), xs.end()}, label) : fly_batch(setup, law, vars, xs);
      if (!was && hooks.journal) hooks.journal->append(label, encode_generation({xs.begin(), xs.end()}, legs));
      std::vector<double> f;
      std::size_t ok = 0;
      for (ParetoLeg& l : legs) {
        const std::vector<double> v = fitness_of(l);
        f.insert(f.end(), v.begin(), v.end());
        ok += l.converged();
        l.generation = generation;
        flown.push_back(l);
      }
      log_line(log, fmt::format("{}: generation {}/{}: {} legs, {} converged{}", law, generation, opt.generations,
                                legs.size(), ok, was ? " (stored)" : ""));
      ++generation;
      if (hooks.progress) hooks.progress->add(legs.size(), legs.size() - ok);
      // SIGINT / SIGTERM: the generation in flight is stored; stop before the next one
      if (hooks.journal && stop_signal() != 0) throw StudyStopped(stop_signal());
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
    x0.reserve(vars.size());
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
    lf.hypervolume = optim::hypervolume_2d(fp, res.hv_reference);
    log_line(log, fmt::format("{}: {} legs flown, {} converged; front {} points (final population {}), hypervolume "
                              "{:.4f} d kg",
                              law, lf.evaluations, lf.converged, lf.front.size(), lf.final_population_front,
                              lf.hypervolume));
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
  // The searches run at once, each in a thread of its own, their legs flown in lockstep on the
  // batch engine (Lockstep: every round, the legs all waiting searches asked for, one batch per law).
  Lockstep lockstep(tasks.size());
  if (hooks.progress) hooks.progress->start("pareto eps searches", tasks.size());
  auto search = [&](std::size_t ti) {
    EpsTask& t = tasks[ti];
    const std::string& law = res.laws[t.law].law;
    const std::vector<ParetoVariable>& vars = res.laws[t.law].variables;
    const std::size_t n = vars.size();
    ParetoLeg best = t.p.start;
    const double eps = t.p.eps_days;
    auto fitness = [&](std::span<const double> u) {
      std::vector<double> x(n);
      for (std::size_t j = 0; j < n; ++j) x[j] = vars[j].lo + std::clamp(u[j], 0.0, 1.0) * (vars[j].hi - vars[j].lo);
      const ParetoLeg l = lockstep.evaluate(ti, std::move(x));
      if (!std::isfinite(l.tof_days) || !std::isfinite(l.propellant_kg)) return std::vector<double>{kNaN, kNaN, kNaN};
      if (l.converged() && l.tof_days <= eps && l.propellant_kg < best.propellant_kg) best = l;
      return std::vector<double>{l.propellant_kg, l.tof_days - eps, l.converged() ? 0.0 : 1.0};
    };
    const optim::Problem p({.name = fmt::format("eps {} {}", law, eps),
                            .lower = std::vector<double>(n, 0.0),
                            .upper = std::vector<double>(n, 1.0),
                            .n_objectives = 1,
                            .n_inequalities = 2,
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
    if (hooks.progress) hooks.progress->add(1);
  };
  std::size_t eps_round = 0;
  bool stopping = false;
  lockstep.run(search, [&](const std::vector<Lockstep::Request>& reqs) {
    // Each round is stored; a stored one is replayed (studies/pareto/pareto_journal.hpp). Once a
    // signal asked to stop, every round fails at once: the searches end and lockstep.run rethrows.
    if (stopping) throw StudyStopped(stop_signal());
    const std::string label = fmt::format("eps round {}", eps_round++);
    std::vector<EpsRoundEntry> entries;
    if (hooks.journal)
      for (const Lockstep::Request& q : reqs) entries.push_back({q.task, q.x});
    if (const std::optional<std::string> was = hooks.journal ? hooks.journal->replay(label) : std::nullopt)
      return decode_eps_round(*was, entries, label);
    std::vector<ParetoLeg> legs(reqs.size());
    // one batch per law, the laws side by side
    tbb::parallel_for(std::size_t(0), res.laws.size(), [&](std::size_t li) {
      std::vector<double> xs;
      std::vector<std::size_t> which;
      for (std::size_t k = 0; k < reqs.size(); ++k)
        if (tasks[reqs[k].task].law == li) xs.insert(xs.end(), reqs[k].x.begin(), reqs[k].x.end()), which.push_back(k);
      if (which.empty()) return;
      const std::vector<ParetoLeg> flown = fly_batch(setup, res.laws[li].law, res.laws[li].variables, xs);
      for (std::size_t j = 0; j < which.size(); ++j) legs[which[j]] = flown[j];
    });
    if (hooks.journal) {
      hooks.journal->append(label, encode_eps_round(entries, legs));
      if (stop_signal() != 0) {
        stopping = true;
        throw StudyStopped(stop_signal());
      }
    }
    return legs;
  });
  if (hooks.progress) hooks.progress->finish();
  for (EpsTask& t : tasks) res.laws[t.law].eps.push_back(t.p);

  // ---- files ----
  fs::create_directories(opt.out_dir);
  nlohmann::json laws = nlohmann::json::array();
  for (LawFront& lf : res.laws) {
    lf.front_csv = opt.out_dir + "/front_" + lf.law + ".csv";
    lf.eps_csv = opt.out_dir + "/eps_" + lf.law + ".csv";
    // Each file atomically (studies/output/atomic_write.hpp): a full disk is an OutputError
    // naming the file, never a 0-byte file and exit 0.
    {
      std::ostringstream f;
      f << "law," << kLegCsvHeader << ",outcome,generation\n";
      for (const ParetoLeg& l : lf.front)
        f << fmt::format("{},{},{},{}\n", lf.law, leg_csv(l), csv_field(l.outcome), l.generation);
      write_file_atomic(lf.front_csv, f.str());
    }
    {
      std::ostringstream f;
      f << "law,eps_days," << prefixed_header("start_") << "," << kLegCsvHeader
        << ",improvement_kg,nlopt_status,evaluations\n";
      for (const EpsConstraintPoint& e : lf.eps)
        f << fmt::format("{},{},{},{},{},{},{}\n", lf.law, e.eps_days, leg_csv(e.start), leg_csv(e.best),
                         e.start.propellant_kg - e.best.propellant_kg, e.nlopt_status, e.evaluations);
      write_file_atomic(lf.eps_csv, f.str());
    }
    nlohmann::json eps = nlohmann::json::array();
    for (const EpsConstraintPoint& e : lf.eps)
      eps.push_back({{"eps_days", e.eps_days},
                     {"start", leg_json(e.start)},
                     {"best", leg_json(e.best)},
                     {"improvement_kg", e.start.propellant_kg - e.best.propellant_kg},
                     {"nlopt_status", e.nlopt_status},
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
      for (const ParetoLeg& l : lf.front)
        pe_lo = std::min(pe_lo, l.plane_error_deg), pe_hi = std::max(pe_hi, l.plane_error_deg);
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
      {"qlaw_node",
       {{"asked", opt.qlaw_node},
        {"in_effect", setup.qlaw_moving ? "moving" : "fixed"},
        {"debris_node_rate_deg_day", res.debris_node_rate_deg_day}}},
      {"thrust_n", range_json(setup.thrust, sc.thruster.thrust_n)},
      {"rated_thrust_n", res.rated_thrust_n},
      {"start_delay_days", range_json(setup.delay, 0.0)},
      {"start_mass_kg", res.start_mass_kg},
      {"isp_s", res.isp_s},
      {"hv_reference",
       {{"tof_days", res.hv_reference[0]},
        {"propellant_kg", res.hv_reference[1]},
        {"source", res.hv_reference_source}}},
      {"bounds",
       {{"impulsive_optimum_dv_m_s", res.impulsive_dv_m_s},
        {"impulsive_optimum_propellant_kg", res.impulsive_propellant_kg},
        {"edelbaum_dv_m_s", res.edelbaum_dv_m_s},
        {"edelbaum_propellant_kg", res.edelbaum_propellant_kg}}},
      {"laws", laws},
      {"summary_json", res.summary_json},
      {"figure", opt.out_dir + "/pareto.png (studies/pareto/plot_pareto.py " + opt.out_dir + ")"}};
  write_file_atomic(res.summary_json, summary.dump(2) + "\n");
  return res;
}

int pareto_command(const ParetoOptions& opt, std::ostream& out, std::ostream& err) {
  // Progress (studies/progress/progress.hpp): a terminal line, or JSON lines (then no log lines,
  // so that stderr carries JSON only).
  Progress progress(err, progress_mode(opt.quiet, opt.json_progress));
  std::function<void(const std::string&)> log;
  if (!opt.quiet && !opt.json_progress)
    log = [&err, tty = progress.active()](const std::string& line) {
      err << (tty ? "\r\x1b[K" : "") << line << std::endl;  // over the progress line
    };
  // Before any work: the folder writable, locked for this run, no earlier files unless
  // --overwrite / --resume (studies/output/output_folder.hpp). The manifest goes last.
  std::vector<std::string> mine = {"summary.json", "pareto.png"};
  for (const std::string& law : opt.laws) mine.insert(mine.end(), {"front_" + law + ".csv", "eps_" + law + ".csv"});
  std::vector<std::string> removed_by_overwrite = mine;  // the outputs and the results store
  removed_by_overwrite.insert(removed_by_overwrite.end(),
                              {kStoreFile, std::string(kStoreFile) + "-wal", std::string(kStoreFile) + "-shm"});
  OutputFolder folder(opt.out_dir, folder_mode(opt.overwrite, opt.resume, "lotus pareto"), "pareto",
                      removed_by_overwrite);
  Manifest manifest("pareto");
  manifest.add_input("scenario", opt.file);
  manifest.set_seed("nsga2", opt.seed);
  manifest.set_threads(opt.threads);
  // The results store (studies/pareto/pareto_journal.hpp): every finished generation and eps
  // round, so that a killed or interrupted run continues with --resume. SIGINT / SIGTERM finish
  // the generation or round in flight, store it and stop.
  validate(opt);
  clear_stop();
  StopOnSignals signals;
  Journal journal(open_journal_store(opt.out_dir, pareto_store_meta(opt), opt.resume, "pareto"));
  if (journal.stored() > 0) log_line(log, fmt::format("pareto: resuming: {} stored steps", journal.stored()));
  ParetoResult r;
  try {
    r = run_pareto(opt, log, {&journal, &progress});
  } catch (const StudyStopped& s) {
    progress.finish();
    std::vector<std::string> words = {opt.program, "pareto", opt.file, "--out", opt.out_dir, "--resume"};
    if (opt.forces) words.insert(words.end(), {"--forces", *opt.forces});
    words.insert(words.end(),
                 {"--population", std::to_string(opt.population), "--generations", std::to_string(opt.generations),
                  "--seed", std::to_string(opt.seed), "--eps-points", std::to_string(opt.eps_points),
                  "--eps-evaluations", std::to_string(opt.eps_max_evaluations)});
    if (opt.hv_reference != ParetoOptions{}.hv_reference)
      words.insert(words.end(), {"--hv-reference", fmt::format("{},{}", opt.hv_reference[0], opt.hv_reference[1])});
    if (opt.laws != ParetoOptions{}.laws) {
      std::string laws;
      for (const std::string& l : opt.laws) laws += (laws.empty() ? "" : ",") + l;
      words.insert(words.end(), {"--laws", laws});
    }
    if (opt.qlaw_node != "moving") words.insert(words.end(), {"--qlaw-node", opt.qlaw_node});
    if (!opt.thrust_n.empty()) words.insert(words.end(), {"--thrust-n", opt.thrust_n});
    if (!opt.start_delay_days.empty()) words.insert(words.end(), {"--start-delay-days", opt.start_delay_days});
    if (opt.threads != 0) words.insert(words.end(), {"--threads", std::to_string(opt.threads)});
    if (opt.json) words.push_back("--json");
    err << fmt::format(
        "lotus pareto: stopped by {}: the generation or search round in flight finished; {} steps are stored in "
        "{}\nresume with: {}\n",
        signal_name(s.signal_number), journal.position(), journal.store().path(), shell_command(words));
    return 128 + s.signal_number;
  }
  journal.store().checkpoint();  // one file: the log folded in
  for (const std::string& f : mine) folder.record(f);
  manifest.add_preset_data(r.forces);
  manifest.details() = {{"scenario", r.scenario},
                        {"forces", r.forces},
                        {"population", opt.population},
                        {"generations", opt.generations},
                        {"laws", opt.laws}};
  manifest.write(folder);
  bool all = true;
  for (const LawFront& lf : r.laws) all = all && !lf.front.empty();
  if (opt.json) {
    std::ifstream f(r.summary_json);
    out << nlohmann::json::parse(f).dump(2) << "\n";
  } else {
    out << fmt::format(
        "lotus pareto {} ({} forces): impulsive optimum {:.2f} m/s = {:.4f} kg, Edelbaum {:.2f} m/s = "
        "{:.4f} kg (from {:.3f} kg at Isp {:.0f} s)\n",
        r.scenario, r.forces, r.impulsive_dv_m_s, r.impulsive_propellant_kg, r.edelbaum_dv_m_s,
        r.edelbaum_propellant_kg, r.start_mass_kg, r.isp_s);
    for (const LawFront& lf : r.laws) {
      std::string names;
      for (const ParetoVariable& v : lf.variables) names += (names.empty() ? "" : ", ") + v.name;
      out << fmt::format(
          "  {:4s} (node {}; x = {}): front {} points of {} converged legs ({} flown), hypervolume "
          "{:.4f} d kg against ({:g} d, {:g} kg)",
          lf.law, lf.node, names, lf.front.size(), lf.converged, lf.evaluations, lf.hypervolume, r.hv_reference[0],
          r.hv_reference[1]);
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
