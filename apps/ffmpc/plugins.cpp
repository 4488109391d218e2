// `ffmpc plugins`: what the plugin search path holds and what each plugin provides.
#include <fmt/format.h>

#include <cstdio>

#include "commands.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace ffmpc::app {
namespace {

struct PluginsOptions {
  bool json = false;
  std::string config;  // optional: adds its [plugins] paths to the search path
};

Json provides_json(const std::vector<plugin::ProvidedEntry>& entries) {
  Json out = Json::array();
  for (const plugin::ProvidedEntry& e : entries)
    out.push_back({{"kind", e.kind}, {"name", e.name}});
  return out;
}

std::vector<plugin::ProvidedEntry> builtin_entries(const plugin::Registry& registry) {
  std::vector<plugin::ProvidedEntry> builtins;
  for (const plugin::RegistryEntry& e : registry.entries()) {
    if (e.source.file.empty()) builtins.push_back({e.kind, e.name});
  }
  return builtins;
}

// The built-ins first, as the entry "builtin" without a file, then every plugin found.
std::string to_json(const plugin::Registry& registry,
                    const std::vector<plugin::PluginInfo>& plugins) {
  Json out = Json::array();
  out.push_back({{"name", "builtin"},
                 {"file", nullptr},
                 {"version", plugin::framework_version},
                 {"abi", plugin::abi_version},
                 {"shadowed", false},
                 {"provides", provides_json(builtin_entries(registry))}});
  for (const plugin::PluginInfo& p : plugins) {
    Json entry = {{"name", p.name},
                  {"file", p.file.string()},
                  {"version", p.version.empty() ? Json() : Json(p.version)},
                  {"abi", p.abi == 0 ? Json() : Json(p.abi)},
                  {"shadowed", p.shadowed},
                  {"provides", provides_json(p.provides)}};
    if (p.error) entry["error"] = p.error->to_string();
    out.push_back(std::move(entry));
  }
  return dump_json(out) + '\n';
}

std::string provides_text(const std::vector<plugin::ProvidedEntry>& entries) {
  std::string out;
  for (const plugin::ProvidedEntry& e : entries) {
    out += fmt::format("    {} {}\n", e.kind, e.name);
  }
  return out;
}

std::string to_text(const plugin::Registry& registry,
                    const std::vector<plugin::SearchDirectory>& path,
                    const std::vector<plugin::PluginInfo>& plugins) {
  std::string out = "plugin search path:\n";
  if (path.empty()) out += "  (empty)\n";
  for (std::size_t i = 0; i < path.size(); ++i) {
    out += fmt::format("  {}. {} ({})\n", i + 1, path[i].path.string(), path[i].origin);
  }
  const std::vector<plugin::ProvidedEntry> builtins = builtin_entries(registry);
  if (!builtins.empty()) out += "\nbuilt into ffmpc:\n" + provides_text(builtins);
  out += "\nplugins:\n";
  if (plugins.empty()) out += "  (none found)\n";
  for (const plugin::PluginInfo& p : plugins) {
    if (p.shadowed) {
      out += fmt::format("  {} (shadowed by the first '{}' above, not loaded)\n    file: {}\n",
                         p.name, p.name, p.file.string());
    } else if (p.error) {
      out += fmt::format("  {} (failed to load)\n    file: {}\n    {}\n", p.name, p.file.string(),
                         p.error->to_string());
    } else {
      out += fmt::format("  {} {} (abi {})\n    file: {}\n", p.name, p.version, p.abi,
                         p.file.string());
      out += p.provides.empty() ? "    (provides nothing)\n" : provides_text(p.provides);
    }
  }
  return out;
}

int run_plugins(const PluginsOptions& options) {
  auto loaded = open_plugins(options.config);
  if (!loaded) return report(loaded.error());
  const auto& [registry, path, plugins] = *loaded;
  const std::string text =
      options.json ? to_json(registry, plugins) : to_text(registry, path, plugins);
  std::fwrite(text.data(), 1, text.size(), stdout);
  // A plugin that fails to load is listed, and the command says so.
  if (auto s = plugin::first_error(plugins); !s) return s.error().exit_code();
  return 0;
}

void add_plugins_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<PluginsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plugins", "List the plugins found on the search path and what each provides");
  cmd->add_option("CONFIG", options->config, "Also search the [plugins] paths of this config")
      ->transform(config_validator());
  cmd->add_flag("--json", options->json,
                "Print a JSON array of {name, file, version, abi, shadowed, provides: [{kind, "
                "name}]}");
  cmd->callback([&ctx, options] { ctx.exit_code = run_plugins(*options); });
}

const CommandRegistration registration{10, add_plugins_command};

}  // namespace
}  // namespace ffmpc::app
