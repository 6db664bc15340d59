#include "studies/legs/transfer_leg.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/batch/batch_runner.hpp"
#include "core/constants/constants.hpp"
#include "core/dynamics/guided_system.hpp"
#include "core/errors/input_error.hpp"
#include "core/math/lane.hpp"
#include "core/time/time.hpp"
#include "studies/forces/presets.hpp"
#include "studies/legs/leg_laws.hpp"

namespace lotus::studies {

namespace {

constexpr const char* kWhere = "fly_legs";
/// The moving node's fixed-point iteration (as fly_transfer_leg): at most 6 re-flights, settled
/// when the stop moves by < 60 s.
constexpr int kMaxReflights = 6;
constexpr double kStopTolS = 60.0;

/// One case's fixed part: its start, the debris's node there, the law settings, the thruster.
struct CaseSetup {
  LegStart start;
  NodeTarget node;
  Keplerian<double> target{};  ///< what the law aims at (the node's RAAN at the start if moving)
  double rate_rad_s = 0.0;     ///< the node's rate (moving), else NaN
  Keplerian<double> k0{};      ///< osculating start
  LawSpec law;
  LawSettings settings;  ///< the law's spec with the design's weights and threshold (apply_design)
  double thrust_n = 0.0, mdot_kg_s = 0.0;
};

/// One flight of a round: case, the RAAN aimed at, whether it is also tested at the stop.
struct Request {
  std::size_t c;
  double raan_t;
  bool raan_on;
};

template <class Law>
bool shares_pack(const Law& proto, const Law& other) {
  // a law without per-lane values flies each case in a pack of its own
  if constexpr (!GuidedSystem<dvec, Law>::has_lane_params) {
    return false;
  } else {
    try {
      auto lp = proto.template lane_params<double>();
      proto.set_lane_params(lp, 0, other);
      return true;
    } catch (const InputError&) {
      return false;
    }
  }
}

/// Flies the requests of one round, laws[k] the law of reqs[k]: cases sharing a pack in one
/// batch-engine call per group, results by request.
template <class Law>
std::vector<batch::CaseResult<7>> fly_round(const TransferLeg& leg, const std::vector<CaseSetup>& cases,
                                            const std::vector<Request>& reqs, const std::vector<Law>& laws) {
  using Sys = GuidedSystem<dvec, Law>;
  const bool duty = leg.thruster.duty_on_s > 0.0 && leg.thruster.duty_off_s > 0.0;
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t k = 0; k < reqs.size(); ++k) {
    auto g = std::find_if(groups.begin(), groups.end(), [&](const std::vector<std::size_t>& gr) {
      // the duty cycle's phase is the pack's: with one, the same start time
      if (duty && cases[reqs[gr[0]].c].start.t_s != cases[reqs[k].c].start.t_s) return false;
      return shares_pack(laws[gr[0]], laws[k]);
    });
    if (g == groups.end())
      groups.push_back({k});
    else
      g->push_back(k);
  }
  const ode::Settings st = leg_integrator_settings(leg.tol);
  const double c_m_s = leg.thruster.isp_s * g0_m_s2;
  std::vector<batch::CaseResult<7>> out(reqs.size());
  for (const std::vector<std::size_t>& gr : groups) {
    // As fly_transfer_leg's set_up: forces, epoch, coasting on, the duty cycle from the start.
    Sys proto;
    proto.forces = leg.forces;
    proto.epoch_tt_s = leg.epoch_tt_s;
    proto.coasting = true;
    if (duty) proto.duty = {leg.thruster.duty_on_s, leg.thruster.duty_off_s, cases[reqs[gr[0]].c].start.t_s};
    proto.law = laws[gr[0]];
    std::vector<batch::CaseResult<7>> part;
    batch::run<ode::Dop853>(
        gr.size(), proto,
        [&](Sys& sys, int l, std::size_t j) {
          const std::size_t k = gr[j];
          const CaseSetup& c = cases[reqs[k].c];
          if constexpr (Sys::has_lane_params) sys.set_law_lane(l, laws[k]);
          set_lane(sys.thrust_n, l, c.thrust_n);
          set_lane(sys.mdot_kg_s, l, c.mdot_kg_s);
          set_lane(sys.dry_mass_kg, l, 1e-3 * c.start.mass_kg);
          const CartesianState<double>& s = c.start.state;
          return batch::CaseStart<7>{
              c.start.t_s,
              {s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z, c.start.mass_kg},
              c.start.t_s + c.law.max_duration_s,
              c_m_s};
        },
        st, part);
    for (std::size_t j = 0; j < gr.size(); ++j) out[gr[j]] = std::move(part[j]);
  }
  return out;
}

/// Round 0 and the moving node's re-flight rounds (see the header) with laws made by
/// make(case, raan_t, raan_on).
template <class Law, class Make>
void fly_rounds(const TransferLeg& leg, const std::vector<CaseSetup>& cases, const std::vector<std::size_t>& ok,
                bool moving, Make&& make, std::vector<LegFlight>& res) {
  const double c_m_s = leg.thruster.isp_s * g0_m_s2;
  std::vector<Request> reqs;
  reqs.reserve(ok.size());
  for (std::size_t c : ok) reqs.push_back({c, cases[c].target.raan, false});
  for (int round = 0; !reqs.empty(); ++round) {
    std::vector<Law> laws;
    laws.reserve(reqs.size());
    for (const Request& r : reqs) laws.push_back(make(cases[r.c], r.raan_t, r.raan_on));
    const std::vector<batch::CaseResult<7>> out = fly_round<Law>(leg, cases, reqs, laws);
    std::vector<Request> next;
    for (std::size_t k = 0; k < reqs.size(); ++k) {
      const CaseSetup& c = cases[reqs[k].c];
      LegFlight& f = res[reqs[k].c];
      const batch::CaseResult<7>& o = out[k];
      const double t_guess = f.t_end_s;
      f.outcome = o.outcome;
      f.t_end_s = o.t_s;
      f.final_state = {{o.y[0], o.y[1], o.y[2]}, {o.y[3], o.y[4], o.y[5]}};
      f.mass_end_kg = o.y[6];
      // as fly_transfer_leg's fill_common
      f.propellant_kg = c.start.mass_kg - o.y[6];
      f.dv_m_s = c_m_s * std::log(c.start.mass_kg / o.y[6]);
      f.steps = o.steps;
      f.raan_targeted_rad = reqs[k].raan_t;
      if (!moving) continue;
      if (round == 0) {
        f.settled = false;
      } else {
        f.reflights = round;
        if (std::abs(f.t_end_s - t_guess) < kStopTolS) {
          f.settled = true;
          continue;
        }
      }
      // re-fly while converged and within the iteration's budget
      if (f.outcome == Outcome::converged && round + 1 <= kMaxReflights)
        next.push_back({reqs[k].c, c.target.raan + c.rate_rad_s * (f.t_end_s - c.start.t_s), true});
    }
    reqs = std::move(next);
  }
}

}  // namespace

