// `lotus pareto` (studies/pareto/pareto_command.hpp) on a small run of the mission's transfer leg
// (population 8, 2 generations, two-body forces, 2 epsilon values of 6 legs: about 100 legs, a
// second): the fronts are mutually non-dominated sets of converged legs that no trajectory can push
// below the impulsive optimum, the bounds are the published ones, the files exist and agree with
// the result, a seeded run is reproducible (also with another thread count), and bad input is an
// InputError. Under J2: the moving-node Q-law ends in the debris's plane (checked against the
// debris flown here), the thrust level sets the mass flow and the time as the rocket relations
// say, and a seeded run with the thrust and start-delay variables is reproducible on any thread
// count. Every test prints what it measured.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/constants/constants.hpp"
#include "core/elements/mean_elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/maneuvers/impulsive.hpp"
#include "core/propulsion/thruster.hpp"
#include "core/time/time.hpp"
#include "optim/moo/pareto.hpp"
#include "studies/forces/presets.hpp"
#include "studies/mission/flight.hpp"
#include "studies/mission/leg_setup.hpp"
#include "studies/pareto/pareto_command.hpp"
#include "studies/scenario/scenario_file.hpp"

using namespace lotus;
using namespace lotus::studies;
namespace fs = std::filesystem;

namespace {

const std::string kScenario = std::string(LOTUS_SOURCE_DIR) + "/studies/scenarios/debris_chase.toml";
const fs::path kOut = fs::path(LOTUS_BINARY_DIR) / "test_pareto_command";

ParetoOptions small(const std::string& dir, int threads = 0) {
  ParetoOptions o;
  o.file = kScenario;
  o.out_dir = (kOut / dir).string();
  o.overwrite = true;  // a rerun of the suite replaces its own earlier files (studies/output/README.md)
  o.forces = "two-body";
  o.population = 8;
  o.generations = 2;
  o.seed = 5;
  o.eps_points = 2;
  o.eps_max_evaluations = 6;
  o.threads = threads;
  o.quiet = true;
  return o;
}

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A folder of its own for each test (ctest runs the tests as separate processes, maybe at once).
std::string own(const std::string& tag) {
  return tag + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

/// The small run, once per process for the tests below; its folder is `run1_<first test>`.
const ParetoResult& run1() {
  static const ParetoResult r = [] {
    const std::string dir = own("run1");
    fs::remove_all(kOut / dir);
    return run_pareto(small(dir));
  }();
  return r;
}

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    std::printf("  InputError: %s\n", e.what());
    return e.field();
  }
  return "(no InputError)";
}

/// The study's leg options under J2 (one leg at a time through fly_pareto_legs).
ParetoOptions j2_legs() {
  ParetoOptions o = small("unused");
  o.forces = "j2";
  return o;
}

/// The angle [deg] between the chaser's first-order J2 mean plane at `chaser` and the debris's
/// mean plane at t_s, the debris flown HERE (not by the command): the scenario's target orbit,
/// mean start (leg_setup.hpp, as lotus run), free flight under the j2 preset to t_s.
double plane_angle_to_debris_deg(const CartesianState<double>& chaser, double t_s) {
  const Scenario sc = load_scenario(kScenario);
  FlightContext fc;
  fc.epoch_tt_s = iso8601_to_tt_s(sc.epoch_utc);
  fc.settings.rtol = sc.propagator.rtol;
  fc.settings.atol = sc.propagator.atol;
  const ForceModel fm =
      force_preset("j2", fc.epoch_tt_s, {sc.target.cd, sc.target.drag_area_m2, sc.target.cr, sc.target.srp_area_m2},
                   "test", sc.propagator.hpop_degree);
  const double mu = fm.gravity.model.mu_km3_s2, re = fm.gravity.model.re_km, j2 = fm.gravity.model.j[2];
  const CartesianState<double> d0 = mean_start(
      sc.target.orbit, initial_state(sc, sc.target.orbit, "target.orbit", fc.epoch_tt_s, mu), fc, fm, mu, true);
  const Body d = coast_to(fc, fm, Body{0.0, d0, sc.target.mass_kg}, t_s);
  const CartesianState<double> mc = mean_state_j2(chaser, mu, re, j2), md = mean_state_j2(d.s, mu, re, j2);
  const Vec3<double> hc = unit(cross(mc.r_km, mc.v_km_s)), hd = unit(cross(md.r_km, md.v_km_s));
  return std::atan2(norm(cross(hc, hd)), dot(hc, hd)) * deg_per_rad;
}

}  // namespace

