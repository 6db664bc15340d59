// The `lotus` command line. Each subcommand is a thin layer over a function of lotus::studies;
// configuration errors print one line naming the field, the value and what is valid, and exit 2.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <string>

#include "core/errors/input_error.hpp"
#include "core/version/version.hpp"
#include "studies/batch/batch_command.hpp"
#include "studies/chase/chase_command.hpp"
#include "studies/deorbit/deorbit_command.hpp"
#include "studies/cli/cli_support.hpp"
#include "studies/fidelity/fidelity_command.hpp"
#include "studies/gto_geo/gto_geo_front.hpp"
#include "studies/optimal_control/ocp_command.hpp"
#include "studies/optimize/optimize_command.hpp"
#include "studies/output/manifest.hpp"
#include "studies/pareto/pareto_cli.hpp"
#include "studies/pareto/pareto_command.hpp"
#include "studies/report/plot_step.hpp"
#include "studies/report_html/report_html.hpp"
#include "studies/propagate/propagate_command.hpp"
#include "studies/run/run_command.hpp"
#include "studies/store/merge_command.hpp"
#include "studies/store/slurm.hpp"
#include "studies/sweep/sweep_command.hpp"
#ifdef LOTUS_WITH_MPI
#include "studies/store/mpi_distributor.hpp"
#endif

