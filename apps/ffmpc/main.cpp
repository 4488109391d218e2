// `ffmpc`: the command-line entry point. Subcommands register themselves (commands.hpp).
#include <algorithm>

#include "commands.hpp"
#include "ffmpc/core/log.hpp"
#include "registrations.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "ffmpc: model-predictive control of torque-controlled robots in contact (classical, "
      "torque-feedback and force-feedback MPC)",
      "ffmpc"};
  app.set_version_flag("--version", std::string("ffmpc ") + FFMPC_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Plugins are searched in the build tree, the install's lib/ffmpc/plugins, the folders of "
      "FFMPC_PLUGIN_PATH (colon-separated), then [plugins] paths of the config.\n"
      "Exit codes: 0 success, 1 runtime failure, 2 bad input (config, file, arguments).");
  bool verbose = false;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "Print debug messages");
  app.add_flag("-q,--quiet", quiet, "Print only warnings and errors");

  ffmpc::app::Context ctx;
  auto commands = ffmpc::app::registered_commands();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, add] : commands) add(app, ctx);
  app.parse_complete_callback([&] {
    if (verbose) ffmpc::set_log_level(ffmpc::LogLevel::debug);
    if (quiet) ffmpc::set_log_level(ffmpc::LogLevel::warning);
  });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help, version or the parse error
    return code == 0 ? 0 : 2;
  }
  return ctx.exit_code;
}