// The bounds beside the fronts. REFERENCES: impulsive optimum 439.27 m/s (Hohmann 6928.14 ->
// 7046.14 km with the 3.3 deg plane change split optimally; Vallado, 4th ed., sec. 6.4.3;
// hohmann_plane_change_optimal, as tests/studies/test_guided_leg.cpp) and Edelbaum 686.08 m/s
// (edelbaum_dv; Edelbaum 1961), GGM05S mu. Tolerance 0.01 m/s (the references' last digit).
// Propellant by the rocket equation from the leg's start mass 23.98 kg (the scenario's dry 23.5 +
// propellant 0.48 kg) at Isp 220 s: m0 (1 - exp(-dv / (Isp g0))), to 1e-12 relative.
TEST(ParetoCommand, BoundsAreTheImpulsiveOptimumAndEdelbaum) {
  const ParetoResult& r = run1();
  std::printf("start %.3f kg; impulsive optimum %.3f m/s = %.4f kg; Edelbaum %.3f m/s = %.4f kg\n", r.start_mass_kg,
              r.impulsive_dv_m_s, r.impulsive_propellant_kg, r.edelbaum_dv_m_s, r.edelbaum_propellant_kg);
  EXPECT_NEAR(r.start_mass_kg, 23.98, 1e-12);
  EXPECT_NEAR(r.impulsive_dv_m_s, 439.27, 0.01);
  EXPECT_NEAR(r.edelbaum_dv_m_s, 686.08, 0.01);
  const double c = 220.0 * g0_m_s2;
  EXPECT_NEAR(r.impulsive_propellant_kg, 23.98 * (1.0 - std::exp(-r.impulsive_dv_m_s / c)), 1e-12 * 23.98);
  EXPECT_NEAR(r.edelbaum_propellant_kg, 23.98 * (1.0 - std::exp(-r.edelbaum_dv_m_s / c)), 1e-12 * 23.98);
}

