// `ffmpc plot DIR`: the figures of one run folder (force.png, position_error.png, solver.png),
// drawn by scripts/plot_run.py with /usr/bin/python3 and matplotlib; on the folder of an
// `ffmpc study` (study.json), E_lambda and E_P against the tilt per controller
// (scripts/plot_study.py).
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "commands.hpp"

extern char** environ;

namespace ffmpc::app {
namespace {

namespace fs = std::filesystem;

struct PlotOptions {
  std::string directory;
};

// FFMPC_PLOT_SCRIPT, else the shipped scripts/<name> (the install's share/ffmpc/scripts, or the
// source tree this program was built in).
std::optional<fs::path> find_script(const std::string& name = "plot_run.py") {
  if (const char* env = std::getenv("FFMPC_PLOT_SCRIPT");
      name == "plot_run.py" && env != nullptr && *env != '\0') {
    return fs::path(env);
  }
  return find_shipped(fs::path("scripts") / name);
}

int run_plot(const PlotOptions& options) {
  const fs::path dir = options.directory;
  const bool study = fs::exists(dir / "study.json");
  if (!study && !fs::exists(dir / "log.csv")) {
    return report(Error(
        ErrorKind::not_found,
        fmt::format("'{}' holds no log.csv: give the folder of an `ffmpc run` or `ffmpc study`",
                    dir.string())));
  }
  const char* python_env = std::getenv("FFMPC_PYTHON");
  const std::string python =
      python_env != nullptr && *python_env != '\0' ? python_env : "/usr/bin/python3";
  if (access(python.c_str(), X_OK) != 0) {
    return report(Error(ErrorKind::runtime,
                        fmt::format("'{}' is not an executable Python; `ffmpc plot` needs "
                                    "python3 with matplotlib (apt-get install python3-matplotlib)",
                                    python)));
  }
  const std::string name = study ? "plot_study.py" : "plot_run.py";
  const auto script = find_script(name);
  if (!script) {
    return report(Error(ErrorKind::runtime,
                        fmt::format("cannot find scripts/{}{}", name,
                                    study ? "" : " (set FFMPC_PLOT_SCRIPT to its path)")));
  }
  std::string script_arg = script->string();
  std::string dir_arg = dir.string();
  std::string python_arg = python;
  std::array<char*, 4> argv = {python_arg.data(), script_arg.data(), dir_arg.data(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    return report(Error(ErrorKind::runtime, fmt::format("cannot start '{}'", python)));
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) {
    return report(Error(ErrorKind::runtime, "the plotting script did not finish"));
  }
  switch (WEXITSTATUS(status)) {
    case 0: return 0;
    case 3:  // the script printed which module is missing
      return report(Error(ErrorKind::runtime,
                          fmt::format("matplotlib is missing for '{}': `ffmpc plot` needs it "
                                      "(apt-get install python3-matplotlib)",
                                      python)));
    default:
      return report(
          Error(ErrorKind::runtime,
                fmt::format("the plotting script failed (exit code {})", WEXITSTATUS(status))));
  }
}

void add_plot_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "Draw force.png, position_error.png and solver.png of a run folder (Fig. 6-8)");
  cmd->add_option("DIR", options->directory, "Folder written by `ffmpc run` or `ffmpc study`")
      ->required();
  cmd->callback([&ctx, options] { ctx.exit_code = run_plot(*options); });
}

const CommandRegistration registration{60, add_plot_command};

}  // namespace
}  // namespace ffmpc::app