TransferLeg make_transfer_leg(const Scenario& sc, std::size_t phase_index, const std::string& forces,
                              const std::string& forces_where) {
  const std::string field = "phase[" + std::to_string(phase_index) + "].kind";
  if (phase_index >= sc.phases.size() || sc.phases[phase_index].kind != "transfer")
    throw InputError(sc.file, field, phase_index >= sc.phases.size() ? "no phase" : sc.phases[phase_index].kind,
                     "transfer (the leg flies the scenario's transfer phase)");
  TransferLeg s;
  s.phase = sc.phases[phase_index];
  s.phase.compare.clear();
  s.epoch_tt_s = iso8601_to_tt_s(sc.epoch_utc);
  s.forces =
      force_preset(forces, s.epoch_tt_s, {sc.chaser.cd, sc.chaser.drag_area_m2, sc.chaser.cr, sc.chaser.srp_area_m2},
                   forces_where, sc.propagator.hpop_degree);
  s.target_forces =
      force_preset(forces, s.epoch_tt_s, {sc.target.cd, sc.target.drag_area_m2, sc.target.cr, sc.target.srp_area_m2},
                   forces_where, sc.propagator.hpop_degree);
  s.mu = s.forces.gravity.model.mu_km3_s2;
  s.re_km = s.forces.gravity.model.re_km;
  s.j2 = s.forces.gravity.model.j[2];
  s.has_j2 = has_j2(s.forces);
  s.thruster = sc.thruster;
  s.fc.epoch_tt_s = s.epoch_tt_s;
  s.fc.settings.rtol = sc.propagator.rtol;
  s.fc.settings.atol = sc.propagator.atol;
  s.tol = leg_tolerances(sc.propagator);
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
  const bool chaser_tle = !o.is_elements();  // a TLE or a Cartesian start: its osculating values
  s.chaser_a_km = chaser_tle ? k0.a_km : o.a_km;
  s.chaser_i_rad = chaser_tle ? k0.i : o.i_deg * rad_per_deg;
  const OrbitSpec& t = sc.target.orbit;
  const CartesianState<double> t0 = initial_state(sc, t, "target.orbit", s.epoch_tt_s, s.mu);
  if (!t.is_elements()) {
    const Keplerian<double> kt = cartesian_to_keplerian(t0, s.mu);
    s.target = {kt.a_km, kt.e, kt.i, kt.raan, 0.0, 0.0};
  } else {
    s.target = {t.a_km, t.e, t.i_deg * rad_per_deg, t.raan_deg * rad_per_deg, 0.0, 0.0};
  }
  // The debris as lotus run flies it (mean start), to the nominal start of the leg.
  s.debris_at_start = {0.0, mean_start(t, t0, s.fc, s.target_forces, s.mu, mean_planning), sc.target.mass_kg};
  if (s.start.t_s > 0.0) s.debris_at_start = coast_to(s.fc, s.target_forces, s.debris_at_start, s.start.t_s);
  return s;
}