// Each front: non-empty, mutually non-dominated (no point dominates another: exact comparisons),
// every point a converged leg with its parameters in the box, and no leg below the impulsive
// optimum's propellant (physics: a finite-thrust trajectory cannot beat the optimal impulsive
// transfer between the same orbits). The bound is the circles' 439.27 m/s (Vallado sec. 6.4.3);
// from the mission's slightly eccentric start the optimal two-impulse transfer found by Ipopt is
// 439.43 m/s, above it (tests/optim/test_impulsive_optimum.cpp, whose proven triangle-inequality
// bound is 424.81 m/s). Hypervolume: by the staircase sum, 1e-12 relative.
TEST(ParetoCommand, FrontsAreNonDominatedConvergedAndAboveTheImpulsiveBound) {
  const ParetoResult& r = run1();
  // The physics bound, computed here independently of the command.
  const double di = (98.3 - 95.0) * rad_per_deg;
  const double dv_imp = hohmann_plane_change_optimal(ggm05s.mu_km3_s2, 6928.14, 7046.14, di).total_km_s() * 1e3;
  const double kg_imp = 23.98 * (1.0 - std::exp(-dv_imp / (220.0 * g0_m_s2)));
  ASSERT_EQ(r.laws.size(), 2u);
  for (const LawFront& lf : r.laws) {
    ASSERT_FALSE(lf.front.empty()) << lf.law;
    double least = 1e300;
    optim::PointSet pts;
    for (const ParetoLeg& l : lf.front) {
      EXPECT_TRUE(l.converged()) << lf.law << ": " << l.outcome;
      EXPECT_GE(l.propellant_kg, kg_imp) << lf.law;
      EXPECT_GE(l.dv_m_s, dv_imp) << lf.law;
      EXPECT_GT(l.tof_days, 0.0);
      EXPECT_GE(l.eta_min, lf.eta_bounds[0]);
      EXPECT_LE(l.eta_min, lf.eta_bounds[1]);
      EXPECT_GE(l.w_e, 0.2);
      EXPECT_LE(l.w_e, 3.0);
      EXPECT_GE(l.w_i, 0.2);
      EXPECT_LE(l.w_i, 3.0);
      EXPECT_EQ(l.w_a, 1.0);
      EXPECT_EQ(l.thrust_n, 0.1);         // the scenario's rated thrust (no --thrust-n)
      EXPECT_EQ(l.tof_days, l.leg_days);  // no start delay
      least = std::min(least, l.propellant_kg);
      pts.push_back({l.tof_days, l.propellant_kg});
    }
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (std::size_t j = 0; j < pts.size(); ++j)
        if (i != j) {
          EXPECT_FALSE(optim::dominates(pts[i], pts[j])) << lf.law << ": point " << i << " dominates " << j;
        }
    for (std::size_t i = 1; i < lf.front.size(); ++i) EXPECT_LE(lf.front[i - 1].tof_days, lf.front[i].tof_days);
    // Hypervolume by hand: the front sorted by tof has propellant strictly falling, so the dominated
    // area is the staircase sum over its points of (next tof - tof) (ref_m - m), the last point's
    // step running to ref_t (points inside the reference box; all are here). Catches a front that
    // is not filtered or not sorted as claimed, and an error in hypervolume_2d. 1e-12 relative.
    double hv = 0.0;
    for (std::size_t i = 0; i < lf.front.size(); ++i) {
      const double t_next = i + 1 < lf.front.size() ? lf.front[i + 1].tof_days : r.hv_reference[0];
      if (i + 1 < lf.front.size()) {
        EXPECT_LT(lf.front[i + 1].propellant_kg, lf.front[i].propellant_kg) << lf.law << " " << i;
      }
      hv += (t_next - lf.front[i].tof_days) * (r.hv_reference[1] - lf.front[i].propellant_kg);
    }
    EXPECT_NEAR(lf.hypervolume, hv, 1e-12 * hv);
    EXPECT_GT(lf.hypervolume, 0.0);
    EXPECT_EQ(lf.evaluations, 8u * 3u);  // population x (generations + 1)
    std::printf(
        "%s: %zu legs, %zu converged, front %zu points, HV %.4f d kg, least propellant %.4f kg (impulsive "
        "bound %.4f kg)\n",
        lf.law.c_str(), lf.evaluations, lf.converged, lf.front.size(), lf.hypervolume, least, kg_imp);
    // Epsilon-constraint points: feasible (converged, tof <= eps) and above the impulsive bound.
    ASSERT_EQ(lf.eps.size(), 2u);
    for (const EpsConstraintPoint& e : lf.eps) {
      EXPECT_TRUE(e.best.converged());
      EXPECT_LE(e.best.tof_days, e.eps_days);
      EXPECT_LE(e.start.tof_days, e.eps_days);
      EXPECT_GE(e.best.propellant_kg, kg_imp);
      std::printf("  eps %.3f d: %.4f kg at %.3f d (start %.4f kg), COBYLA %s, %zu legs\n", e.eps_days,
                  e.best.propellant_kg, e.best.tof_days, e.start.propellant_kg, e.nlopt_status.c_str(), e.evaluations);
    }
  }
}

