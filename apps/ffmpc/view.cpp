// `ffmpc view DIR [--out OUT] [--serve [PORT]]`: a page that replays a run folder in a browser
// (the robot, the table, the contact force, the trail, the MPC's plans, linked plots), or the
// dashboard of a study folder with a replay of each run that kept its log (docs/viewer.md). The
// page works from a file:// URL with no network: its data is in data.js beside it and three.js
// is copied from Debian's libjs-three.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "ffmpc/core/log.hpp"
#include "ffmpc/core/try.hpp"
#include "interrupt.hpp"
#include "static_server.hpp"
#include "view_page.hpp"

namespace ffmpc::app {
namespace {

namespace fs = std::filesystem;

struct ViewOptions {
  std::string directory;
  std::string out;
  std::string urdf;
  bool serve = false;
  int port = default_view_port;
};

Status write_replay(const fs::path& dir, const fs::path& out, const std::string& urdf,
                    const ThreeFiles& three, bool verbose) {
  const RunFolder run = FFMPC_TRY(open_run_folder(dir, urdf));
  const RunPage page = FFMPC_TRY(run_page_data(run));
  FFMPC_TRY(write_page(out, PageKind::replay, page.data));
  FFMPC_TRY(write_three(out, three));
  if (verbose) {
    std::printf("%s\n", fmt::format("replay of {} log rows ({} posed in 3D), {} plans; robot: {}; "
                                    "log.csv's p is the forward kinematics of its q to {:.1e} m",
                                    page.rows, page.frames, page.plans, page.robot_drawing,
                                    page.kinematics_gap_m)
                            .c_str());
  }
  return {};
}

Status view(const ViewOptions& options) {
  if (options.serve && (options.port < 0 || options.port > 65535)) {
    return fail(ErrorKind::invalid_argument,
                fmt::format("--serve: {} is not a port (0..65535)", options.port));
  }
  const fs::path dir = options.directory;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return fail(ErrorKind::not_found, fmt::format("'{}' is not a folder", dir.string()));
  }
  const bool study = fs::is_regular_file(dir / "study.json", ec);
  if (!study && !fs::is_regular_file(dir / "log.csv", ec)) {
    return fail(ErrorKind::not_found,
                fmt::format("'{}' is neither a run folder (no log.csv) nor a study folder (no "
                            "study.json)",
                            dir.string()));
  }
  const ThreeFiles three = FFMPC_TRY(find_three());
  const fs::path out = options.out.empty() ? dir / "view" : fs::path(options.out);
  if (!study) {
    FFMPC_TRY(write_replay(dir, out, options.urdf, three, true));
  } else {
    int replays = 0;
    FFMPC_TRY(write_three(out, three));
    const Json data =
        FFMPC_TRY(study_page_data(dir, [&](const std::string& name, const fs::path& run_dir) {
          // A run whose replay fails is a point without a link; the rest of the page stands.
          if (Status s =
                  write_replay(run_dir, run_dir / "view", options.urdf, page_three(out), false);
              !s) {
            log_warning("no replay of run '{}': {}", name, s.error().to_string());
            return false;
          }
          ++replays;
          return true;
        }));
    FFMPC_TRY(write_page(out, PageKind::study, data));
    std::printf("%s\n", fmt::format("dashboard of {} runs, {} with a replay (runs/<name>/view)",
                                    data["runs"].size(), replays)
                            .c_str());
  }
  const fs::path index = fs::absolute(out / "index.html", ec).lexically_normal();
  std::printf("%s\n", fmt::format("page: file://{}", index.string()).c_str());
  std::fflush(stdout);
  if (!options.serve) return {};
  // A study's dashboard is served from the study folder, so that its links to the runs'
  // replays (../runs/<name>/view/) resolve.
  fs::path root = out;
  std::string path = "/";
  if (const fs::path inside = fs::relative(out, dir, ec);
      study && !ec && !inside.empty() && *inside.begin() != "..") {
    root = dir;
    path += inside.generic_string() + "/";
  }
  const InterruptGuard guard;
  return serve_folder(
      root, static_cast<std::uint16_t>(options.port), stop_flag(), [&](std::uint16_t port) {
        std::printf(
            "%s\n",
            fmt::format("serving http://127.0.0.1:{}{} (Ctrl-C stops)", port, path).c_str());
        std::fflush(stdout);
      });
}

void add_view_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<ViewOptions>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Write a browser page replaying a run folder, or the dashboard of a study folder");
  cmd->add_option("DIR", options->directory, "Folder written by `ffmpc run` or `ffmpc study`")
      ->required();
  cmd->add_option("--out", options->out, "Page folder (default: DIR/view)")->type_name("OUT");
  cmd->add_option("--urdf", options->urdf,
                  "Robot to draw, when the run's robot.urdf does not resolve from DIR")
      ->type_name("FILE");
  cmd->add_option("--serve", options->port,
                  "Also serve the page on http://127.0.0.1:PORT/ until Ctrl-C (0: a free port)")
      ->type_name("PORT")
      ->expected(0, 1)
      ->default_str(std::to_string(default_view_port));
  cmd->callback([&ctx, options, cmd] {
    options->serve = cmd->count("--serve") > 0;
    const Status s = view(*options);
    ctx.exit_code = s ? 0 : report(s.error());
  });
}

const CommandRegistration registration{65, add_view_command};

}  // namespace
}  // namespace ffmpc::app
