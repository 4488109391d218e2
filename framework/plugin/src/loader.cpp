#include "ffmpc/plugin/loader.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <set>

#include "ffmpc/core/log.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace ffmpc::plugin {

namespace {

constexpr std::string_view file_prefix = "ffmpc_plugin_";
constexpr std::string_view file_suffix = ".so";

// The folder of this library (libffmpc_plugin.so) as loaded: whatever program or Python module
// uses it, the plugins built or installed with it are found from there.
std::filesystem::path library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&default_search_path), &info) == 0 ||
      info.dli_fname == nullptr) {
    return {};
  }
  std::error_code ec;
  const auto library = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::filesystem::path{} : library.parent_path();
}

Error plugin_error(const std::filesystem::path& file, std::string message) {
  return Error(ErrorKind::plugin, std::move(message)).at(file.string());
}

// What each plugin ABI version changed, for the message that refuses an older plugin
// (docs/architecture.md, "Plugins", has the migration notes).
constexpr std::array<std::string_view, abi_version + 1> abi_changes = {
    "",
    "",
    "version 2 records the instruction set and Eigen's alignment in the descriptor "
    "(FFMPC_PLUGIN fills them in), moves LinearContactModel out of ffmpc::mpc into the "
    "force_feedback plugin, and replaces ffmpc::mpc::Schedule with the task plugin kind",
    "version 3 makes ffmpc::ocp::State a manifold (integrate, difference and their Jacobians), "
    "adds the solver plugin kind (ffmpc::solver::Solver) and the ffmpc::solver::Plan a solve "
    "produces",
    "version 4 adds declared parameters: a Registry entry carries the keys its factory reads "
    "(Registry::add's third argument, ffmpc::keys<Parameters>() of ffmpc/core/parameters.hpp) and "
    "the Registry the framework's own tables (Registry::add_section), for ffmpc config-reference, "
    "and gives ffmpc::plant::PlantState a sensed_force (what a plant's force sensor reads) and "
    "ffmpc::plant::PlantSetup the registry",
};

std::string abi_changes_since(std::uint32_t old_version) {
  std::string out;
  for (std::uint32_t v = old_version + 1; v <= abi_version; ++v) {
    out += fmt::format("; {}", abi_changes[v]);
  }
  return out;
}

std::string describe(const BuildAbi& b) {
  const std::string_view simd = b.simd != nullptr ? std::string_view(b.simd) : "";
  return fmt::format("vector instructions [{}], Eigen alignment {}/{} bytes",
                     simd.empty() ? " none" : simd, b.max_align_bytes, b.max_static_align_bytes);
}

bool same_build_abi(const BuildAbi& a, const BuildAbi& b) {
  return a.simd != nullptr && b.simd != nullptr && std::string_view(a.simd) == b.simd &&
         a.max_align_bytes == b.max_align_bytes &&
         a.max_static_align_bytes == b.max_static_align_bytes;
}

// "major.minor" of a version "major.minor.patch": plugins must match the framework's (the CMake
// package is SameMinorVersion-compatible too).
std::string_view major_minor(std::string_view version) {
  const std::size_t first = version.find('.');
  if (first == std::string_view::npos) return version;
  return version.substr(0, version.find('.', first + 1));
}

}  // namespace

std::vector<SearchDirectory> default_search_path() {
  std::vector<SearchDirectory> out;
  std::error_code ec;
  const std::filesystem::path lib_dir = library_dir();
  // The build tree's plugin folder serves only that build tree's library, so that an installed
  // ffmpc never picks up plugins from the build it was installed from.
  if (!lib_dir.empty()) {
    if (lib_dir == std::filesystem::weakly_canonical(FFMPC_BUILD_LIB_DIR, ec)) {
      if (std::filesystem::is_directory(FFMPC_BUILD_PLUGIN_DIR, ec)) {
        out.push_back({FFMPC_BUILD_PLUGIN_DIR, "build tree"});
      }
    } else if (const auto installed = lib_dir / FFMPC_PLUGIN_SUBDIR;
               std::filesystem::is_directory(installed, ec)) {
      out.push_back({installed, "install"});
    }
  }
  if (const char* env = std::getenv("FFMPC_PLUGIN_PATH")) {
    std::string_view rest = env;
    while (!rest.empty()) {
      const std::size_t colon = rest.find(':');
      const std::string_view dir = rest.substr(0, colon);
      if (!dir.empty()) out.push_back({std::filesystem::path(dir), "FFMPC_PLUGIN_PATH"});
      rest = colon == std::string_view::npos ? std::string_view{} : rest.substr(colon + 1);
    }
  }
  return out;
}