// The files: front_<law>.csv with one row per front point, eps_<law>.csv one per eps, summary.json
// with the front sizes, hypervolumes and file names of the result.
TEST(ParetoCommand, FilesExistAndAgreeWithTheResult) {
  const ParetoResult& r = run1();
  const fs::path dir = fs::path(r.summary_json).parent_path();
  for (const char* f : {"front_dag.csv", "front_qlaw.csv", "eps_dag.csv", "eps_qlaw.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const nlohmann::json j = nlohmann::json::parse(read(r.summary_json));
  ASSERT_EQ(j["laws"].size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const LawFront& lf = r.laws[k];
    EXPECT_EQ(j["laws"][k]["law"], lf.law);
    EXPECT_EQ(j["laws"][k]["front_size"], lf.front.size());
    EXPECT_EQ(j["laws"][k]["hypervolume_d_kg"].get<double>(), lf.hypervolume);
    EXPECT_EQ(j["laws"][k]["front_csv"], lf.front_csv);
    const std::string csv = read(lf.front_csv);
    const auto lines = static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n'));
    EXPECT_EQ(lines, lf.front.size() + 1) << lf.front_csv;  // header + rows
    const std::string eps = read(lf.eps_csv);
    EXPECT_EQ(static_cast<std::size_t>(std::count(eps.begin(), eps.end(), '\n')), lf.eps.size() + 1);
  }
  EXPECT_NEAR(j["bounds"]["impulsive_optimum_dv_m_s"].get<double>(), r.impulsive_dv_m_s, 0.0);
  std::printf("summary.json: %s fronts %zu and %zu points\n", r.summary_json.c_str(), r.laws[0].front.size(),
              r.laws[1].front.size());
}

// A seeded run is reproducible: the same seed in another folder, on one thread instead of all
// cores, writes byte-identical CSV files (legs stored by index; NSGA-II's draws are seeded).
TEST(ParetoCommand, SeededRunIsReproducible) {
  const fs::path dir1 = fs::path(run1().summary_json).parent_path();
  const std::string dir2 = own("run2");
  fs::remove_all(kOut / dir2);
  run_pareto(small(dir2, 1));
  for (const char* f : {"front_dag.csv", "front_qlaw.csv", "eps_dag.csv", "eps_qlaw.csv"}) {
    const std::string a = read(dir1 / f), b = read(kOut / dir2 / f);
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, b) << f;
    std::printf("%s: %zu bytes, identical: %s\n", f, a.size(), a == b ? "yes" : "no");
  }
}

// The Q-law aimed at the debris's moving node (the default under J2) ends in the debris's plane;
// the fixed node (the epoch's RAAN held) does not. Legs with the scenario's law settings (eta_min
// 0, unit weights), with and without a start delay of 1.5 d. The plane angle is measured against
// the debris flown here under the same j2 preset (plane_angle_to_debris_deg, mean planes), not the
// command's secular node model. Expected: the stop requires the mean i and the mean RAAN within
// i_tol = 0.01 deg of the moved node, i.e. a plane angle <= ~sqrt(0.01^2 + (0.01 sin 98.3)^2) =
// 0.014 deg, plus the secular model's error against the flown debris over ~2-4 d (the debris's
// mean node drifts at its first-order J2 rate to ~1e-3 relative: ~0.002 deg) and the osculating
// RAAN it starts from (within ~0.006 deg of the mean one): bound 0.03 deg. The fixed node leaves
// the debris's ~1.02 deg/day drift over the leg (results/pareto/README.md: 1.8 deg at 1.84 d):
// more than 1 deg. The command's own plane_error_deg agrees with the independent angle to 0.01 deg.
TEST(ParetoCommand, MovingNodeQlawEndsInTheDebrisPlane) {
  for (const char* delay : {"", "1.5"}) {
    ParetoOptions moving = j2_legs(), fixed = j2_legs();
    moving.start_delay_days = fixed.start_delay_days = delay;
    fixed.qlaw_node = "fixed";
    const ParetoLeg m = fly_pareto_legs(moving, "qlaw", {{0.0, 1.0, 1.0}}).front();
    const ParetoLeg f = fly_pareto_legs(fixed, "qlaw", {{0.0, 1.0, 1.0}}).front();
    ASSERT_TRUE(m.converged()) << m.outcome;
    ASSERT_TRUE(f.converged()) << f.outcome;
    const double am = plane_angle_to_debris_deg(m.final_state, m.t_end_s);
    const double af = plane_angle_to_debris_deg(f.final_state, f.t_end_s);
    std::printf(
        "delay '%s' d: moving node %.4f d (leg %.4f d), %.4f kg, plane angle %.5f deg (command %.5f); fixed "
        "node %.4f d, %.4f kg, plane angle %.4f deg (command %.4f)\n",
        delay, m.tof_days, m.leg_days, m.propellant_kg, am, m.plane_error_deg, f.tof_days, f.propellant_kg, af,
        f.plane_error_deg);
    EXPECT_LT(am, 0.03);
    EXPECT_GT(af, 1.0);
    EXPECT_NEAR(m.plane_error_deg, am, 0.01);
    EXPECT_NEAR(f.plane_error_deg, af, 0.01);
    EXPECT_NEAR(m.tof_days, m.start_delay_days + m.leg_days, 1e-12);
    EXPECT_EQ(m.start_delay_days, std::string(delay).empty() ? 0.0 : 1.5);
  }
}

// The thrust level as a decision variable (--thrust-n 0.05:0.1) changes the propellant as the
// rocket relations say. DAG legs with eta_min = 0 (never coasting: its efficiency threshold is 0)
// at F = 0.1 and 0.05 N under J2:
//   * mass flow at the scenario's Isp: mp = F t / (Isp g0) with t the leg's duration (always
//     thrusting), to 1e-6 relative (the integrator's stop location and tolerances);
//   * rocket equation: mp = m0 (1 - exp(-dv / (Isp g0))) (Thruster::propellant_for_dv_kg) with
//     dv from the leg, to 1e-9 relative;
//   * Edelbaum (1961): the low-thrust delta-v of the transfer does not depend on the thrust level
//     (to first order in the thrust-to-gravity ratio, here ~1e-6), so halving F keeps dv within
//     1 % and so the propellant, and doubles the time (ratio 2 within 2 %).
TEST(ParetoCommand, ThrustLevelSetsMassFlowAndTime) {
  ParetoOptions o = j2_legs();
  o.thrust_n = "0.05:0.1";
  const std::vector<ParetoVariable> vars = pareto_variables(o, "dag");
  ASSERT_EQ(vars.size(), 4u);
  EXPECT_EQ(vars[3].name, "thrust_n");
  EXPECT_EQ(vars[3].lo, 0.05);
  EXPECT_EQ(vars[3].hi, 0.1);
  const std::vector<ParetoLeg> legs = fly_pareto_legs(o, "dag", {{0.0, 1.0, 1.0, 0.1}, {0.0, 1.0, 1.0, 0.05}});
  const double c = 220.0 * g0_m_s2, m0 = 23.98;
  const Thruster th(0.1, 220.0);
  for (const ParetoLeg& l : legs) {
    ASSERT_TRUE(l.converged()) << l.outcome;
    const double mp_flow = l.thrust_n * l.leg_days * 86400.0 / c;
    std::printf("F %.3f N: %.4f d, %.5f kg (F t / c = %.5f kg), %.3f m/s\n", l.thrust_n, l.leg_days, l.propellant_kg,
                mp_flow, l.dv_m_s);
    EXPECT_NEAR(l.propellant_kg, mp_flow, 1e-6 * mp_flow);
    EXPECT_NEAR(l.propellant_kg, th.propellant_for_dv_kg(m0, l.dv_m_s), 1e-9 * l.propellant_kg);
  }
  EXPECT_EQ(legs[0].thrust_n, 0.1);
  EXPECT_EQ(legs[1].thrust_n, 0.05);
  EXPECT_NEAR(legs[1].dv_m_s / legs[0].dv_m_s, 1.0, 0.01);
  EXPECT_NEAR(legs[1].leg_days / legs[0].leg_days, 2.0, 0.04);
}

/// The scenario with [propagator] rtol = atol = tol and semi_major_axis = "osculating" (so that the
/// set-up flies no coast and the leg's start does not depend on the tolerance), written to kOut.
std::string scenario_with_tolerance(double tol) {
  std::string text = read(kScenario);
  auto set = [&](const std::string& key, const std::string& value) {
    const std::size_t at = text.find("\n" + key + " = ");
    ASSERT_NE(at, std::string::npos) << key;
    const std::size_t end = text.find('\n', at + 1);
    text.replace(at + 1, end - at - 1, key + " = " + value);
  };
  set("rtol", fmt_g(tol));
  set("atol", fmt_g(tol));
  set("semi_major_axis", "\"osculating\"");
  fs::create_directories(kOut);
  const fs::path p = kOut / ("debris_chase_tol_" + fmt_g(tol) + ".toml");
  std::ofstream(p) << text;
  return p.string();
}

// The scenario's [propagator] rtol, atol reach the guided transfer leg (before: every leg flew at
// a fixed 1e-10 whatever the scenario said). The same DAG leg (two-body, eta_min 0.3, unit
// weights, the same start: osculating planning, so no set-up coast) at rtol = atol = 1e-6, 1e-9
// and 1e-12 must differ (identical before), and the looser ones must agree with the tightest
// within the accumulated local error: for a non-expanding flow the global error is bounded to first
// order by the sum of the local errors (Hairer, Norsett & Wanner, Solving ODEs I, 2nd ed., II.3,
// Thm. 3.4), i.e. ~ steps x tol relative with ~1,300 steps on this leg (guided_leg.cpp): 2e-3 at
// 1e-6 and 2e-6 at 1e-9 for the propellant and the leg's duration.
TEST(ParetoCommand, ScenarioToleranceReachesTheLeg) {
  const std::vector<double> tols = {1e-6, 1e-9, 1e-12};
  std::vector<ParetoLeg> legs;
  for (double tol : tols) {
    ParetoOptions o = small("unused");
    o.file = scenario_with_tolerance(tol);
    const std::vector<ParetoLeg> l = fly_pareto_legs(o, "dag", {{0.3, 1.0, 1.0}});
    ASSERT_EQ(l.size(), 1u);
    ASSERT_TRUE(l[0].converged()) << l[0].outcome;
    std::printf("rtol = atol = %g: leg %.9f d, propellant %.9f kg, dv %.6f m/s\n", tol, l[0].leg_days,
                l[0].propellant_kg, l[0].dv_m_s);
    legs.push_back(l[0]);
  }
  const ParetoLeg& ref = legs.back();
  EXPECT_NE(legs[0].t_end_s, ref.t_end_s) << "the scenario's rtol, atol do not reach the leg";
  EXPECT_NE(legs[1].t_end_s, ref.t_end_s) << "the scenario's rtol, atol do not reach the leg";
  EXPECT_NE(legs[0].propellant_kg, ref.propellant_kg);
  const double bound[2] = {2e-3, 2e-6};
  for (int k = 0; k < 2; ++k) {
    const double dp = std::abs(legs[k].propellant_kg - ref.propellant_kg) / ref.propellant_kg;
    const double dt = std::abs(legs[k].leg_days - ref.leg_days) / ref.leg_days;
    std::printf("rtol %g against 1e-12: propellant %.3e, duration %.3e relative (bound %g)\n", tols[k], dp, dt,
                bound[k]);
    EXPECT_LT(dp, bound[k]);
    EXPECT_LT(dt, bound[k]);
  }
}

// A seeded run with the thrust level and the start delay as decision variables (--thrust-n
// 0.05:0.1, --start-delay-days 0:2, J2, the moving node) writes byte-identical CSV files on all
// cores and on one thread (legs stored by index, seeded NSGA-II), and its front legs lie in the
// five-dimensional box with tof = delay + leg.
TEST(ParetoCommand, SeededRunWithThrustAndDelayIsReproducibleOnAnyThreadCount) {
  std::vector<std::string> dirs;
  std::vector<ParetoResult> rs;
  for (int threads : {0, 1}) {
    const std::string dir = own("vars" + std::to_string(threads));
    fs::remove_all(kOut / dir);
    ParetoOptions o = small(dir, threads);
    o.forces = "j2";
    o.thrust_n = "0.05:0.1";
    o.start_delay_days = "0:2";
    o.eps_points = 1;
    o.eps_max_evaluations = 4;
    rs.push_back(run_pareto(o));
    dirs.push_back(dir);
  }
  for (const char* f : {"front_dag.csv", "front_qlaw.csv", "eps_dag.csv", "eps_qlaw.csv"}) {
    const std::string a = read(kOut / dirs[0] / f), b = read(kOut / dirs[1] / f);
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, b) << f;
    std::printf("%s: %zu bytes, identical: %s\n", f, a.size(), a == b ? "yes" : "no");
  }
  for (const LawFront& lf : rs[0].laws) {
    ASSERT_EQ(lf.variables.size(), 5u);
    ASSERT_FALSE(lf.front.empty()) << lf.law;
    EXPECT_EQ(lf.node, lf.law == "qlaw" ? "moving" : "free");
    for (const ParetoLeg& l : lf.front) {
      EXPECT_GE(l.thrust_n, 0.05);
      EXPECT_LE(l.thrust_n, 0.1);
      EXPECT_GE(l.start_delay_days, 0.0);
      EXPECT_LE(l.start_delay_days, 2.0);
      EXPECT_NEAR(l.tof_days, l.start_delay_days + l.leg_days, 1e-12);
    }
    std::printf("%s: front %zu points; fastest %.3f d (delay %.3f d, %.3f N), least %.4f kg\n", lf.law.c_str(),
                lf.front.size(), lf.front.front().tof_days, lf.front.front().start_delay_days,
                lf.front.front().thrust_n, lf.front.back().propellant_kg);
  }
}

