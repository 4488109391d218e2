// Shared machinery of the subcommands: self-registration lists, common options, sessions.
#include <dlfcn.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "ffmpc/core/atomic_file.hpp"
#include "ffmpc/core/log.hpp"
#include "registrations.hpp"

namespace ffmpc::app {

// Function-local statics: registrations run during static initialisation, in any file order.
std::vector<std::pair<int, AddCommand>>& registered_commands() {
  static std::vector<std::pair<int, AddCommand>> commands;
  return commands;
}
std::vector<ConfigValidator>& registered_validators() {
  static std::vector<ConfigValidator> validators;
  return validators;
}
std::vector<RegisterBuiltins>& registered_builtins() {
  static std::vector<RegisterBuiltins> builtins;
  return builtins;
}

CommandRegistration::CommandRegistration(int order, AddCommand add) {
  registered_commands().emplace_back(order, add);
}
ValidatorRegistration::ValidatorRegistration(ConfigValidator validator) {
  registered_validators().push_back(std::move(validator));
}
BuiltinsRegistration::BuiltinsRegistration(RegisterBuiltins add) {
  registered_builtins().push_back(add);
}

std::span<const std::string_view> config_sections() {
  static constexpr std::array<std::string_view, 9> sections{
      "plugins", "robot", "controller", "cost", "task", "plant", "metrics", "study", "transport"};
  return sections;
}

std::optional<std::filesystem::path> find_shipped(const std::filesystem::path& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // From the program (bin/ffmpc) and from the file this code is in (the program again, or the
  // Python package's module in lib/python3.x/dist-packages/ffmpc/), each ancestor folder's
  // share/ffmpc (an install), then the ancestor itself (the source tree above a build folder).
  std::vector<fs::path> origins;
  if (const fs::path exe = fs::read_symlink("/proc/self/exe", ec); !ec) {
    origins.push_back(exe.parent_path());
  }
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&find_shipped), &info) != 0 && info.dli_fname) {
    if (const fs::path self = fs::canonical(info.dli_fname, ec); !ec) {
      origins.push_back(self.parent_path());
    }
  }
  for (const fs::path& origin : origins) {
    for (fs::path dir = origin; !dir.empty(); dir = dir.parent_path()) {
      const fs::path installed = dir / "share/ffmpc" / relative;
      if (fs::exists(installed, ec)) return installed;
      if (const fs::path candidate = dir / relative; fs::exists(candidate, ec)) return candidate;
      if (dir == dir.root_path()) break;
    }
  }
  return std::nullopt;
}

std::vector<std::string> shipped_config_names() {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  const auto shipped = find_shipped("configs");
  if (!shipped) return names;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(*shipped, ec)) {
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

Result<std::filesystem::path> resolve_config(const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file(name, ec)) return fs::path(name);
  const auto shipped = find_shipped("configs");
  if (shipped && !name.empty() && fs::path(name).filename() == fs::path(name)) {
    for (const fs::path& candidate : {*shipped / name, *shipped / (name + ".toml")}) {
      if (fs::is_regular_file(candidate, ec)) return candidate;
    }
  }
  const std::vector<std::string> names = shipped_config_names();
  return fail(ErrorKind::not_found,
              shipped ? fmt::format("'{}' is neither a file nor a shipped config ({}): {}", name,
                                    shipped->string(), fmt::join(names, ", "))
                      : fmt::format("'{}' is not a file (and no shipped configs were found beside "
                                    "this ffmpc)",
                                    name));
}

CLI::Validator config_validator() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        auto path = resolve_config(value);
        if (!path) return path.error().message();
        value = path->string();
        return {};
      },
      "CONFIG");
}

void add_config_argument(CLI::App& cmd, std::string& config) {
  cmd.add_option("CONFIG", config,
                 "Experiment config (TOML): a file, or the name of a shipped config, e.g. "
                 "polishing_force_feedback")
      ->required()
      ->transform(config_validator());
}