namespace {

struct PluginsKeys {
  std::vector<std::string> paths;
  static void declare(Declaration<PluginsKeys>& d) {
    d.key("paths", &PluginsKeys::paths)
        .doc("folders searched for plugins after the default path; relative: beside the config");
  }
};

}  // namespace

KeyList plugins_keys() {
  return keys<PluginsKeys>();
}

Result<std::vector<SearchDirectory>> config_search_path(const ConfigView& root) {
  std::vector<SearchDirectory> out;
  auto plugins = root.optional_table("plugins");
  if (!plugins) return std::unexpected(std::move(plugins.error()));
  if (!*plugins) return out;
  const ConfigView& table = **plugins;
  const PluginsKeys keys = FFMPC_TRY(parse<PluginsKeys>(table));
  for (const std::string& p : keys.paths) {
    // Beside the config only, never the working folder: which code a config loads must not
    // depend on where it is run from.
    const std::filesystem::path dir = std::filesystem::path(p).is_relative()
                                          ? (table.directory() / p).lexically_normal()
                                          : std::filesystem::path(p);
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      return std::unexpected(
          table.error("paths",
                      fmt::format("names a folder that does not exist: '{}'{}", dir.string(),
                                  std::filesystem::path(p).is_relative()
                                      ? " (a relative folder is relative to the config's folder)"
                                      : ""),
                      ErrorKind::not_found));
    }
    out.push_back({dir, fmt::format("{} [plugins]", root.file().string())});
  }
  if (auto s = table.finish(); !s) return std::unexpected(std::move(s.error()));
  return out;
}

std::optional<std::string> plugin_name_of(const std::filesystem::path& file) {
  const std::string f = file.filename().string();
  if (!f.starts_with(file_prefix) || !f.ends_with(file_suffix) ||
      f.size() <= file_prefix.size() + file_suffix.size()) {
    return std::nullopt;
  }
  return f.substr(file_prefix.size(), f.size() - file_prefix.size() - file_suffix.size());
}

std::vector<std::filesystem::path> plugin_files(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    if (e.is_regular_file(ec) && plugin_name_of(e.path())) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

Result<PluginInfo> load_plugin(const std::filesystem::path& file, Registry& registry, int level,
                               std::string origin) {
  PluginInfo info;
  info.file = file;
  info.level = level;
  info.origin = std::move(origin);
  const auto name = plugin_name_of(file);
  if (!name) {
    return std::unexpected(
        plugin_error(file, "a plugin file must be named ffmpc_plugin_<name>.so"));
  }
  info.name = *name;

  // Plugins are never unloaded: the registry holds factories that point into them.
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    return std::unexpected(
        plugin_error(file, fmt::format("cannot load plugin '{}': {}", info.name,
                                       why != nullptr ? why : "unknown dlopen error")));
  }
  dlerror();
  void* symbol = dlsym(handle, entry_symbol.data());
  if (symbol == nullptr) {
    return std::unexpected(plugin_error(
        file, fmt::format("'{}' is not an ffmpc plugin: it has no entry point '{}' (define it "
                          "with FFMPC_PLUGIN(version, register_function))",
                          info.name, entry_symbol)));
  }
  const auto entry = reinterpret_cast<EntryPoint>(symbol);
  const Descriptor* d = entry();
  if (d == nullptr) {
    return std::unexpected(plugin_error(file, "the plugin's entry point returned no descriptor"));
  }
  info.abi = d->abi_version;
  if (d->abi_version != abi_version) {
    return std::unexpected(plugin_error(
        file, fmt::format("plugin '{}' was built for plugin ABI version {}, this ffmpc has "
                          "version {}{}; rebuild the plugin against this ffmpc",
                          info.name, d->abi_version, abi_version,
                          d->abi_version < abi_version ? abi_changes_since(d->abi_version) : "")));
  }
  info.version = d->version != nullptr ? d->version : "";
  const std::string_view built_for = d->framework_version != nullptr ? d->framework_version : "";
  if (major_minor(built_for) != major_minor(framework_version)) {
    return std::unexpected(plugin_error(
        file,
        fmt::format("plugin '{}' was built against ffmpc {}, this is ffmpc {} (plugins "
                    "must match its major.minor version); rebuild the plugin against this "
                    "ffmpc",
                    info.name, built_for.empty() ? "(unknown)" : built_for, framework_version)));
  }
  const BuildAbi mine = FFMPC_THIS_BUILD_ABI;
  if (!same_build_abi(d->build, mine)) {
    return std::unexpected(plugin_error(
        file, fmt::format("plugin '{}' was compiled with {}, this ffmpc with {} (FFMPC_ARCH={}); "
                          "Eigen types would not have the same layout on both sides: rebuild the "
                          "plugin against this ffmpc's installed package (find_package(ffmpc) "
                          "and ffmpc_add_plugin apply its instruction set), or in ffmpc's tree "
                          "with -DFFMPC_ARCH={}",
                          info.name, describe(d->build), describe(mine), FFMPC_ARCH, FFMPC_ARCH)));
  }
  if (d->name == nullptr || info.name != d->name) {
    return std::unexpected(
        plugin_error(file, fmt::format("the plugin calls itself '{}' but its file name says '{}'",
                                       d->name != nullptr ? d->name : "", info.name)));
  }
  if (d->register_factories == nullptr) {
    return std::unexpected(plugin_error(file, "the plugin has no registration function"));
  }

  const std::size_t before = registry.entries().size();
  {
    const Registry::SourceScope scope(registry, Provenance{info.name, file, level});
    d->register_factories(registry);
  }
  std::vector<Error> errors = registry.take_errors();
  if (!errors.empty()) return std::unexpected(std::move(errors.front()));
  const std::vector<RegistryEntry> entries = registry.entries();
  for (std::size_t i = before; i < entries.size(); ++i) {
    if (entries[i].shadowed) {
      log_warning("{} '{}' of plugin '{}' is shadowed by {}", entries[i].kind, entries[i].name,
                  info.name,
                  registry.provenance(entries[i].kind, entries[i].name)
                      .transform([](const Provenance& p) { return p.plugin; })
                      .value_or("?"));
    }
    info.provides.push_back({entries[i].kind, entries[i].name});
  }
  return info;
}