TEST(ParetoCommand, BadInputIsAnInputError) {
  const std::string bad = own("bad");
  ParetoOptions o = small(bad);
  o.laws = {"bang-bang"};
  EXPECT_EQ(field_of([&] { run_pareto(o); }), "--laws");
  o.laws = {"dag", "dag"};
  EXPECT_EQ(field_of([&] { run_pareto(o); }), "--laws");
  o = small(bad);
  o.population = 5;
  EXPECT_EQ(field_of([&] { run_pareto(o); }), "--population");
  o = small(bad);
  o.eps_max_evaluations = 0;
  EXPECT_EQ(field_of([&] { run_pareto(o); }), "--eps-evaluations");
  o = small(bad);
  o.forces = "warp";
  EXPECT_EQ(field_of([&] { run_pareto(o); }), "forces");  // force_preset's field, where = "lotus pareto: --forces"
  // A scenario whose first phase is not the transfer.
  std::string text = read(kScenario);
  text = text.substr(0, text.find("[[phase]]")) +
         "[[phase]]\nname = \"decay\"\nkind = \"decay\"\nmethod = \"drag\"\n\n[output]\nsample_s = 60.0\n";
  const fs::path file = kOut / (bad + "_no_transfer.toml");
  fs::create_directories(kOut);
  std::ofstream(file) << text;
  o = small(bad);
  o.file = file.string();
  EXPECT_EQ(field_of([&] { run_pareto(o); }), "phase[0].kind");
  // The new options: the thrust level within the scenario's rated 0.1 N (0 < LO <= HI <= 0.1), the
  // start delay within [0, 30] d (the law's max_duration_s), the node moving | fixed. Each error
  // names the flag, and its message the value and the valid range.
  for (const char* t : {"0.05:0.2", "0:0.1", "-0.01:0.05", "0.1:0.05", "fast", "0.05:0.07:0.1", "0.05:", "nan"}) {
    o = small(bad);
    o.thrust_n = t;
    std::string what;
    try {
      run_pareto(o);
    } catch (const InputError& e) {
      what = e.what();
      EXPECT_EQ(e.field(), "--thrust-n") << t;
    }
    EXPECT_NE(what.find(t), std::string::npos) << what;
    EXPECT_NE(what.find("0.1"), std::string::npos) << what;  // the rated thrust, the range's top
  }
  for (const char* d : {"-1:2", "0:31", "2:1", "soon", "inf"}) {
    o = small(bad);
    o.start_delay_days = d;
    EXPECT_EQ(field_of([&] { run_pareto(o); }), "--start-delay-days") << d;
  }
  o = small(bad);
  o.qlaw_node = "drifting";
  EXPECT_EQ(field_of([&] { run_pareto(o); }), "--qlaw-node");
  o = j2_legs();
  EXPECT_EQ(field_of([&] { fly_pareto_legs(o, "qlaw", {{0.0, 1.0}}); }), "x");           // 3 variables
  EXPECT_EQ(field_of([&] { fly_pareto_legs(o, "qlaw", {{0.0, 5.0, 1.0}}); }), "x.w_e");  // outside its box
}

