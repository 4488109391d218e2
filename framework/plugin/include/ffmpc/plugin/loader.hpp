#pragma once
// Finding and loading plugins (dlopen). The search path is, in order: the build tree's plugin
// folder (when the running program belongs to that build tree), the install's plugin folder
// (<prefix>/lib/ffmpc/plugins, found relative to the program), each folder of FFMPC_PLUGIN_PATH
// (colon-separated), then the `[plugins] paths` of the config. The first plugin of a name wins;
// later copies are listed as shadowed and not loaded.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::plugin {

struct SearchDirectory {
  std::filesystem::path path;
  std::string origin;  // "build tree", "install", "FFMPC_PLUGIN_PATH", "configs/x.toml [plugins]"
};

// The plugin folder of the build tree or install that libffmpc_plugin.so was loaded from (when it
// exists), then the FFMPC_PLUGIN_PATH folders.
[[nodiscard]] std::vector<SearchDirectory> default_search_path();
// `[plugins] paths = [...]` of a config (relative: beside the config, never in the working
// folder); each must exist. Reads the whole [plugins] table, so its unknown keys are reported.
// The declaration of [plugins]' keys.
[[nodiscard]] KeyList plugins_keys();
[[nodiscard]] Result<std::vector<SearchDirectory>> config_search_path(const ConfigView& root);

struct ProvidedEntry {
  std::string kind;
  std::string name;
};

struct PluginInfo {
  std::string name;  // from the file name: ffmpc_plugin_<name>.so
  std::filesystem::path file;
  int level = 0;  // index in the search path
  std::string origin;
  bool shadowed = false;  // an earlier plugin of the same name wins; this file is not loaded
  std::string version;    // from the descriptor; empty when not loaded
  std::uint32_t abi = 0;
  std::vector<ProvidedEntry> provides;
  std::optional<Error> error;  // why loading failed
};

// Plugin files of one folder, sorted by name.
[[nodiscard]] std::vector<std::filesystem::path> plugin_files(const std::filesystem::path& folder);
// "ffmpc_plugin_<name>.so" -> "<name>".
[[nodiscard]] std::optional<std::string> plugin_name_of(const std::filesystem::path& file);

// Loads one plugin file into `registry`: checks the entry symbol, ABI version and name, then
// runs its registration. Every failure names the file.
[[nodiscard]] Result<PluginInfo> load_plugin(const std::filesystem::path& file, Registry& registry,
                                             int level = 0, std::string origin = {});

// Scans every folder of `path` and loads the first plugin of each name. Logs each plugin loaded
// with its file and where it was found, warns of a folder that its group or everyone may write,
// and of each plugin that fails to load. Failures are recorded in the returned PluginInfo (use
// first_error() to refuse them) and in the registry (Registry::add_broken_plugin: a name the
// config asks for and nobody registered is then an error that names them).
[[nodiscard]] std::vector<PluginInfo> load_plugins(std::span<const SearchDirectory> path,
                                                   Registry& registry);
[[nodiscard]] Status first_error(std::span<const PluginInfo> plugins);

}  // namespace ffmpc::plugin