namespace {

// Anyone who can write into a plugin folder can run code in ffmpc.
void warn_if_writable_by_others(const SearchDirectory& dir) {
  std::error_code ec;
  const auto mode = std::filesystem::status(dir.path, ec).permissions();
  if (ec) return;
  using std::filesystem::perms;
  const bool group = (mode & perms::group_write) != perms::none;
  const bool others = (mode & perms::others_write) != perms::none;
  if (group || others) {
    log_warning(
        "plugin folder {} ({}) is writable by {}: whoever can write there can run code in "
        "ffmpc; make it writable by its owner only (chmod go-w)",
        dir.path.string(), dir.origin, others ? "everyone" : "its group");
  }
}

}  // namespace

std::vector<PluginInfo> load_plugins(std::span<const SearchDirectory> path, Registry& registry) {
  std::vector<PluginInfo> out;
  std::set<std::string> loaded;
  std::set<std::filesystem::path> seen_dirs;
  for (std::size_t level = 0; level < path.size(); ++level) {
    std::error_code ec;
    const auto canonical = std::filesystem::weakly_canonical(path[level].path, ec);
    if (!seen_dirs.insert(ec ? path[level].path : canonical).second) continue;
    warn_if_writable_by_others(path[level]);
    for (const std::filesystem::path& file : plugin_files(path[level].path)) {
      const std::string name = *plugin_name_of(file);
      if (loaded.contains(name)) {
        PluginInfo shadowed;
        shadowed.name = name;
        shadowed.file = file;
        shadowed.level = static_cast<int>(level);
        shadowed.origin = path[level].origin;
        shadowed.shadowed = true;
        out.push_back(std::move(shadowed));
        continue;
      }
      loaded.insert(name);
      auto info = load_plugin(file, registry, static_cast<int>(level), path[level].origin);
      if (info) {
        // The framework's own folders at debug level, every other origin where users see it.
        const bool own = path[level].origin == "build tree" || path[level].origin == "install";
        log_message(own ? LogLevel::debug : LogLevel::info, "plugin '{}' {} from {} ({})",
                    info->name, info->version, file.string(), path[level].origin);
        out.push_back(std::move(*info));
      } else {
        log_warning("{}", info.error().to_string());
        registry.add_broken_plugin(info.error());
        PluginInfo failed;
        failed.name = name;
        failed.file = file;
        failed.level = static_cast<int>(level);
        failed.origin = path[level].origin;
        failed.error = std::move(info.error());
        out.push_back(std::move(failed));
      }
    }
  }
  return out;
}

Status first_error(std::span<const PluginInfo> plugins) {
  for (const PluginInfo& p : plugins) {
    if (p.error) return std::unexpected(*p.error);
  }
  return {};
}

}  // namespace ffmpc::plugin
