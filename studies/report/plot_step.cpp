#include "studies/report/plot_step.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "studies/install/install_paths.hpp"

extern char** environ;

#ifndef LOTUS_PYTHON_EXECUTABLE
#define LOTUS_PYTHON_EXECUTABLE ""
#endif
#ifndef LOTUS_SCRIPTS_DIR
#define LOTUS_SCRIPTS_DIR ""
#endif

namespace lotus::studies {

std::string plot_python() {
  if (const char* p = std::getenv("LOTUS_PYTHON"); p && *p) return p;
  return LOTUS_PYTHON_EXECUTABLE;
}

PlotStep run_plot_script(const std::string& script, const std::string& out_dir) {
  PlotStep r;
  const std::string python = plot_python();
  const char* dir_env = std::getenv("LOTUS_SCRIPTS_DIR");
  // an installed lotus: P/share/lotus/studies (studies/install/install_paths.hpp)
  static const std::optional<std::string> share = installed_share_dir();
  const std::string scripts = dir_env && *dir_env ? dir_env : share ? *share + "/studies" : LOTUS_SCRIPTS_DIR;
  const std::string path = scripts + "/" + script;
  r.command = python + " " + path + " " + out_dir;
  if (python.empty()) {
    r.message =
        "no Python interpreter: CMake found none at configure time; set $LOTUS_PYTHON to a Python 3 with matplotlib";
    return r;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    r.message = "the plot script " + path + " is not there (set $LOTUS_SCRIPTS_DIR to the source tree's studies/)";
    return r;
  }
  std::vector<std::string> args = {python, path, out_dir};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  // posix_spawnp: LOTUS_PYTHON may be a bare name looked up on the PATH
  // the script's own output goes to stderr: stdout may carry a command's JSON summary
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, STDERR_FILENO, STDOUT_FILENO);
  const int rc = posix_spawnp(&pid, python.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    r.message = "cannot start the Python interpreter '" + python + "' (" + std::strerror(rc) +
                "); set $LOTUS_PYTHON to a Python 3 with matplotlib";
    return r;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      r.message = std::string("waiting for the plot script failed: ") + std::strerror(errno);
      return r;
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    r.ok = true;
    return r;
  }
  r.message = WIFEXITED(status)
                  ? "'" + r.command + "' exited with status " + std::to_string(WEXITSTATUS(status)) +
                        " (its error is above; it needs matplotlib: set $LOTUS_PYTHON to a Python 3 that has it)"
                  : "'" + r.command + "' was killed by a signal";
  return r;
}

bool plot_step(const std::string& who, const std::string& script, const std::string& out_dir, std::ostream& log) {
  const PlotStep p = run_plot_script(script, out_dir);
  if (p.ok)
    log << "figures: " << out_dir << " (" << p.command << ")" << std::endl;
  else
    log << who << ": no figures: " << p.message << std::endl;
  return p.ok;
}

}  // namespace lotus::studies
