#include "studies/run/run_command.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "studies/mission/mission_checkpoint.hpp"
#include "studies/mission/mission_runner.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"
#include "studies/progress/progress.hpp"
#include "studies/store/journal.hpp"
#include "studies/store/study.hpp"
#include "studies/report/mission_report.hpp"
#include "studies/report/plot_step.hpp"
#include "studies/scenario/scenario_file.hpp"

namespace lotus::studies {

int run_command(const RunCommandOptions& opt, std::ostream& out, std::ostream& err) {
  const Scenario sc = load_scenario(opt.file);
  RunOptions ro;
  ro.forces = opt.forces;
  ro.alternatives = opt.alternatives;
  // The progress display (studies/progress/progress.hpp): phases done of the scenario's, on a
  // terminal or as JSON lines (--json-progress, which leaves out the log lines).
  Progress phases(err, progress_mode(opt.quiet, opt.json_progress));
  // Log lines: to stderr when stdout carries the JSON, else to stdout.
  std::ostream& progress = opt.json ? err : out;
  if (!opt.quiet && !opt.json_progress)
    ro.log = [&progress, &err, tty = phases.active()](const std::string& line) {
      if (tty) err << "\r\x1b[K" << std::flush;  // the progress line gives way
      progress << line << std::endl;
    };
  // The folder is prepared before any work (studies/output/output_folder.hpp): writable, locked
  // for this run, refused when it holds a previous run unless --overwrite or --resume.
  const std::string dir = opt.out_dir.empty() ? "results/" + sc.name : opt.out_dir;
  std::vector<std::string> mine = run_output_names();
  mine.insert(mine.end(), {kStoreFile, std::string(kStoreFile) + "-wal", std::string(kStoreFile) + "-shm"});
  OutputFolder folder(dir, folder_mode(opt.overwrite, opt.resume, "lotus run"), "run", mine);
  Manifest manifest("run");
  // The results store (studies/mission/mission_checkpoint.hpp): each finished phase, so that a
  // killed or interrupted run continues at its next phase with --resume. SIGINT / SIGTERM finish
  // the phase in flight, store it and stop.
  clear_stop();
  StopOnSignals signals;
  Journal journal(open_journal_store(dir, run_store_meta(opt.file, opt.forces, opt.alternatives), opt.resume, "run"));
  auto label = [&](std::size_t i) { return fmt::format("phase {} {}", i, sc.phases[i].name); };
  for (std::size_t i = 0; i < sc.phases.size() && journal.replaying(); ++i)
    ro.resume_from.push_back(*journal.replay(label(i)));
  if (journal.replaying())
    throw std::runtime_error(fmt::format("results store {}: {} records for a scenario of {} phases",
                                         journal.store().path(), journal.stored(), sc.phases.size()));
  phases.start("run phases", sc.phases.size(), ro.resume_from.size());
  ro.phase_done = [&](std::size_t i, const std::string& checkpoint) {
    journal.append(label(i), checkpoint);
    phases.add(1);
    return stop_signal() == 0;
  };
  MissionResult r;
  try {
    r = run_mission(sc, ro);
  } catch (const MissionStopped& s) {
    phases.finish();
    std::vector<std::string> words = {opt.program, "run", opt.file, "--out", dir, "--resume"};
    if (opt.forces) words.insert(words.end(), {"--forces", *opt.forces});
    if (!opt.alternatives) words.push_back("--no-compare");
    if (!opt.plots) words.push_back("--no-plots");
    if (opt.json) words.push_back("--json");
    err << fmt::format(
        "lotus run: stopped by {}: the phase in flight finished; {} of {} phases are stored in {}\n"
        "resume with: {}\n",
        signal_name(stop_signal()), s.phases_done, sc.phases.size(), journal.store().path(), shell_command(words));
    return 128 + stop_signal();
  }
  phases.finish();
  journal.store().checkpoint();  // one file: the log folded in
  write_mission_outputs(sc, r, folder);
  if (opt.plots && plot_step("lotus run", "report/plot_mission.py", dir, opt.json ? err : out))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".png") folder.record(e.path().filename().string(), "figure (plot_mission.py)");
  write_mission_manifest(sc, r, folder, manifest);  // last: a folder with a manifest holds a finished run
  if (opt.json) {
    out << mission_json(r).dump(2) << "\n";
  } else {
    out << fmt::format("{}: {}; delta-v {:.2f} m/s, propellant {:.3f} kg, total impulse {:.0f} N s; {}\n", sc.name,
                       r.status, r.dv_m_s, r.propellant_kg, r.total_impulse_n_s,
                       r.feasible ? "feasible" : "NOT feasible");
    for (const std::string& why : r.infeasible_reasons) out << "  - " << why << "\n";
    out << "results in " << dir << "\n";
  }
  // the exit-code rule of `lotus` (studies/cli/cli_support.hpp): 1 for a sequence that did not
  // complete or a mission that is not feasible
  return r.status == "completed" && r.feasible ? 0 : 1;
}

}  // namespace lotus::studies
