#include "studies/gto_geo/gto_geo_front.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "core/batch/batch_runner.hpp"
#include "core/dynamics/guided_system.hpp"
#include "core/errors/input_error.hpp"
#include "core/guidance/dag.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/integrators/held_engine.hpp"
#include "optim/moo/pareto.hpp"
#include "studies/gto_geo/gto_geo_problem.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/progress/progress.hpp"

namespace lotus::studies {

namespace {

constexpr double kTimeLimitTU = 400.0;
// pyqlaw's published run of the same problem (BENCHMARKS.md): 107.82 TU, final mass 0.82246.
constexpr double kPyqlawTofTU = 107.82, kPyqlawMass = 0.82246;
const Keplerian<double>& kGto0 = gto_geo::kStart;

QLawConfig qlaw_config(std::span<const double> x) {
  return gto_geo::qlaw_config({x[0], x[1], x[1], x[2], x[2]}, x[4], x[3]);
}

DagParams dag_params(std::span<const double> x) {
  DagParams p = gto_geo::dag_params(x[0], x[1], x[2], x[3]);
  p.blend = DagBlend::efficiency_weighted;
  return p;
}

struct Transfer {
  std::vector<double> x;
  bool converged = false;
  double tof_tu = 0.0, propellant = 0.0;
  long segments = 0;
  std::size_t generation = 0;
  // the same law re-flown by the adaptive scheme (front points only)
  std::string adaptive_outcome;
  double adaptive_tof_tu = 0.0, adaptive_propellant = 0.0;
};

/// Re-flies the transfers ts with the adaptive scheme: Cartesian DOP853 at rtol = atol = 1e-10,
/// the law at every stage, coasting switches as events (GuidedSystem's 1e-3 band): what the
/// held-control scheme approximates (tests/core/test_held_engine.cpp).
template <class Law, class LawOf>
void verify_adaptive(std::vector<Transfer*>& ts, LawOf&& law_of, int threads) {
  if (ts.empty()) return;
  std::vector<Law> laws;
  laws.reserve(ts.size());
  for (const Transfer* t : ts) laws.push_back(law_of(std::span<const double>(t->x)));
  GuidedSystem<double, Law> proto = gto_geo::system<double, Law, Formulation::cartesian>(laws[0]);
  const auto y0 = proto.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
  ode::Settings st;
  st.rtol = st.atol = 1e-10;
  st.max_steps = 150'000;  // a converging Q-law transfer takes ~24,000; the DAG's stall ends here
  std::vector<batch::CaseResult<7>> out;
  batch::run<ode::Dop853>(ts.size(), proto,
                          [&](GuidedSystem<double, Law>& sys, int, std::size_t k) {
                            sys.law = laws[k];
                            return batch::CaseStart<7>{0.0, y0, kTimeLimitTU, 0.0};
                          },
                          st, out, {threads, 1});
  for (std::size_t k = 0; k < ts.size(); ++k) {
    ts[k]->adaptive_outcome = std::string(to_string(out[k].outcome));
    ts[k]->adaptive_tof_tu = out[k].tof_s;
    ts[k]->adaptive_propellant = out[k].propellant_kg;
  }
}

/// Whether `other` can fly on a SIMD lane of a pack whose law is `proto` (GuidedSystem::
/// set_law_lane: the same targets and switches on, other weights and thresholds).
template <class Law>
bool shares_pack(const Law& proto, const Law& other) {
  try {
    auto lp = proto.template lane_params<double>();
    proto.set_lane_params(lp, 0, other);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

/// Flies the decision vectors xs (k x dim, back to back); law_of(x) makes each case's law. Cases
/// whose laws can share a SIMD pack (shares_pack: e.g. all with coasting thresholds on) fly in one
/// batch-engine call on packs of lotus::dvec, each lane with its own law parameters
/// (set_law_lane); the groups fly one after another. A lane's flight is bit for bit that of the
/// same law flown alone (tests/core/test_held_engine.cpp), so the grouping changes no result.
template <class Law, class LawOf>
std::vector<Transfer> fly_all(std::span<const double> xs, std::size_t dim, LawOf&& law_of, const ode::Settings& st,
                              int threads) {
  const std::size_t n = xs.size() / dim;
  std::vector<Law> laws;
  laws.reserve(n);
  for (std::size_t k = 0; k < n; ++k) laws.push_back(law_of(xs.subspan(k * dim, dim)));
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t k = 0; k < n; ++k) {
    auto g =
        std::find_if(groups.begin(), groups.end(), [&](const auto& gr) { return shares_pack(laws[gr[0]], laws[k]); });
    if (g == groups.end())
      groups.push_back({k});
    else
      g->push_back(k);
  }
  std::vector<batch::CaseResult<7>> out(n);
  for (const auto& gr : groups) {
    const auto proto = gto_geo::system<dvec, Law, Formulation::mee>(laws[gr[0]]);
    const auto y0 = proto.initial_state(keplerian_to_cartesian(kGto0, 1.0), 1.0);
    std::vector<batch::CaseResult<7>> part;
    batch::run<ode::HeldLongitude<ode::Rk4>>(gr.size(), proto,
                                             [&](GuidedSystem<dvec, Law, Formulation::mee>& sys, int l, std::size_t k) {
                                               sys.set_law_lane(l, laws[gr[k]]);
                                               return batch::CaseStart<7>{0.0, y0, kTimeLimitTU, 0.0};
                                             },
                                             st, part, {threads, 0});
    for (std::size_t k = 0; k < gr.size(); ++k) out[gr[k]] = std::move(part[k]);
  }
  std::vector<Transfer> res(n);
  for (std::size_t k = 0; k < n; ++k) {
    res[k].x.assign(xs.begin() + static_cast<std::ptrdiff_t>(k * dim),
                    xs.begin() + static_cast<std::ptrdiff_t>((k + 1) * dim));
    res[k].converged = out[k].outcome == Outcome::converged;
    res[k].tof_tu = out[k].tof_s;
    res[k].propellant = out[k].propellant_kg;
    res[k].segments = out[k].steps;
  }
  return res;
}

struct LawFront {
  std::string law;
  std::vector<std::string> names;
  std::vector<double> lower, upper, reference_x;
  std::vector<Transfer> flown;
  std::vector<std::size_t> front;  ///< indices into flown, by time of flight
  Transfer reference;              ///< the reference settings' transfer
  double hypervolume = 0.0;
  double seconds = 0.0;
};

template <class Law, class LawOf>
LawFront run_law(const std::string& name, std::vector<std::string> names, const std::vector<double>& lower,
                 const std::vector<double>& upper, std::vector<double> reference_x, LawOf&& law_of,
                 const GtoGeoFrontOptions& opt, const ode::Settings& st, std::ostream& log, Progress& progress) {
  LawFront lf;
  lf.law = name;
  lf.names = std::move(names);
  lf.lower = lower;
  lf.upper = upper;
  lf.reference_x = reference_x;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t dim = lower.size();
  std::size_t generation = 0;
  optim::ProblemDefinition def;
  def.name = "gto-geo " + name;
  def.lower = lower;
  def.upper = upper;
  def.n_objectives = 2;
  def.n_inequalities = 1;
  auto to_fitness = [](const Transfer& t) {
    // a transfer that did not converge: objectives kept finite, the constraint violated
    return std::vector<double>{t.tof_tu, t.propellant, t.converged ? 0.0 : 1.0};
  };
  def.fitness = [&](std::span<const double> x) { return to_fitness(fly_all<Law>(x, dim, law_of, st, opt.threads)[0]); };
  def.batch_fitness = [&](std::span<const double> xs) {
    std::vector<Transfer> ts = fly_all<Law>(xs, dim, law_of, st, opt.threads);
    std::vector<double> f;
    f.reserve(ts.size() * 3);
    std::size_t conv = 0;
    for (auto& t : ts) {
      t.generation = generation;
      conv += t.converged;
      for (double v : to_fitness(t)) f.push_back(v);
      lf.flown.push_back(t);
    }
    if (!opt.quiet && !opt.json_progress)
      log << (progress.active() ? "\r\x1b[K" : "")  // over the progress line
          << fmt::format("{}: generation {}/{}: {} transfers, {} converged\n", name, generation, opt.generations,
                         ts.size(), conv);
    ++generation;
    progress.add(ts.size(), ts.size() - conv);
    return f;
  };
  const optim::Problem problem(def);
  progress.start("gto-geo " + name, opt.population * (opt.generations + 1));
  optim::Nsga2Options no;
  no.population = opt.population;
  no.generations = opt.generations;
  no.seed = opt.seed;
  no.initial = {reference_x};
  no.keep_history = false;
  optim::nsga2(problem, no);
  progress.finish();
  lf.reference = fly_all<Law>(reference_x, dim, law_of, st, opt.threads)[0];
  // the archive's front: every converged transfer flown
  optim::PointSet pts;
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < lf.flown.size(); ++k)
    if (lf.flown[k].converged) {
      pts.push_back({lf.flown[k].tof_tu, lf.flown[k].propellant});
      idx.push_back(k);
    }
  if (!pts.empty()) {
    for (std::size_t j : optim::non_dominated_filter(pts)) lf.front.push_back(idx[j]);
    std::sort(lf.front.begin(), lf.front.end(),
              [&](std::size_t a, std::size_t b) { return lf.flown[a].tof_tu < lf.flown[b].tof_tu; });
    optim::PointSet fp;
    for (std::size_t k : lf.front) fp.push_back({lf.flown[k].tof_tu, lf.flown[k].propellant});
    lf.hypervolume = optim::hypervolume_2d(fp, opt.hv_reference);
    std::vector<Transfer*> check;
    for (std::size_t k : lf.front) check.push_back(&lf.flown[k]);
    check.push_back(&lf.reference);
    if (opt.adaptive_check) verify_adaptive<Law>(check, law_of, opt.threads);
  }
  lf.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return lf;
}

}  // namespace

int run_gto_geo_front(const GtoGeoFrontOptions& opt, std::ostream& out, std::ostream& log) {
  const std::string where = "lotus gto-geo-front";
  if (opt.population < 4 || opt.population % 2 != 0)
    throw InputError(where, "--population", std::to_string(opt.population), "must be an even number >= 4");
  if (!(opt.step_deg > 0.0 && opt.step_deg <= 10.0))
    throw InputError(where, "--step-deg", fmt::format("{:g}", opt.step_deg), "must lie in (0, 10] deg");
  if (opt.threads < 0) throw InputError(where, "--threads", std::to_string(opt.threads), "must be >= 0 (0: all cores)");
  ode::Settings st;
  st.hold_step_rad = opt.step_deg * rad_per_deg;
  st.max_steps = 2'000'000;
  // Before any work: the folder writable, locked, and not holding an earlier run unless --overwrite
  // (studies/output/output_folder.hpp); the figure plot_gto_geo.py draws is this command's too.
  OutputFolder folder(opt.out_dir, folder_mode(opt.overwrite, false, where), "gto-geo-front",
                      {"front_qlaw.csv", "front_dag.csv", "summary.json", "gto_geo_fronts.png"});
  Manifest manifest("gto-geo-front");
  manifest.set_seed("nsga2", opt.seed);
  manifest.set_threads(opt.threads);

  const auto t0 = std::chrono::steady_clock::now();
  // the progress display (studies/progress/progress.hpp): a terminal line, or --json-progress lines
  Progress progress(log, progress_mode(opt.quiet, opt.json_progress));
  std::vector<LawFront> fronts;
  fronts.push_back(run_law<QLaw>(
      "qlaw", {"w_a", "w_e", "w_i", "eta_rel", "eta_abs"}, {0.5, 0.2, 0.2, 0.0, 0.0}, {6.0, 3.0, 3.0, 0.9, 0.9},
      {3.0, 1.0, 1.0, 0.3, 0.2}, [](std::span<const double> x) { return QLaw(qlaw_config(x)); }, opt, st, log,
      progress));
  fronts.push_back(run_law<Dag>(
      "dag", {"w_a", "w_e", "w_i", "eta_min"}, {0.2, 0.2, 0.2, 0.0}, {3.0, 3.0, 3.0, 0.9}, {1.0, 1.0, 1.0, 0.0},
      [](std::span<const double> x) { return Dag(dag_params(x)); }, opt, st, log, progress));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json laws = nlohmann::json::array();
  for (const LawFront& lf : fronts) {
    const std::string csv = opt.out_dir + "/front_" + lf.law + ".csv";
    {
      std::ostringstream f;
      f << "tof_TU,propellant,final_mass,segments,generation,adaptive_outcome,adaptive_tof_TU,adaptive_final_mass";
      for (const auto& n : lf.names) f << "," << n;
      f << "\n";
      for (std::size_t k : lf.front) {
        const Transfer& t = lf.flown[k];
        f << fmt::format("{:.6f},{:.7f},{:.7f},{},{},{},{:.6f},{:.7f}", t.tof_tu, t.propellant, 1.0 - t.propellant,
                         t.segments, t.generation, t.adaptive_outcome, t.adaptive_tof_tu, 1.0 - t.adaptive_propellant);
        for (double v : t.x) f << fmt::format(",{:.6g}", v);
        f << "\n";
      }
      folder.write("front_" + lf.law + ".csv", f.str());  // atomic, checked (OutputError)
    }
    std::size_t conv = 0;
    for (const auto& t : lf.flown) conv += t.converged;
    nlohmann::json j = {{"law", lf.law},
                        {"variables", lf.names},
                        {"lower", lf.lower},
                        {"upper", lf.upper},
                        {"transfers_flown", lf.flown.size()},
                        {"converged", conv},
                        {"front_points", lf.front.size()},
                        {"hypervolume_TU_m0", lf.hypervolume},
                        {"front_csv", csv},
                        {"seconds", lf.seconds},
                        {"reference_settings",
                         {{"x", lf.reference_x},
                          {"converged", lf.reference.converged},
                          {"tof_TU", lf.reference.tof_tu},
                          {"final_mass", 1.0 - lf.reference.propellant},
                          {"adaptive_outcome", lf.reference.adaptive_outcome},
                          {"adaptive_tof_TU", lf.reference.adaptive_tof_tu},
                          {"adaptive_final_mass", 1.0 - lf.reference.adaptive_propellant}}}};
    // the held scheme against the adaptive one over the front
    std::size_t adaptive_converged = 0;
    double max_dm = 0.0, sum_dt = 0.0, max_dt = 0.0;
    for (std::size_t k : lf.front) {
      const Transfer& t = lf.flown[k];
      if (t.adaptive_outcome != "converged") continue;
      ++adaptive_converged;
      max_dm = std::max(max_dm, std::abs(t.propellant - t.adaptive_propellant));
      sum_dt += t.tof_tu - t.adaptive_tof_tu;
      max_dt = std::max(max_dt, std::abs(t.tof_tu - t.adaptive_tof_tu));
    }
    j["adaptive_check"] = {
        {"front_points_converged", adaptive_converged},
        {"max_abs_final_mass_difference", max_dm},
        {"mean_tof_difference_TU", adaptive_converged > 0 ? sum_dt / double(adaptive_converged) : 0.0},
        {"max_abs_tof_difference_TU", max_dt}};
    if (!lf.front.empty()) {
      const Transfer& a = lf.flown[lf.front.front()];
      const Transfer& b = lf.flown[lf.front.back()];
      j["fastest"] = {{"tof_TU", a.tof_tu}, {"final_mass", 1.0 - a.propellant}, {"x", a.x}};
      j["cheapest"] = {{"tof_TU", b.tof_tu}, {"final_mass", 1.0 - b.propellant}, {"x", b.x}};
    }
    laws.push_back(j);
  }
  const nlohmann::json summary = {{"command", "gto-geo-front"},
                                  {"problem", "gto-geo-qlaw (BENCHMARKS.md), canonical units"},
                                  {"scheme",
                                   {{"name", "held control, RK4 in true longitude"},
                                    {"step_deg", opt.step_deg},
                                    {"direction_held", true},
                                    {"switches_located", true}}},
                                  {"population", opt.population},
                                  {"generations", opt.generations},
                                  {"seed", opt.seed},
                                  {"time_limit_TU", kTimeLimitTU},
                                  {"hv_reference", opt.hv_reference},
                                  {"pyqlaw_reference", {{"tof_TU", kPyqlawTofTU}, {"final_mass", kPyqlawMass}}},
                                  {"laws", laws},
                                  {"seconds", seconds}};
  folder.write("summary.json", summary.dump(2) + "\n");
  manifest.details() = {{"population", opt.population},
                        {"generations", opt.generations},
                        {"step_deg", opt.step_deg},
                        {"adaptive_check", opt.adaptive_check}};
  manifest.write(folder);  // last
  if (opt.json) {
    out << summary.dump(2) << "\n";
  } else {
    for (const LawFront& lf : fronts) {
      out << fmt::format(
          "{:5s}: front {} points of {} transfers flown, hypervolume {:.4f} TU m0 vs ({:g} TU, {:g}); "
          "reference settings {} in {:.2f} TU, final mass {:.5f}; {:.1f} s\n",
          lf.law, lf.front.size(), lf.flown.size(), lf.hypervolume, opt.hv_reference[0], opt.hv_reference[1],
          lf.reference.converged ? "converged" : "NOT converged", lf.reference.tof_tu, 1.0 - lf.reference.propellant,
          lf.seconds);
    }
    out << fmt::format("files: {}/front_qlaw.csv, front_dag.csv, summary.json ({:.1f} s in all)\n", opt.out_dir,
                       seconds);
  }
  for (const LawFront& lf : fronts)
    if (lf.front.empty()) return 1;
  return 0;
}

}  // namespace lotus::studies