void add_set_option(CLI::App& cmd, std::vector<std::string>& overrides) {
  cmd.add_option("--set", overrides,
                 "Override a config value: --set controller.horizon=10, --set 'study.seeds=[1,2]' "
                 "(TOML values; repeatable). Keys nothing reads are refused.")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

void add_out_option(CLI::App& cmd, std::string& out) {
  cmd.add_option("--out", out, "Result folder (default: runs/<config name>-<UTC time>/)")
      ->type_name("DIR");
}

std::filesystem::path output_directory(const std::string& out,
                                       const std::filesystem::path& config) {
  if (!out.empty()) return out;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> stamp{};
  std::strftime(stamp.data(), stamp.size(), "%Y%m%dT%H%M%SZ", &utc);
  return std::filesystem::path("runs") / (config.stem().string() + "-" + stamp.data());
}

Status create_result_folder(const std::filesystem::path& out, const std::filesystem::path& inside) {
  std::error_code ec;
  std::filesystem::create_directories(out / inside, ec);
  if (ec) {
    return fail(ErrorKind::io, fmt::format("cannot create the result folder '{}': {}", out.string(),
                                           ec.message()));
  }
  return {};
}

Result<std::filesystem::path> create_run_folder(const std::string& out,
                                                const std::filesystem::path& config_path,
                                                const Config& config) {
  std::filesystem::path folder = output_directory(out, config_path);
  if (auto s = create_result_folder(folder); !s) return std::unexpected(std::move(s.error()));
  if (auto s = write_file_atomically(folder / "config.toml", config.to_toml()); !s) {
    return std::unexpected(std::move(s.error()));
  }
  return folder;
}

namespace {
std::atomic<ReportCapture*> active_capture{nullptr};
}  // namespace

ReportCapture::ReportCapture() {
  active_capture = this;
}

ReportCapture::~ReportCapture() {
  active_capture = nullptr;
}

std::vector<std::string> ReportCapture::messages() const {
  const std::lock_guard lock(mutex_);
  return messages_;
}

void report_message(std::string_view message) {
  const std::string text = std::string(message) + "\n";
  std::fwrite(text.data(), 1, text.size(), stderr);
  if (ReportCapture* capture = active_capture.load()) {
    const std::lock_guard lock(capture->mutex_);
    capture->messages_.emplace_back(message);
  }
}

int report(const Error& error) {
  report_message(error.to_string());
  return error.exit_code();
}

Result<Session> open_session(const std::filesystem::path& config,
                             std::span<const std::string> overrides) {
  auto loaded = Config::load(config);
  if (!loaded) return std::unexpected(std::move(loaded.error()));
  if (auto s = loaded->apply_overrides(overrides); !s) return std::unexpected(std::move(s.error()));
  return open_session(std::move(*loaded));
}

namespace {

// Registers the built-ins, then loads the plugins of the default search path and, when `config`
// is given, of its `[plugins] paths`. A plugin that fails to load is a warning (logged by the
// loader): it becomes an error only when a config asks for a name that nobody registered.
Status load_builtins_and_plugins(plugin::Registry& registry,
                                 std::vector<plugin::SearchDirectory>& search_path,
                                 std::vector<plugin::PluginInfo>& plugins,
                                 const std::optional<ConfigView>& config) {
  for (RegisterBuiltins add : registered_builtins()) add(registry);
  if (auto errors = registry.take_errors(); !errors.empty()) {
    return std::unexpected(std::move(errors.front()));
  }
  search_path = plugin::default_search_path();
  if (config) {
    auto extra = plugin::config_search_path(*config);
    if (!extra) return std::unexpected(std::move(extra.error()));
    search_path.insert(search_path.end(), extra->begin(), extra->end());
  }
  plugins = plugin::load_plugins(search_path, registry);
  return {};
}

}  // namespace

Result<Session> open_session(Config config) {
  Session session{std::move(config), {}, {}, {}};
  if (Status s = load_builtins_and_plugins(session.registry, session.search_path, session.plugins,
                                           session.config.root());
      !s) {
    return std::unexpected(std::move(s.error()));
  }
  return session;
}

Result<Plugins> open_plugins(const std::filesystem::path& config) {
  std::optional<Config> loaded;
  if (!config.empty()) {
    auto c = Config::load(config);
    if (!c) return std::unexpected(std::move(c.error()));
    loaded = std::move(*c);
  }
  Plugins p;
  if (Status s = load_builtins_and_plugins(
          p.registry, p.search_path, p.plugins,
          loaded ? std::optional<ConfigView>(loaded->root()) : std::nullopt);
      !s) {
    return std::unexpected(std::move(s.error()));
  }
  return p;
}

namespace {

// Keys nobody read, the top-level sections counting as read (a section nobody opened is left to
// whoever builds it).
std::vector<Error> unread_keys(const Config& config) {
  const ConfigView root = config.root();
  for (std::string_view section : config_sections()) root.ignore(section);
  return config.unknown_keys();
}

}  // namespace

std::vector<Error> validate(const Session& session) {
  return validate(session.config, session.registry);
}

std::vector<Error> validate(const Config& config, const plugin::Registry& registry) {
  const ConfigView root = config.root();
  std::vector<Error> errors;
  std::vector<std::string> covered{"plugins"};  // read by open_session
  for (const ConfigValidator& v : registered_validators()) {
    covered.insert(covered.end(), v.sections.begin(), v.sections.end());
    if (auto s = v.check(root, registry); !s) {
      errors.push_back(std::move(s.error()).note(fmt::format("while checking {}", v.name)));
    }
  }
  // Unread keys are only meaningful once every validator has read its sections to the end.
  if (!errors.empty()) return errors;
  for (std::string_view section : config_sections()) {
    const bool checked = std::find(covered.begin(), covered.end(), section) != covered.end();
    if (!checked && root.has(section)) {
      log_warning("{}: [{}] is not checked: no validator for it is registered yet",
                  config.file().string(), section);
    }
  }
  return unread_keys(config);
}

int report_unread_keys(const Session& session) {
  int code = 0;
  for (const Error& e : unread_keys(session.config)) code = std::max(code, report(e));
  return code;
}

namespace {

std::expected<Session, int> checked(Result<Session> session,
                                    const std::function<Error(Error)>& annotate = {}) {
  const auto annotated = [&](Error e) { return annotate ? annotate(std::move(e)) : std::move(e); };
  if (!session) return std::unexpected(report(annotated(std::move(session.error()))));
  std::vector<Error> errors = validate(*session);
  if (!errors.empty()) {
    int code = 0;
    for (Error& e : errors) code = std::max(code, report(annotated(std::move(e))));
    return std::unexpected(code);
  }
  return std::move(*session);
}

}  // namespace

std::expected<Session, int> open_checked_session(const std::filesystem::path& config,
                                                 std::span<const std::string> overrides) {
  return checked(open_session(config, overrides));
}

std::expected<Session, int> open_checked_session(Config config,
                                                 const std::function<Error(Error)>& annotate) {
  return checked(open_session(std::move(config)), annotate);
}

}  // namespace ffmpc::app