// Kluever's blended law in the fronts (--laws kluever; studies/legs/law_spec.hpp), on the small run
// (population 8, 2 generations, two-body). Its decision variables are w_e and w_i (the law has no
// coasting threshold). Physics checks on every front point: the impulsive bound as above, and,
// since the law always thrusts (core/guidance/kluever.hpp: coast_switch = 1) at a constant mass
// flow mdot = F / (Isp g0), the propellant is mdot times the leg's duration (dm/dt = -mdot
// integrated; 1e-9 relative: DOP853 is exact for a linear mass, round-off over ~1e3 steps), so
// the front is one point.
TEST(ParetoCommand, KlueverFrontOnASmallPopulation) {
  ParetoOptions o = small(own("kluever"));
  o.laws = {"kluever"};
  o.eps_points = 0;
  const ParetoResult r = run_pareto(o);
  ASSERT_EQ(r.laws.size(), 1u);
  const LawFront& lf = r.laws[0];
  EXPECT_EQ(lf.law, "kluever");
  EXPECT_EQ(lf.node, "free");
  ASSERT_EQ(lf.variables.size(), 2u);
  EXPECT_EQ(lf.variables[0].name, "w_e");
  EXPECT_EQ(lf.variables[1].name, "w_i");
  EXPECT_EQ(lf.evaluations, 8u * 3u);
  ASSERT_FALSE(lf.front.empty());
  const double di = (98.3 - 95.0) * rad_per_deg;
  const double dv_imp = hohmann_plane_change_optimal(ggm05s.mu_km3_s2, 6928.14, 7046.14, di).total_km_s() * 1e3;
  const double mdot = 0.1 / (220.0 * g0_m_s2);
  for (const ParetoLeg& l : lf.front) {
    EXPECT_TRUE(l.converged()) << l.outcome;
    EXPECT_GE(l.dv_m_s, dv_imp);
    EXPECT_EQ(l.eta_min, 0.0);
    const double expected_kg = mdot * l.leg_days * 86400.0;
    EXPECT_NEAR(l.propellant_kg, expected_kg, 1e-9 * expected_kg);
    std::printf("kluever: w_e %.3f w_i %.3f: %.4f d, %.5f kg (mdot t %.5f kg), %.2f m/s (impulsive %.2f)\n", l.w_e,
                l.w_i, l.leg_days, l.propellant_kg, expected_kg, l.dv_m_s, dv_imp);
  }
  std::printf("kluever front: %zu points of %zu converged legs, HV %.4f d kg\n", lf.front.size(), lf.converged,
              lf.hypervolume);
  // At one thrust level both objectives are the same increasing function of the leg's duration
  // (propellant = mdot t, above): the legs are ordered alike by both, so the front is the one
  // fastest leg (a thrust range, --thrust-n, makes it a trade again).
  EXPECT_EQ(lf.front.size(), 1u);
}