std::vector<LegFlight> fly_legs(const TransferLeg& leg, const std::string& method, bool moving_node,
                                const std::vector<LegDesign>& designs) {
  if (!is_leg_law(method)) throw InputError(kWhere, "method", method, "must be dag | qlaw | qlaw-keplerian | kluever");
  return fly_legs(leg, leg_law_settings(leg.phase.law, method), moving_node, designs);
}

std::vector<LegFlight> fly_legs(const TransferLeg& leg, const LawSettings& spec, bool moving_node,
                                const std::vector<LegDesign>& designs) {
  // ---- input (as fly_transfer_leg) ----
  const bool is_qlaw = std::holds_alternative<QLawSpec>(spec), is_dag = std::holds_alternative<DagSpec>(spec);
  require_positive(kWhere, "thruster.isp_s", leg.thruster.isp_s);
  require_positive(kWhere, "start.mass_kg", leg.start.mass_kg);
  leg.forces.validate(kWhere);
  const LawSpec& law = leg.phase.law;
  require_positive(kWhere, "target.a_km", leg.target.a_km);
  require_in_range(kWhere, "target.e", leg.target.e, 0.0, 1.0 - 1e-6, "must lie in [0, 1)");
  require_in_range(kWhere, "target.i", leg.target.i, 0.0, pi, "must lie in [0, pi] rad");
  require_positive(kWhere, "law.max_duration_s", law.max_duration_s);
  require_positive(kWhere, "law.a_tol_km", law.a_tol_km);
  require_positive(kWhere, "law.e_tol", law.e_tol);
  require_positive(kWhere, "law.i_tol_deg", law.i_tol_deg);
  if (is_qlaw && !(leg.target.i < pi - 1e-3))
    throw InputError(kWhere, "target.i", to_text(leg.target.i),
                     "must be < pi - 1e-3 rad for the qlaw (prograde equinoctial elements, singular at 180 deg)");
  const double i_tol = law.i_tol_deg * rad_per_deg;
  const bool moving = moving_node && leg.has_j2;
  if (moving && is_dag && std::sin(leg.target.i) <= std::sin(std::min(i_tol, 0.5 * pi)))
    throw InputError(kWhere, "moving_node", "true", "needs a non-equatorial target (its RAAN is undefined)");
  for (std::size_t k = 0; k < designs.size(); ++k) {
    const std::string f = "designs[" + std::to_string(k) + "]";
    require_positive(kWhere, f + ".thrust_n", designs[k].thrust_n);
    require_in_range(kWhere, f + ".start_delay_s", designs[k].start_delay_s, 0.0, 1e300, "must be >= 0");
  }

  // ---- the cases: delayed starts (one coast per distinct delay, in parallel), node, law ----
  const std::size_t n = designs.size();
  std::vector<LegFlight> res(n);
  std::vector<CaseSetup> cases(n);
  std::map<double, std::size_t> delays;  // delay -> index into starts
  for (const LegDesign& d : designs) delays.emplace(d.start_delay_s, 0);
  std::vector<double> delay_list;
  for (auto& [d, i] : delays) i = delay_list.size(), delay_list.push_back(d);
  struct Start {
    LegStart chaser;
    Body debris;
    std::string failure;
  };
  std::vector<Start> starts(delay_list.size());
  tbb::parallel_for(std::size_t(0), delay_list.size(), [&](std::size_t i) {
    Start& s = starts[i];
    s.chaser = leg.start;
    s.debris = leg.debris_at_start;
    if (!(delay_list[i] > 0.0)) return;
    try {
      // Both coast to the delayed start under the leg's forces.
      const double t1 = leg.start.t_s + delay_list[i];
      const Body c = coast_to(leg.fc, leg.forces, Body{leg.start.t_s, leg.start.state, leg.start.mass_kg}, t1);
      s.chaser = {c.t_s, c.s, c.mass_kg};
      s.debris = coast_to(leg.fc, leg.target_forces, s.debris, t1);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      s.failure = e.what();
    }
  });
  std::vector<std::size_t> ok;
  for (std::size_t k = 0; k < n; ++k) {
    const LegDesign& d = designs[k];
    const Start& s = starts[delays.at(d.start_delay_s)];
    CaseSetup& c = cases[k];
    c.start = s.chaser;
    res[k].start = s.chaser;
    if (!s.failure.empty()) {
      res[k].failure = s.failure;
      continue;
    }
    // The debris's node at the start and its secular J2 rate (leg_setup.hpp; without J2 the
    // scenario's RAAN and no rate).
    c.node = moving_node_target(leg.target, s.debris.s, leg.forces);
    res[k].node = c.node;
    c.target = moving ? c.node.target : leg.target;
    c.rate_rad_s = moving ? c.node.raan_rate_rad_s : std::numeric_limits<double>::quiet_NaN();
    c.k0 = cartesian_to_keplerian(c.start.state, leg.mu);
    c.law = law;
    c.law.eta_min = d.eta_min;
    c.law.w_a = d.w_a;
    c.law.w_e = d.w_e;
    c.law.w_i = d.w_i;
    c.settings = spec;
    apply_design(c.settings, d.eta_min, d.w_a, d.w_e, d.w_i);
    c.thrust_n = d.thrust_n;
    // the mass flow follows the thrust: mdot = F / (Isp g0) (fly_transfer_leg's set_up)
    c.mdot_kg_s = d.thrust_n / (leg.thruster.isp_s * g0_m_s2);
    res[k].settled = !moving;
    ok.push_back(k);
  }

  // ---- the flights: the law of fly_transfer_leg (mean steering and stop under J2) ----
  const bool mean_stop = leg.forces.field ? leg.forces.field->gravity->degree() >= 2 : leg.forces.gravity.n_max >= 2;
  const double mu = leg.mu, j2 = leg.forces.gravity.model.j[2], re_km = leg.forces.gravity.model.re_km;
  // The law objects of fly_transfer_leg (leg_laws.hpp with_leg_law: mean steering and stop under
  // J2), one type per law, each case's aimed at its RAAN of the round.
  with_leg_law(spec, LegForm{mean_stop, re_km, j2}, [&](auto make) {
    using L = decltype(make(spec, law, LegAim{}));
    fly_rounds<L>(
        leg, cases, ok, moving,
        [&](const CaseSetup& c, double raan_t, bool raan_on) {
          const LegAim aim{mu, c.k0, c.target, raan_t, raan_on};
          return make(aim_law(c.settings, aim), c.law, aim);
        },
        res);
  });
  return res;
}

}  // namespace lotus::studies
