// lotus.run_scenario, run_sweep, run_pareto, run_gto_geo_front, run_batch_file: the commands of the
// `lotus` command line, called as functions. Each runs the command's own function with its JSON
// summary on (the same summary.json the command writes) and returns that summary as Python
// objects, with the command's exit code added as "exit_code" (0: every case converged or the
// mission is feasible, 1: some case failed or the mission is infeasible). Progress lines go to the
// progress callback.
#include <pybind11/stl.h>

#include <limits>
#include <optional>
#include <sstream>

#include "common.hpp"
#include "studies/batch/batch_command.hpp"
#include "studies/gto_geo/gto_geo_front.hpp"
#include "studies/oem/oem.hpp"
#include "studies/pareto/pareto_command.hpp"
#include "studies/report/plot_step.hpp"
#include "studies/run/run_command.hpp"
#include "studies/sweep/sweep_command.hpp"

namespace lotus::python {

namespace {

struct Ran {
  int code = 0;
  std::string json;
};

/// Runs command(out, progress) with the GIL released; returns json.loads(out) with "exit_code".
py::object summary_of(const py::object& progress, const std::function<int(std::ostream&, std::ostream&)>& command) {
  const Ran r = run_released<Ran>(progress, [&](std::ostream& log) {
    std::ostringstream out;
    Ran x;
    x.code = command(out, log);
    x.json = out.str();
    return x;
  });
  py::object s = py::module_::import("json").attr("loads")(r.json);
  s["exit_code"] = r.code;
  return s;
}

}  // namespace

void bind_commands(py::module_& m) {
  m.def(
      "run_scenario",
      [](const std::string& file, const std::string& out_dir, const std::optional<std::string>& forces, bool compare,
         bool plots, bool overwrite, const py::object& progress) {
        studies::RunCommandOptions o;
        o.overwrite = overwrite;
        o.file = file;
        o.out_dir = out_dir;
        o.forces = forces;
        o.alternatives = compare;
        o.plots = plots;
        o.json = true;
        o.quiet = progress.is_none();
        return summary_of(progress,
                          [&](std::ostream& out, std::ostream& log) { return studies::run_command(o, out, log); });
      },
      py::arg("file"), py::arg("out_dir"), py::arg("forces") = py::none(), py::arg("compare") = true,
      py::arg("plots") = false, py::arg("overwrite") = false, py::arg("progress") = py::none());
  m.def(
      "run_sweep",
      [](const std::string& file, const std::string& out_dir, std::optional<int> threads, bool overwrite,
         const py::object& progress) {
        studies::SweepOptions o;
        o.overwrite = overwrite;
        o.file = file;
        o.out_dir = out_dir;
        o.threads = threads;
        o.json = true;
        o.progress = !progress.is_none();
        return summary_of(progress,
                          [&](std::ostream& out, std::ostream& log) { return studies::sweep_command(o, out, log); });
      },
      py::arg("file"), py::arg("out_dir"), py::arg("threads") = py::none(), py::arg("overwrite") = false,
      py::arg("progress") = py::none());
  m.def(
      "run_pareto",
      [](const std::string& file, const std::string& out_dir, const std::optional<std::string>& forces,
         const std::vector<std::string>& laws, std::size_t population, std::size_t generations, std::uint64_t seed,
         int eps_points, int eps_evaluations, const std::optional<std::array<double, 2>>& hv_reference,
         const std::string& qlaw_node, const std::string& thrust_n, const std::string& start_delay_days, int threads,
         bool plots, bool overwrite, const py::object& progress) {
        studies::ParetoOptions o;
        o.overwrite = overwrite;
        o.file = file;
        o.out_dir = out_dir;
        o.forces = forces;
        o.laws = laws;
        o.population = population;
        o.generations = generations;
        o.seed = seed;
        o.eps_points = eps_points;
        o.eps_max_evaluations = eps_evaluations;
        if (hv_reference) o.hv_reference = *hv_reference;
        o.qlaw_node = qlaw_node;
        o.thrust_n = thrust_n;
        o.start_delay_days = start_delay_days;
        o.threads = threads;
        o.json = true;
        o.quiet = progress.is_none();
        return summary_of(progress, [&](std::ostream& out, std::ostream& log) {
          const int code = studies::pareto_command(o, out, log);
          if (plots) studies::plot_step("lotus.run_pareto", "pareto/plot_pareto.py", o.out_dir, log);
          return code;
        });
      },
      py::arg("file"), py::arg("out_dir"), py::arg("forces") = py::none(),
      py::arg("laws") = studies::ParetoOptions{}.laws, py::arg("population") = studies::ParetoOptions{}.population,
      py::arg("generations") = studies::ParetoOptions{}.generations, py::arg("seed") = studies::ParetoOptions{}.seed,
      py::arg("eps_points") = studies::ParetoOptions{}.eps_points,
      py::arg("eps_evaluations") = studies::ParetoOptions{}.eps_max_evaluations, py::arg("hv_reference") = py::none(),
      py::arg("qlaw_node") = studies::ParetoOptions{}.qlaw_node, py::arg("thrust_n") = "",
      py::arg("start_delay_days") = "", py::arg("threads") = 0, py::arg("plots") = false, py::arg("overwrite") = false,
      py::arg("progress") = py::none());
  m.def(
      "run_gto_geo_front",
      [](const std::string& out_dir, std::size_t population, std::size_t generations, std::uint64_t seed,
         double step_deg, bool adaptive_check, int threads, bool plots, bool overwrite, const py::object& progress) {
        studies::GtoGeoFrontOptions o;
        o.overwrite = overwrite;
        o.out_dir = out_dir;
        o.population = population;
        o.generations = generations;
        o.seed = seed;
        o.step_deg = step_deg;
        o.adaptive_check = adaptive_check;
        o.threads = threads;
        o.json = true;
        o.quiet = progress.is_none();
        return summary_of(progress, [&](std::ostream& out, std::ostream& log) {
          const int code = studies::run_gto_geo_front(o, out, log);
          if (plots) studies::plot_step("lotus.run_gto_geo_front", "gto_geo/plot_gto_geo.py", o.out_dir, log);
          return code;
        });
      },
      py::arg("out_dir"), py::arg("population") = studies::GtoGeoFrontOptions{}.population,
      py::arg("generations") = studies::GtoGeoFrontOptions{}.generations,
      py::arg("seed") = studies::GtoGeoFrontOptions{}.seed,
      py::arg("step_deg") = studies::GtoGeoFrontOptions{}.step_deg, py::arg("adaptive_check") = true,
      py::arg("threads") = 0, py::arg("plots") = false, py::arg("overwrite") = false, py::arg("progress") = py::none());
  m.def(
      "run_batch_file",
      [](const std::string& file, const std::string& out_dir, int threads, bool overwrite, const py::object& progress) {
        studies::BatchCommandOptions o;
        o.overwrite = overwrite;
        o.file = file;
        o.out_dir = out_dir;
        o.threads = threads;
        o.json = true;
        return summary_of(progress,
                          [&](std::ostream& out, std::ostream& log) { return studies::batch_command(o, out, log); });
      },
      py::arg("file"), py::arg("out_dir"), py::arg("threads") = 0, py::arg("overwrite") = false,
      py::arg("progress") = py::none());
  m.def("plot_python", &studies::plot_python);
  // lotus.read_oem(path): a CCSDS OEM 2.0 or 3.0 (KVN) read by lotus's strict reader
  // (studies/oem/oem.hpp; a malformed file is a ValueError naming FILE:LINE and the keyword).
  m.def(
      "read_oem",
      [](const std::string& path) {
        const studies::OemMessage msg = studies::read_oem_file(path);
        const auto xyz = [](const std::vector<studies::OemState>& st, int which) {
          py::array_t<double> a({static_cast<py::ssize_t>(st.size()), py::ssize_t{3}});
          auto w = a.mutable_unchecked<2>();
          for (std::size_t k = 0; k < st.size(); ++k) {
            const double nan = std::numeric_limits<double>::quiet_NaN();
            const Vec3<double> v = which == 0   ? st[k].r_km
                                   : which == 1 ? st[k].v_km_s
                                                : st[k].a_km_s2.value_or(Vec3<double>{nan, nan, nan});
            const auto i = static_cast<py::ssize_t>(k);
            w(i, 0) = v.x, w(i, 1) = v.y, w(i, 2) = v.z;
          }
          return a;
        };
        py::list segments;
        for (const studies::OemSegment& g : msg.segments) {
          const studies::OemMetadata& md = g.meta;
          py::dict d;
          d["comments"] = md.comments;
          d["object_name"] = md.object_name;
          d["object_id"] = md.object_id;
          d["center_name"] = md.center_name;
          d["ref_frame"] = md.ref_frame;
          d["time_system"] = md.time_system;
          d["start_tt_s"] = md.start_tt_s;
          d["stop_tt_s"] = md.stop_tt_s;
          d["interpolation"] = md.interpolation;
          d["interpolation_degree"] =
              md.interpolation_degree ? py::object(py::int_(*md.interpolation_degree)) : py::none();
          d["data_comments"] = g.data_comments;
          std::vector<double> t;
          std::vector<std::string> utc;
          bool acc = false;
          for (const studies::OemState& st : g.states) {
            t.push_back(st.tt_s);
            utc.push_back(studies::oem_epoch_text(st.tt_s, "UTC", 6));
            acc = acc || st.a_km_s2.has_value();
          }
          d["t_tt_s"] = py::array_t<double>(static_cast<py::ssize_t>(t.size()), t.data());
          d["epoch_utc"] = utc;
          d["r_km"] = xyz(g.states, 0);
          d["v_km_s"] = xyz(g.states, 1);
          d["a_km_s2"] = acc ? py::object(xyz(g.states, 2)) : py::none();
          py::list cov;
          for (const studies::OemCovariance& c : g.covariances)
            cov.append(py::dict(py::arg("t_tt_s") = c.tt_s, py::arg("cov_ref_frame") = c.cov_ref_frame,
                                py::arg("lower") = std::vector<double>(c.lower.begin(), c.lower.end()),
                                py::arg("comments") = c.comments));
          d["covariances"] = cov;
          segments.append(d);
        }
        return py::dict(py::arg("version") = msg.header.version, py::arg("comments") = msg.header.comments,
                        py::arg("creation_date") = msg.header.creation_date,
                        py::arg("originator") = msg.header.originator, py::arg("message_id") = msg.header.message_id,
                        py::arg("segments") = segments);
      },
      py::arg("path"));
}

}  // namespace lotus::python
