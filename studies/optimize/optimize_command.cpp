#include "studies/optimize/optimize_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "core/propulsion/thruster.hpp"
#include "core/time/time.hpp"
#include "optim/impulsive/impulsive_transfer.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/scenario/scenario_file.hpp"

namespace lotus::studies {

namespace {

constexpr const char* kWhere = "lotus optimize";

/// The orbit of a scenario at its epoch in GCRF (elements: osculating, two-body mu; TLE: SGP4 and
/// TEME -> GCRF): the mission runner's set-up, studies/mission/leg_setup.hpp.
CartesianState<double> orbit_state(const Scenario& sc, const OrbitSpec& o, const std::string& field, double mu) {
  return initial_state(sc, o, field, iso8601_to_tt_s(sc.epoch_utc), mu);
}

nlohmann::json burns_json(const std::vector<optim::ImpulsiveBurn>& burns) {
  nlohmann::json a = nlohmann::json::array();
  for (const optim::ImpulsiveBurn& b : burns)
    a.push_back({{"t_s", b.t_s},
                 {"dv_m_s", b.dv_mag_km_s * 1e3},
                 {"dv_ric_m_s", {b.dv_ric_km_s.x * 1e3, b.dv_ric_km_s.y * 1e3, b.dv_ric_km_s.z * 1e3}},
                 {"dv_gcrf_m_s", {b.dv_km_s.x * 1e3, b.dv_km_s.y * 1e3, b.dv_km_s.z * 1e3}}});
  return a;
}

}  // namespace

int run_optimize(const OptimizeOptions& opt, std::ostream& out) {
  if (opt.impulses != 2 && opt.impulses != 3)
    throw InputError(kWhere, "--impulses", std::to_string(opt.impulses), "must be 2 or 3");
  require_positive(kWhere, "--max-coast-orbits", opt.max_coast_orbits);
  const Scenario sc = load_scenario(opt.file);
  const double mu = ggm05s.mu_km3_s2;
  require_positive(sc.file, "thruster.isp_s", sc.thruster.isp_s);

  const CartesianState<double> start = orbit_state(sc, sc.chaser.orbit, "chaser.orbit", mu);
  const bool tle_target = !sc.target.orbit.is_elements();  // a TLE or a Cartesian target: its osculating elements
  optim::CircularOrbit target;
  double target_e = sc.target.orbit.e;
  if (tle_target) {
    const Keplerian<double> k = cartesian_to_keplerian(orbit_state(sc, sc.target.orbit, "target.orbit", mu), mu);
    target = {k.a_km, k.i, k.raan};
    target_e = k.e;
  } else {
    target = {sc.target.orbit.a_km, sc.target.orbit.i_deg * rad_per_deg, sc.target.orbit.raan_deg * rad_per_deg};
  }

  optim::ImpulsiveTransferOptions o;
  o.n_impulses = opt.impulses;
  o.max_coast_orbits = opt.max_coast_orbits;
  const optim::ImpulsiveTransferResult r = optim::optimal_impulsive_transfer(start, mu, target, o);

  // Comparisons, two-body from the same start, and the closed-form circle optimum.
  const optim::FlownSequence paper = optim::fly_sequence(start, mu, optim::separate_sequence(start, mu, target));
  const optim::FlownSequence split =
      optim::fly_sequence(start, mu, optim::hohmann_split_sequence(start, mu, target, 0, true));
  const Keplerian<double> k0 = cartesian_to_keplerian(start, mu);
  const Vec3<double> w{std::sin(target.i_rad) * std::sin(target.raan_rad),
                       -std::sin(target.i_rad) * std::cos(target.raan_rad), std::cos(target.i_rad)};
  const double theta = std::acos(std::clamp(dot(unit(cross(start.r_km, start.v_km_s)), w), -1.0, 1.0));
  const double circle_opt = hohmann_plane_change_optimal(mu, k0.a_km, target.a_km, theta).total_km_s();
  const double circle_sep =
      hohmann(mu, k0.a_km, target.a_km).total_km_s() + plane_change_dv(circular_speed(mu, target.a_km), theta);

  const double m0 = sc.chaser.dry_mass_kg + sc.chaser.propellant_kg;
  // Rocket equation mp = m0 (1 - exp(-dv / (Isp g0))) (core/propulsion/thruster.hpp).
  const Thruster thruster(sc.thruster.thrust_n, sc.thruster.isp_s);
  const auto propellant = [&](double dv_km_s) { return thruster.propellant_for_dv_kg(m0, dv_km_s * 1e3); };
  const double dv = r.total_dv_km_s;
  const bool ok = optim::converged(r.status) && r.feasible;

  std::vector<std::string> notes;
  notes.push_back(
      fmt::format("two-body (mu {} km^3/s^2, GGM05S); the scenario's elements taken as osculating at the epoch; "
                  "the full-fidelity mission (lotus run) adds J2's short-period terms and mean-element planning",
                  mu));
  if (target_e != 0.0)
    notes.push_back(
        fmt::format("the target's e = {:.6g} is taken as 0: the optimum ends on the circle "
                    "a = {:.3f} km in the target's plane",
                    target_e, target.a_km));
  notes.push_back(
      fmt::format("objective: sum sqrt(|dv|^2 + eps^2), eps = {:g} km/s; delta_v_m_s is sum |dv|", o.smoothing_km_s));

  if (opt.json) {
    nlohmann::json j;
    j["scenario"] = sc.name;
    j["file"] = sc.file;
    j["model"] = "two-body";
    j["mu_km3_s2"] = mu;
    j["method"] = fmt::format("ipopt impulsive {}", opt.impulses);
    j["burns"] = burns_json(r.burns);
    j["delta_v_m_s"] = dv * 1e3;
    j["propellant_kg"] = propellant(dv);
    j["propellant_available_kg"] = sc.chaser.propellant_kg;
    j["initial_mass_kg"] = m0;
    j["isp_s"] = sc.thruster.isp_s;
    j["final_elements"] = {{"a_km", r.final_elements.a_km},
                           {"e", r.final_elements.e},
                           {"i_deg", r.final_elements.i * deg_per_rad},
                           {"raan_deg", r.final_elements.raan * deg_per_rad}};
    j["target"] = {{"a_km", target.a_km},
                   {"e", 0.0},
                   {"i_deg", target.i_rad * deg_per_rad},
                   {"raan_deg", target.raan_rad * deg_per_rad},
                   {"from", tle_target ? "TLE at the epoch" : "elements"}};
    j["status"] = std::string(optim::to_string(r.status));
    j["iterations"] = r.iterations;
    j["iterations_all_seeds"] = r.total_iterations;
    j["max_violation"] = r.max_violation;
    j["seed"] = r.seed;
    nlohmann::json seeds = nlohmann::json::array();
    for (const optim::SeedRun& s : r.seeds)
      seeds.push_back({{"name", s.name},
                       {"seed_delta_v_m_s", s.seed_dv_km_s * 1e3},
                       {"delta_v_m_s", s.total_dv_km_s * 1e3},
                       {"status", std::string(optim::to_string(s.status))},
                       {"iterations", s.iterations},
                       {"feasible", s.feasible}});
    j["seeds"] = seeds;
    j["comparison"] = {{"paper_sequence",
                        {{"what",
                          "Hohmann from the perigee, circularise, separate plane change at the next node; "
                          "flown in two-body from the same start"},
                         {"delta_v_m_s", paper.total_dv_km_s * 1e3},
                         {"propellant_kg", propellant(paper.total_dv_km_s)},
                         {"saving_m_s", (paper.total_dv_km_s - dv) * 1e3},
                         {"saving_percent", 100.0 * (paper.total_dv_km_s - dv) / paper.total_dv_km_s},
                         {"burns", burns_json(paper.burns)}}},
                       {"mission_optimal_split",
                        {{"what",
                          "node-to-node Hohmann from the first node with the plane change split optimally "
                          "(lotus run's optimal-split), flown in two-body from the same start"},
                         {"delta_v_m_s", split.total_dv_km_s * 1e3},
                         {"saving_m_s", (split.total_dv_km_s - dv) * 1e3}}},
                       {"circle_optimum",
                        {{"what",
                          "closed form for the start taken as the circle of radius a0 (Vallado sec. 6.4.3, "
                          "hohmann_plane_change_optimal)"},
                         {"a0_km", k0.a_km},
                         {"plane_angle_deg", theta * deg_per_rad},
                         {"delta_v_m_s", circle_opt * 1e3},
                         {"separate_delta_v_m_s", circle_sep * 1e3},
                         {"difference_m_s", (dv - circle_opt) * 1e3}}}};
    j["notes"] = notes;
    out << j.dump(2) << "\n";
    return ok ? 0 : 1;
  }

  out << fmt::format("lotus optimize: {} ({}), two-body optimal {}-impulse transfer by Ipopt\n", sc.name, sc.file,
                     opt.impulses);
  out << fmt::format("  start      a {:.3f} km, e {:.6f}, i {:.4f} deg, RAAN {:.4f} deg\n", k0.a_km, k0.e,
                     k0.i * deg_per_rad, k0.raan * deg_per_rad);
  out << fmt::format("  target     circle a {:.3f} km, i {:.4f} deg, RAAN {:.4f} deg (plane angle {:.4f} deg)\n",
                     target.a_km, target.i_rad * deg_per_rad, target.raan_rad * deg_per_rad, theta * deg_per_rad);
  for (std::size_t k = 0; k < r.burns.size(); ++k) {
    const optim::ImpulsiveBurn& b = r.burns[k];
    out << fmt::format("  burn {}     t {:10.3f} s  |dv| {:9.4f} m/s  RIC ({:9.4f}, {:9.4f}, {:9.4f}) m/s\n", k + 1,
                       b.t_s, b.dv_mag_km_s * 1e3, b.dv_ric_km_s.x * 1e3, b.dv_ric_km_s.y * 1e3, b.dv_ric_km_s.z * 1e3);
  }
  out << fmt::format("  delta-v    {:.4f} m/s, propellant {:.4f} kg of {:.2f} kg on board (Isp {:g} s, {:.2f} kg)\n",
                     dv * 1e3, propellant(dv), sc.chaser.propellant_kg, sc.thruster.isp_s, m0);
  out << fmt::format("  final      a {:.6f} km, e {:.3e}, i {:.6f} deg, RAAN {:.6f} deg\n", r.final_elements.a_km,
                     r.final_elements.e, r.final_elements.i * deg_per_rad, r.final_elements.raan * deg_per_rad);
  out << fmt::format("  ipopt      {}, {} iterations ({} over {} seeds), violation {:.2e}; best seed: {}\n",
                     optim::to_string(r.status), r.iterations, r.total_iterations, r.seeds.size(), r.max_violation,
                     r.seed);
  out << fmt::format(
      "  compare    paper's sequence {:.4f} m/s (saves {:.4f} m/s, {:.1f} %); mission's optimal "
      "split {:.4f} m/s; circle optimum {:.4f} m/s (closed form, circle a0)\n",
      paper.total_dv_km_s * 1e3, (paper.total_dv_km_s - dv) * 1e3,
      100.0 * (paper.total_dv_km_s - dv) / paper.total_dv_km_s, split.total_dv_km_s * 1e3, circle_opt * 1e3);
  for (const std::string& n : notes) out << "  note       " << n << "\n";
  return ok ? 0 : 1;
}

}  // namespace lotus::studies
