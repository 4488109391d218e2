// `ffmpc check CONFIG`: validate a whole config and load the plugins it needs; run nothing.
#include <fmt/format.h>

#include <cstdio>

#include "commands.hpp"

namespace ffmpc::app {
namespace {

struct CheckOptions {
  std::string config;
  std::vector<std::string> overrides;
};

int run_check(const CheckOptions& options) {
  auto session = open_checked_session(options.config, options.overrides);
  if (!session) return session.error();
  std::size_t loaded = 0;
  for (const plugin::PluginInfo& p : session->plugins) loaded += p.shadowed ? 0 : 1;
  const std::string text =
      fmt::format("{}: ok ({} plugin{} loaded)\n", options.config, loaded, loaded == 1 ? "" : "s");
  std::fwrite(text.data(), 1, text.size(), stdout);
  return 0;
}

void add_check_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Validate a config (unknown keys, types, ranges, plugins it names) without running it");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  cmd->callback([&ctx, options] { ctx.exit_code = run_check(*options); });
}

const CommandRegistration registration{20, add_check_command};

}  // namespace
}  // namespace ffmpc::app
