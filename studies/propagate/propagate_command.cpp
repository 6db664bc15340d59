#include "studies/propagate/propagate_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/constants/constants.hpp"
#include "core/elements/elements.hpp"
#include "core/errors/input_error.hpp"
#include "core/propagation/propagate.hpp"
#include "core/time/time.hpp"
#include "core/version/version.hpp"
#include "studies/forces/presets.hpp"
#include "studies/oem/oem.hpp"
#include "studies/scenario/toml_reader.hpp"
#include "studies/start/start_reader.hpp"

namespace lotus::studies {

namespace {
constexpr const char* kWhere = "lotus propagate";

ForceModel force_model(const PropagateOptions& opt, double epoch_tt_s) {
  ForceModel fm;
  if (opt.forces == "medium" || opt.forces == "hpop") {
    fm = force_preset(opt.forces, epoch_tt_s, {opt.cd, opt.area_m2, opt.cr, opt.area_m2},
                      std::string(kWhere) + " --forces");
    if (opt.drag != "none" || opt.sun || opt.moon || opt.srp)
      throw InputError(kWhere, "--forces", opt.forces,
                       "is a complete preset: drop --drag, --sun, --moon and --srp with it");
    return fm;
  }
  if (opt.gravity == "egm96") {
    fm.gravity.model = egm96;
  } else if (opt.gravity == "ggm05s") {
    fm.gravity.model = ggm05s;
  } else {
    throw InputError(kWhere, "--gravity", opt.gravity, "must be egm96 or ggm05s");
  }
  if (opt.forces == "two-body") {
    fm.gravity.n_max = 0;
  } else if (opt.forces == "j2") {
    fm.gravity.n_max = 2;
  } else if (opt.forces == "zonal") {
    fm.gravity.n_max = 6;
  } else {
    throw InputError(kWhere, "--forces", opt.forces, "must be two-body, j2, zonal (J2..J6), medium or hpop");
  }
  if (opt.drag == "exponential") {
    fm.atmosphere = AtmosphereModel::exponential;
  } else if (opt.drag == "harris-priester") {
    fm.atmosphere = AtmosphereModel::harris_priester;
  } else if (opt.drag != "none") {
    throw InputError(kWhere, "--drag", opt.drag, "must be none, exponential or harris-priester");
  }
  fm.drag_cd = opt.cd;
  fm.drag_area_m2 = opt.area_m2;
  fm.srp_cr = opt.cr;
  fm.srp_area_m2 = opt.area_m2;
  fm.sun_gravity = opt.sun;
  fm.moon_gravity = opt.moon;
  fm.srp = opt.srp;
  fm.validate(kWhere);
  return fm;
}
}  // namespace

namespace {
/// --oem: the start and every accepted step as one segment of a CCSDS OEM 3.0 (studies/oem/),
/// written atomically; returns the number of data lines. The states are the integrator's own
/// (no interpolation); a backward run is written in increasing time.
std::size_t write_steps_oem(const PropagateOptions& opt, double epoch_tt_s,
                            std::vector<std::pair<double, std::array<double, 7>>> steps) {
  if (steps.size() > 1 && steps.front().first > steps.back().first) std::reverse(steps.begin(), steps.end());
  OemMessage m;
  m.header.creation_date = oem_creation_date();
  m.header.originator = "lotus";
  m.header.comments = {
      fmt::format("lotus {} propagate: {}, forces {} (gravity {}), drag {}{}{}{}, rtol {:g}, atol {:g}", version(),
                  opt.integrator, opt.forces, opt.gravity, opt.drag, opt.sun ? ", Sun" : "", opt.moon ? ", Moon" : "",
                  opt.srp ? ", SRP" : "", opt.rtol, opt.atol),
      "one data line per accepted integrator step (the integrator's states, not interpolated)"};
  OemSegment seg;
  seg.meta.object_name = "lotus propagate";
  seg.meta.object_id = "lotus-propagate";
  for (const auto& [t, y] : steps) seg.states.push_back({epoch_tt_s + t, {y[0], y[1], y[2]}, {y[3], y[4], y[5]}, {}});
  drop_repeated_epochs(seg);  // a last step shorter than the printed microsecond
  seg.meta.start_tt_s = seg.states.front().tt_s;
  seg.meta.stop_tt_s = seg.states.back().tt_s;
  if (seg.states.size() > 1) {
    seg.meta.interpolation = "HERMITE";
    seg.meta.interpolation_degree = static_cast<int>(std::min<std::size_t>(7, seg.states.size() - 1));
  }
  m.segments.push_back(std::move(seg));
  write_oem_file(opt.oem_file, m);
  return m.segments[0].states.size();
}
}  // namespace

ForceModel propagate_force_model(const PropagateOptions& opt, double epoch_tt_s) {
  return force_model(opt, epoch_tt_s);
}

void run_propagate(const PropagateOptions& opt, std::ostream& out) {
  const double epoch_tt_s = iso8601_to_tt_s(opt.epoch_utc);
  const ForceModel fm = force_model(opt, epoch_tt_s);
  const Method method = parse_method(opt.integrator, kWhere);
  require_positive(kWhere, "--mass-kg", opt.mass_kg);
  require_finite(kWhere, "--duration-s", opt.duration_s);
  ode::Settings s;
  s.rtol = opt.rtol;
  s.atol = opt.atol;
  s.h_fixed = opt.step_s;
  s.validate(kWhere);

  std::array<double, 7> y0{};
  if (opt.start_file) {
    // The one start reader (the keys of a scenario's orbit table), in a file of its own:
    //   [start]
    //   tle_line1 = "..."   (or a_km, e, i_deg, ... or r_km, v_km_s, frame)
    const std::string& file = *opt.start_file;
    const toml::table doc = toml_reader::parse_document(toml_reader::read_text_file(file), file);
    toml_reader::Table top(file, &doc, "");
    top.takes({"start"}, "the top level of a --start file").check_keys();
    toml_reader::Table t = top.table("start", true);
    t.takes(start_keys(), "[start]").check_keys();
    const double mu = fm.gravity.model.mu_km3_s2;
    const OrbitSpec o = read_start(t, StartBody{.re_km = fm.gravity.model.re_km,
                                                .re_words = "the Earth's radius of the gravity model",
                                                .max_a_km = std::numeric_limits<double>::infinity(),
                                                .mu_km3_s2 = mu,
                                                .max_a_words = ""});
    const CartesianState<double> c = start_state(o, file, "start", epoch_tt_s, mu);
    y0 = {c.r_km.x, c.r_km.y, c.r_km.z, c.v_km_s.x, c.v_km_s.y, c.v_km_s.z, opt.mass_kg};
  } else if (opt.elements) {
    const auto& el = *opt.elements;
    Keplerian<double> k{
        el[0], el[1], el[2] * rad_per_deg, el[3] * rad_per_deg, el[4] * rad_per_deg, el[5] * rad_per_deg};
    CartesianState<double> c;
    try {
      c = keplerian_to_cartesian_checked(k, fm.gravity.model.mu_km3_s2);
    } catch (const InputError& e) {
      throw InputError(std::string(kWhere) + " --elements", e.field(), e.value(), e.valid());
    }
    y0 = {c.r_km.x, c.r_km.y, c.r_km.z, c.v_km_s.x, c.v_km_s.y, c.v_km_s.z, opt.mass_kg};
  } else {
    for (int q = 0; q < 6; ++q) y0[q] = opt.state[q];
    y0[6] = opt.mass_kg;
  }
  if (std::sqrt(y0[0] * y0[0] + y0[1] * y0[1] + y0[2] * y0[2]) < fm.gravity.model.re_km)
    throw InputError(kWhere, "--state",
                     fmt::format("|r| = {:.3f} km", std::sqrt(y0[0] * y0[0] + y0[1] * y0[1] + y0[2] * y0[2])),
                     "the start must lie outside the Earth (|r| > Re)");

  OrbitSystem<double> sys;
  sys.forces = fm;
  sys.altitude_floor_km = 0.0;
  sys.epoch_tt_s = epoch_tt_s;
  std::vector<std::pair<double, std::array<double, 7>>> steps;  // for --oem: the start and every accepted step
  StepObserver on_step;
  if (!opt.oem_file.empty()) on_step = [&](double t, const std::array<double, 7>& y) { steps.emplace_back(t, y); };
  const auto t_start = std::chrono::steady_clock::now();
  const PropagationResult r = propagate(sys, y0, 0.0, opt.duration_s, method, s, on_step);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const std::size_t oem_lines = opt.oem_file.empty() ? 0 : write_steps_oem(opt, epoch_tt_s, steps);

  if (opt.json) {
    nlohmann::json j;
    j["integrator"] = std::string(to_string(method));
    j["forces"] = opt.forces;
    j["gravity"] = opt.gravity;
    j["epoch_utc"] = opt.epoch_utc;
    j["drag"] = opt.drag;
    j["sun"] = opt.sun;
    j["moon"] = opt.moon;
    j["srp"] = opt.srp;
    j["rtol"] = opt.rtol;
    j["atol"] = opt.atol;
    j["t_s"] = r.t_s;
    j["outcome"] = std::string(to_string(r.outcome));
    j["r_km"] = {r.y[0], r.y[1], r.y[2]};
    j["v_km_s"] = {r.y[3], r.y[4], r.y[5]};
    j["mass_kg"] = r.y[6];
    j["steps"] = r.steps;
    j["rejected_steps"] = r.rejected;
    j["rhs_evaluations"] = r.fevals;
    j["wall_time_s"] = wall_s;
    // the data folder the full-field presets read (an installed lotus: P/share/lotus/data)
    if (opt.forces == "medium" || opt.forces == "hpop") j["data_dir"] = data_dir();
    if (!opt.oem_file.empty()) j["oem"] = {{"file", opt.oem_file}, {"lines", oem_lines}};
    out << j.dump(2) << "\n";
    return;
  }
  out << fmt::format("lotus propagate: {} with {} gravity ({}), drag {}{}{}{}, rtol {:g}, atol {:g}\n",
                     to_string(method), opt.forces, opt.gravity, opt.drag, opt.sun ? ", Sun" : "",
                     opt.moon ? ", Moon" : "", opt.srp ? ", SRP" : "", opt.rtol, opt.atol);
  out << fmt::format("  epoch      {} (UTC), span {:.3f} s\n", opt.epoch_utc, opt.duration_s);
  out << fmt::format("  outcome    {} at t = {:.3f} s\n", to_string(r.outcome), r.t_s);
  out << fmt::format("  r_km       {:18.9f} {:18.9f} {:18.9f}\n", r.y[0], r.y[1], r.y[2]);
  out << fmt::format("  v_km_s     {:18.12f} {:18.12f} {:18.12f}\n", r.y[3], r.y[4], r.y[5]);
  out << fmt::format("  mass_kg    {:.6f}\n", r.y[6]);
  out << fmt::format("  steps      {} accepted, {} rejected, {} right-hand-side evaluations\n", r.steps, r.rejected,
                     r.fevals);
  out << fmt::format("  time taken {:.3f} ms\n", wall_s * 1e3);
  if (!opt.oem_file.empty())
    out << fmt::format("  oem        {} (CCSDS OEM 3.0, GCRF, UTC: {} lines, one per integrator step)\n", opt.oem_file,
                       oem_lines);
}

}  // namespace lotus::studies