int main(int argc, char** argv) {
  CLI::App app{"lotus: low-thrust trajectory optimisation and trade studies"};
  app.set_version_flag("--version", std::string(lotus::version()));
  app.require_subcommand(1);
  // Every command that writes a folder refuses one that holds anything (studies/output/README.md).
  // The progress display (studies/progress/progress.hpp): a terminal line, or JSON lines for programs.
  const char* const kJsonProgressHelp =
      "Progress as one JSON object per line on stderr (done, total, failed, rate_per_s, eta_s, phase; at most 4 a "
      "second and the last), whether or not stderr is a terminal";
  const char* const kOverwriteHelp =
      "Replace the previous run's files in the output folder (those its manifest lists); "
      "without it an existing non-empty folder is refused";

  lotus::studies::PropagateOptions prop;
  std::vector<double> state, elements;
  std::string start_file;
  auto* p = app.add_subcommand("propagate", "Propagate one trajectory and print the final state, steps and time taken");
  p->add_option("--state", state,
                "Cartesian start x,y,z [km], vx,vy,vz [km/s] (default: the one-day LEO validation case)")
      ->expected(6)
      ->delimiter(',');
  p->add_option("--elements", elements, "Classical elements a_km,e,i_deg,raan_deg,argp_deg,ta_deg (instead of --state)")
      ->expected(6)
      ->delimiter(',')
      ->excludes("--state");
  p->add_option("--start", start_file,
                "A TOML file whose [start] table gives the start: elements, r_km + v_km_s (frame gcrf | teme) or "
                "tle_line1 + tle_line2 (SGP4 to --epoch); docs/file_formats.md (instead of --state, --elements)")
      ->excludes("--state")
      ->excludes("--elements");
  p->add_option("--mass-kg", prop.mass_kg, "Spacecraft mass [kg]")->capture_default_str();
  p->add_option("--duration-s", prop.duration_s, "Propagation span [s] (negative: backwards)")->capture_default_str();
  p->add_option("--forces", prop.forces,
                "two-body | j2 | zonal (J2..J6) | medium (GGM05S 8x8, exponential drag, Sun, Moon) | hpop (GGM05S "
                "70x70, NRLMSISE-00 with space weather, Sun, Moon, SRP)")
      ->capture_default_str();
  p->add_option("--gravity", prop.gravity, "egm96 | ggm05s (mu, Re and zonal coefficients)")->capture_default_str();
  p->add_option("--epoch", prop.epoch_utc, "Epoch of the start, UTC ISO 8601")->capture_default_str();
  p->add_option("--drag", prop.drag, "none | exponential (Vallado) | harris-priester")->capture_default_str();
  p->add_option("--cd", prop.cd, "Drag coefficient")->capture_default_str();
  p->add_option("--cr", prop.cr, "SRP coefficient (1 absorbing .. 2 mirror)")->capture_default_str();
  p->add_option("--area-m2", prop.area_m2, "Drag and SRP cross-section [m^2]")->capture_default_str();
  p->add_flag("--sun", prop.sun, "Sun as a third body");
  p->add_flag("--moon", prop.moon, "Moon as a third body");
  p->add_flag("--srp", prop.srp, "Solar radiation pressure with the conical shadow");
  p->add_option("--integrator", prop.integrator, "dop853 | dopri5 | rk4 | dprkn12 (velocity-free forces only)")
      ->capture_default_str();
  p->add_option("--rtol", prop.rtol, "Relative tolerance (adaptive integrators)")->capture_default_str();
  p->add_option("--atol", prop.atol, "Absolute tolerance [km, km/s, kg]")->capture_default_str();
  p->add_option("--step-s", prop.step_s, "Fixed step of rk4 [s]")->capture_default_str();
  p->add_flag("--json", prop.json, "Print one JSON object instead of text");
  p->add_option("--oem", prop.oem_file,
                "Also write the trajectory to this file as a CCSDS OEM 3.0 (GCRF, UTC; the start and every "
                "integrator step)");

  lotus::studies::FidelityOptions fid;
  auto* f =
      app.add_subcommand("fidelity", "Fly the mission's initial orbit with each force preset and compare with hpop");
  f->add_option("--duration-s", fid.duration_s, "Span [s]")->capture_default_str();
  f->add_option("--sample-s", fid.sample_s, "Sample interval of the time series [s]")->capture_default_str();
  f->add_option("--out", fid.out_dir, "Output folder")->capture_default_str();
  f->add_option("--mass-kg", fid.mass_kg, "Chaser mass [kg] (assumed; the paper gives none)")->capture_default_str();
  f->add_option("--scenario", fid.scenario,
                "Also fly this scenario's transfer phase with each preset and compare with hpop");
  f->add_flag("--overwrite", fid.overwrite, kOverwriteHelp);

  lotus::studies::RunCommandOptions run;
  std::string run_forces;
  bool no_compare = false;
  auto* r = app.add_subcommand("run",
                               "Run a mission scenario (TOML) end to end and write its results folder "
                               "(tables, time histories, CCSDS OEM, manifest, summary.json)");
  r->add_option("file", run.file, "Scenario file, e.g. studies/scenarios/debris_chase.toml")->required();
  r->add_option("--out", run.out_dir, "Results folder (default: results/<scenario name>)");
  r->add_option("--forces", run_forces,
                "Override the scenario's force preset: two-body | j2 | j2-drag | zonal | medium | hpop");
  r->add_flag("--json", run.json, "Print the JSON summary on stdout (progress goes to stderr)");
  r->add_flag("--no-compare", no_compare, "Skip the alternative methods listed in `compare`");
  r->add_flag("--quiet", run.quiet, "No progress lines");
  r->add_flag("--json-progress", run.json_progress, kJsonProgressHelp);
  r->add_flag("--overwrite", run.overwrite, kOverwriteHelp);
  r->add_flag("--resume", run.resume,
              "Continue the killed or interrupted run in --out at its next phase (its results store holds every "
              "finished phase)")
      ->excludes("--overwrite");
  bool no_plots = false;  // run, pareto, gto-geo-front: skip the plot step (studies/report/plot_step.hpp)
  r->add_flag("--no-plots", no_plots,
              "Skip the figures (drawn by studies/report/plot_mission.py with $LOTUS_PYTHON or the "
              "Python 3 CMake found)");

  lotus::studies::SweepOptions sweep;
  int sweep_threads = 0;
  bool sweep_quiet = false;
  auto* sw = app.add_subcommand("sweep",
                                "A design of experiments over a mission scenario's parameters (sweep file: "
                                "studies/sweep/sweep_command.hpp); one CSV row per case");
  sw->add_option("file", sweep.file, "Sweep file (TOML), e.g. studies/scenarios/debris_mass_sweep.toml")->required();
  sw->add_option("--out", sweep.out_dir, "Results folder (default: results/<sweep file name>)");
  sw->add_option("--threads", sweep_threads, "Threads (default: the sweep file's, 0 = all cores)");
  sw->add_flag("--json", sweep.json, "Print a JSON summary on stdout");
  sw->add_flag("--quiet", sweep_quiet, "No progress display");
  sw->add_flag("--json-progress", sweep.json_progress, kJsonProgressHelp);
  // studies/store/README.md: resume, shards, MPI, Slurm
  std::string sweep_shard;
  bool sweep_mpi = false, sweep_slurm = false;
  lotus::studies::SlurmOptions slurm;
  sw->add_flag("--resume", sweep.resume, "Continue the killed or interrupted run whose results store is in --out");
  sw->add_flag("--overwrite", sweep.overwrite, kOverwriteHelp)->excludes("--resume");
  sw->add_option("--shard", sweep_shard,
                 "K/N: run only the cases i with i mod N == K-1 into a shard store (join with lotus merge)");
  sw->add_flag("--mpi", sweep_mpi,
               "Spread the cases over MPI ranks (mpirun -n N lotus sweep FILE --mpi); rank 0 writes");
  sw->add_flag("--slurm", sweep_slurm,
               "Write a Slurm job-array script (one task per shard) and a dependent merge job "
               "into --out/slurm instead of running");
  sw->add_option("--slurm-shards", slurm.shards, "Shards (array tasks) of --slurm")->capture_default_str();
  sw->add_option("--slurm-cpus", slurm.cpus_per_task, "CPUs per array task of --slurm")->capture_default_str();
  sw->add_option("--slurm-partition", slurm.partition, "Partition of the --slurm jobs (default: the cluster's)");
  sw->add_option("--slurm-time", slurm.time_limit, "Time limit per array task of --slurm (sbatch --time)");

  lotus::studies::OptimizeOptions optz;
  auto* o = app.add_subcommand("optimize",
                               "The optimal impulsive transfer of a scenario's transfer leg, two-body, by Ipopt "
                               "(chaser's initial orbit to the target's orbit as a circle a, i, RAAN), compared "
                               "with the paper's sequence and the closed-form circle optimum");
  o->add_option("file", optz.file, "Scenario file, e.g. studies/scenarios/debris_chase.toml")->required();
  o->add_option("--impulses", optz.impulses, "Number of impulses: 2 or 3")->capture_default_str();
  o->add_option("--max-coast-orbits", optz.max_coast_orbits,
                "Bound on the total coast before the last burn, in periods of the start orbit")
      ->capture_default_str();
  o->add_flag("--json", optz.json, "Print one JSON object instead of text");

  lotus::studies::ParetoOptions par;
  std::string par_forces;
  std::vector<double> par_ref;
  auto* pa =
      app.add_subcommand("pareto",
                         "Pareto fronts of propellant against time of flight of the scenario's transfer "
                         "leg for the DAG law and the Q-law (NSGA-II over eta_min, w_e, w_i; "
                         "epsilon-constraint refinement by COBYLA); writes front_*.csv, eps_*.csv, summary.json");
  pa->add_option("file", par.file,
                 "Scenario file, e.g. studies/scenarios/debris_chase.toml (its first phase must be the transfer)")
      ->required();
  pa->add_option("--out", par.out_dir, "Results folder")->capture_default_str();
  pa->add_option("--forces", par_forces,
                 "Override the scenario's force preset: two-body | j2 | j2-drag | zonal | medium | hpop");
  pa->add_option("--population", par.population, "NSGA-II population (even, >= 4)")->capture_default_str();
  pa->add_option("--generations", par.generations, "NSGA-II generations after the initial population")
      ->capture_default_str();
  pa->add_option("--seed", par.seed, "NSGA-II seed")->capture_default_str();
  pa->add_option("--eps-points", par.eps_points, "Epsilon-constraint values of the time of flight per law (0: none)")
      ->capture_default_str();
  pa->add_option("--eps-evaluations", par.eps_max_evaluations, "COBYLA's budget of legs per epsilon value")
      ->capture_default_str();
  pa->add_option(
        "--hv-reference", par_ref,
        "Hypervolume reference point: tof_days,propellant_kg (default: derived from the problem, the leg's time "
        "limit and the propellant thrusting over it; summary.json names it)")
      ->expected(2)
      ->delimiter(',');
  pa->add_option("--threads", par.threads, "Threads (0 = all cores)")->capture_default_str();
  pa->add_flag("--json", par.json, "Print the JSON summary on stdout (progress goes to stderr)");
  pa->add_flag("--quiet", par.quiet, "No progress lines");
  pa->add_flag("--json-progress", par.json_progress, kJsonProgressHelp);
  pa->add_flag("--overwrite", par.overwrite, kOverwriteHelp);
  pa->add_flag("--resume", par.resume,
               "Continue the killed or interrupted run in --out from its last finished generation or search round "
               "(its results store)")
      ->excludes("--overwrite");
  pa->add_flag("--no-plots", no_plots, "Skip the figures (studies/pareto/plot_pareto.py)");
  lotus::studies::add_pareto_options(pa, par);

  lotus::studies::GtoGeoFrontOptions gg;
  auto* ggc = app.add_subcommand("gto-geo-front",
                                 "Pareto fronts of propellant against time of flight of BENCHMARKS.md's "
                                 "gto-geo-qlaw problem for the Q-law and the DAG (NSGA-II over each law's "
                                 "weights and coasting thresholds, held-control scheme); writes "
                                 "front_qlaw.csv, front_dag.csv, summary.json");
  ggc->add_option("--population", gg.population, "NSGA-II population (even, >= 4)")->capture_default_str();
  ggc->add_option("--generations", gg.generations, "NSGA-II generations after the initial population")
      ->capture_default_str();
  ggc->add_option("--seed", gg.seed, "NSGA-II seed")->capture_default_str();
  ggc->add_option("--step-deg", gg.step_deg, "Held-control segment [deg of true longitude]")->capture_default_str();
  ggc->add_option("--threads", gg.threads, "Threads (0 = all cores)")->capture_default_str();
  ggc->add_option("--out", gg.out_dir, "Results folder")->capture_default_str();
  bool gg_no_check = false;
  ggc->add_flag("--no-adaptive-check", gg_no_check, "Skip re-flying the front points with the adaptive scheme");
  ggc->add_flag("--json", gg.json, "Print the JSON summary on stdout (progress goes to stderr)");
  ggc->add_flag("--quiet", gg.quiet, "No progress lines");
  ggc->add_flag("--json-progress", gg.json_progress, kJsonProgressHelp);
  ggc->add_flag("--overwrite", gg.overwrite, kOverwriteHelp);
  ggc->add_flag("--no-plots", no_plots, "Skip the figures (studies/gto_geo/plot_gto_geo.py)");

  lotus::studies::OcpCommandOptions ocp;
  std::string ocp_tofs;
  auto* oc = app.add_subcommand("ocp",
                                "The optimal-control reference of the scenario's transfer leg: minimum propellant for "
                                "each time of flight by Hermite-Simpson collocation in modified equinoctial elements "
                                "and Ipopt; writes front_optimal_control.csv and ocp_summary.json");
  oc->add_option("file", ocp.file,
                 "Scenario file, e.g. studies/scenarios/debris_chase.toml (its first phase must be the transfer)")
      ->required();
  oc->add_option("--tof-days", ocp_tofs, "Times of flight [d], comma-separated (default 1.7,2,2.5,3,3.5,4,4.5)");
  oc->add_option("--nodes-per-rev", ocp.nodes_per_rev, "Hermite-Simpson segments per revolution")
      ->capture_default_str();
  oc->add_option("--forces", ocp.forces, "j2 (point mass + J2, mean-element terminal constraints) | two-body")
      ->capture_default_str();
  oc->add_option("--raan", ocp.raan, "free (as the DAG) | moving (the debris's J2-drifting node at arrival)")
      ->capture_default_str();
  oc->add_option("--max-iter", ocp.max_iter, "Ipopt iterations per time of flight")->capture_default_str();
  oc->add_option("--out", ocp.out_dir, "Results folder")->capture_default_str();
  oc->add_flag("--json", ocp.json, "Print the JSON summary on stdout (progress goes to stderr)");
  oc->add_flag("--quiet", ocp.quiet, "No progress lines");
  oc->add_flag("--overwrite", ocp.overwrite, kOverwriteHelp);

  // The chase and de-orbit trades (issue 15): studies/chase/, studies/deorbit/.
  lotus::studies::ChaseCommandOptions chs;
  std::string chs_forces;
  auto* ch = app.add_subcommand("chase",
                                "The chase's propellant/time front: hop sequences (approach, hold points, durations) "
                                "by Ipopt with passive abort safety and an approach corridor, flown and checked on the "
                                "nonlinear propagation; writes chase_plans.csv, chase_front.csv, chase_summary.json");
  ch->add_option("file", chs.file, "Scenario file with a chase phase, e.g. studies/scenarios/debris_chase.toml")
      ->required();
  ch->add_option("--forces", chs_forces, "Force preset instead of the scenario's");
  ch->add_option("--keep-out-m", chs.keep_out_m, "Keep-out sphere radius [m]")->capture_default_str();
  ch->add_option("--corridor-deg", chs.corridor_deg, "Approach-corridor half-angle [deg]")->capture_default_str();
  ch->add_option("--abort-horizon-h", chs.abort_horizon_h, "How long a failed burn's drift must stay outside [h]")
      ->capture_default_str();
  ch->add_option("--time-caps-h", chs.time_caps_h, "Time bounds of the front [h], comma-separated (and no bound)")
      ->delimiter(',');
  ch->add_option("--max-outside", chs.max_outside, "Most hops ending outside the sphere")->capture_default_str();
  ch->add_option("--max-inside", chs.max_inside, "Most hops ending inside the sphere")->capture_default_str();
  ch->add_option("--out", chs.out_dir, "Results folder")->capture_default_str();
  ch->add_flag("--json", chs.json, "Print the JSON summary on stdout (progress goes to stderr)");
  ch->add_flag("--quiet", chs.quiet, "No progress lines");
  ch->add_flag("--overwrite", chs.overwrite, kOverwriteHelp);
  ch->add_flag("--no-plots", no_plots, "Skip the figure (studies/chase/plot_chase.py)");

  lotus::studies::DeorbitCommandOptions deo;
  std::string deo_forces, deo_laws;
  auto* de = app.add_subcommand("deorbit",
                                "The de-orbit trade: one burn to a perigee, Hohmann to a circle, each law to a circle, "
                                "then decay with the scenario's forces, over the capture sweep's debris; propellant "
                                "against time to re-entry with the 5- or 25-year rule");
  de->add_option("file", deo.file, "Scenario file, e.g. studies/scenarios/debris_chase.toml")->required();
  de->add_option("--forces", deo_forces, "Force preset instead of the scenario's");
  de->add_option("--perigees-km", deo.perigees_km, "Single-burn perigee altitudes [km], comma-separated")
      ->delimiter(',');
  de->add_option("--circles-km", deo.circles_km, "Hohmann and law circle altitudes [km], comma-separated")
      ->delimiter(',');
  de->add_option("--laws", deo_laws, "Guidance laws: dag,qlaw (default), or none");
  de->add_option("--rule", deo.rule_years, "Disposal rule: re-entry within 5 or 25 years")->capture_default_str();
  de->add_option("--decay-days", deo.decay_days, "Longest decay flown [d]")->capture_default_str();
  de->add_option("--threads", deo.threads, "Threads (0 = all cores)")->capture_default_str();
  de->add_option("--out", deo.out_dir, "Results folder")->capture_default_str();
  de->add_flag("--json", deo.json, "Print the JSON summary on stdout (progress goes to stderr)");
  de->add_flag("--quiet", deo.quiet, "No progress lines");
  de->add_flag("--overwrite", deo.overwrite, kOverwriteHelp);
  de->add_flag("--no-plots", no_plots, "Skip the figure (studies/deorbit/plot_deorbit.py)");

  lotus::studies::BatchCommandOptions bat;
  auto* ba = app.add_subcommand("batch",
                                "Fly a list of cases (TOML case file: studies/batch/batch_file.hpp) through the "
                                "batch engine, cases sharing a prototype on SIMD lanes; writes cases.csv, "
                                "summary.json and samples/<name>.csv");
  ba->add_option("file", bat.file, "Case file, e.g. studies/scenarios/batch_gto_geo.toml")->required();
  ba->add_option("--out", bat.out_dir, "Results folder (default: results/<file stem>)");
  ba->add_option("--threads", bat.threads, "Threads (0 = all cores)")->capture_default_str();
  ba->add_flag("--json", bat.json, "Print the JSON summary on stdout");
  ba->add_flag("--oem", bat.oem,
               "Also write samples/<name>.oem: each recorded case's samples as a CCSDS OEM 3.0 (GCRF, UTC; needs "
               "epoch_utc and a forces preset)");
  ba->add_flag("--json-progress", bat.json_progress, kJsonProgressHelp);
  std::string bat_shard;
  ba->add_flag("--resume", bat.resume, "Continue the killed or interrupted run whose results store is in --out");
  ba->add_flag("--overwrite", bat.overwrite, kOverwriteHelp)->excludes("--resume");
  ba->add_option("--block-cases", bat.block_cases, "Cases per batch-engine call and per results-store commit")
      ->capture_default_str();
  ba->add_option("--shard", bat_shard,
                 "K/N: fly only the cases i with i mod N == K-1 into a shard store (join with lotus merge)");

  lotus::studies::MergeOptions merge;
  auto* mg = app.add_subcommand("merge",
                                "Join the shard stores of a sweep or batch (--shard K/N) into OUT: checks that each "
                                "case appears once and all are there; writes the one-process run's outputs");
  mg->add_option("out", merge.out_dir, "Output folder of the whole study")->required();
  mg->add_option("shards", merge.shard_dirs, "The shards' output folders")->required();
  mg->add_flag("--json", merge.json, "Print a JSON summary on stdout");

  lotus::studies::report_html::ReportOptions rep;
  auto* rp = app.add_subcommand("report",
                                "Turn a command's output folder into one self-contained HTML page (figures embedded, "
                                "tables, interactive fronts, summary, manifest, input text; studies/report_html/)");
  rp->add_option("dir", rep.dir, "The output folder, e.g. results/debris_chase (it holds manifest.json)")->required();
  rp->add_option("--out", rep.out_file, "The page (default: DIR/report.html)");
  rp->add_flag("--overwrite", rep.overwrite, "Replace the page if it exists (without it an existing file is refused)");
  rp->add_option("--max-rows", rep.max_table_rows, "Rows of a CSV shown in its table (the rest are counted)")
      ->capture_default_str();
  rp->add_flag("--json", rep.json, "Print one JSON object of what the page holds");

  std::string completion_shell;
  auto* comp = app.add_subcommand("completion", "Print a shell completion script: source <(lotus completion bash)");
  comp->add_option("shell", completion_shell, "The shell: bash")->required()->check(CLI::IsMember({"bash"}));

  // Exit codes (studies/cli/cli_support.hpp): 0 success, 1 failed cases or infeasible, 2 bad input.
  namespace cli = lotus::studies::cli;
  if (const std::string unknown = cli::unknown_subcommand(app, argc, argv); !unknown.empty()) {
    std::cerr << unknown << "\n";
    return cli::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints CLI11's message; --help and --version are code 0
    return code == 0 ? cli::kExitOk : cli::kExitBadInput;
  }
  if (comp->parsed()) {
    std::cout << cli::bash_completion(app);
    return cli::kExitOk;
  }
  try {
    if (p->parsed()) {
      if (!state.empty()) std::copy(state.begin(), state.end(), prop.state.begin());
      if (!elements.empty()) {
        std::array<double, 6> el;
        std::copy(elements.begin(), elements.end(), el.begin());
        prop.elements = el;
      }
      if (!start_file.empty()) prop.start_file = start_file;
      lotus::studies::run_propagate(prop, std::cout);
    }
    if (f->parsed()) lotus::studies::run_fidelity(fid, std::cout);
    if (mg->parsed()) return lotus::studies::merge_command(merge, std::cout, std::cerr);
    if (rp->parsed()) return lotus::studies::report_html::report_command(rep, std::cout);
    if (ba->parsed()) {
      bat.program = argv[0];
      if (!bat_shard.empty()) bat.shard = lotus::studies::parse_shard(bat_shard, "lotus batch");
      return lotus::studies::batch_command(bat, std::cout, std::cerr);
    }
    if (ch->parsed()) {
      if (!chs_forces.empty()) chs.forces = chs_forces;
      const int code = lotus::studies::chase_command(chs, std::cout, std::cerr);
      if (!no_plots)
        lotus::studies::plot_step("lotus chase", "chase/plot_chase.py", chs.out_dir, chs.json ? std::cerr : std::cout);
      return code;
    }
    if (de->parsed()) {
      if (!deo_forces.empty()) deo.forces = deo_forces;
      if (!deo_laws.empty()) {
        deo.laws.clear();
        if (deo_laws != "none")
          for (std::size_t pos = 0; pos <= deo_laws.size();) {
            const std::size_t end = std::min(deo_laws.find(',', pos), deo_laws.size());
            deo.laws.push_back(deo_laws.substr(pos, end - pos));
            pos = end + 1;
          }
      }
      const int code = lotus::studies::deorbit_command(deo, std::cout, std::cerr);
      if (!no_plots)
        lotus::studies::plot_step("lotus deorbit", "deorbit/plot_deorbit.py", deo.out_dir,
                                  deo.json ? std::cerr : std::cout);
      return code;
    }
    if (o->parsed()) return lotus::studies::run_optimize(optz, std::cout);
    if (oc->parsed()) {
      if (!ocp_tofs.empty()) {
        ocp.tof_days.clear();
        std::size_t pos = 0;
        while (pos <= ocp_tofs.size()) {
          const std::size_t end = std::min(ocp_tofs.find(',', pos), ocp_tofs.size());
          const std::string item = ocp_tofs.substr(pos, end - pos);
          std::size_t used = 0;
          double v = 0.0;
          try {
            v = std::stod(item, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (item.empty() || used != item.size())
            throw lotus::InputError(
                "lotus ocp", "--tof-days", ocp_tofs,
                "a comma-separated list of numbers of days, e.g. 1.7,2,3 ('" + item + "' is not one)");
          ocp.tof_days.push_back(v);
          pos = end + 1;
        }
      }
      return lotus::studies::ocp_command(ocp, std::cout, std::cerr);
    }
    if (ggc->parsed()) {
      gg.adaptive_check = !gg_no_check;
      const int code = lotus::studies::run_gto_geo_front(gg, std::cout, std::cerr);
      if (!no_plots)
        lotus::studies::plot_step("lotus gto-geo-front", "gto_geo/plot_gto_geo.py", gg.out_dir,
                                  gg.json ? std::cerr : std::cout);
      return code;
    }
    if (pa->parsed()) {
      if (!par_forces.empty()) par.forces = par_forces;
      if (!par_ref.empty()) par.hv_reference = {par_ref[0], par_ref[1]};
      par.program = argv[0];
      const int code = lotus::studies::pareto_command(par, std::cout, std::cerr);
      if (!no_plots && code < 128)  // not after a signal stopped it
        lotus::studies::plot_step("lotus pareto", "pareto/plot_pareto.py", par.out_dir,
                                  par.json ? std::cerr : std::cout);
      return code;
    }
    if (sw->parsed()) {
      if (sweep_threads > 0) sweep.threads = sweep_threads;
      sweep.progress = !sweep_quiet;
      sweep.program = argv[0];
      if (!sweep_shard.empty()) sweep.shard = lotus::studies::parse_shard(sweep_shard, "lotus sweep");
      if (sweep_slurm) return lotus::studies::sweep_slurm_command(sweep, slurm, std::cout, std::cerr);
      if (sweep_mpi) {
#ifdef LOTUS_WITH_MPI
        const auto dist = lotus::studies::make_mpi_distributor(argc, argv);
        sweep.distributor = dist.get();
        return lotus::studies::sweep_command(sweep, std::cout, std::cerr);
#else
        throw lotus::InputError("lotus sweep", "--mpi", "given", "a lotus built with MPI (CMake found no MPI library)");
#endif
      }
      return lotus::studies::sweep_command(sweep, std::cout, std::cerr);
    }
    if (r->parsed()) {
      if (!run_forces.empty()) run.forces = run_forces;
      run.alternatives = !no_compare;
      run.plots = !no_plots;
      run.program = argv[0];
      return lotus::studies::run_command(run, std::cout, std::cerr);
    }
  } catch (const lotus::InputError& e) {
    // valid UTF-8 whatever bytes the input had (studies/output/manifest.hpp)
    std::cerr << "lotus: " << lotus::studies::valid_utf8(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lotus: error: " << lotus::studies::valid_utf8(e.what()) << "\n";
    return 1;
  }
  return 0;
}
