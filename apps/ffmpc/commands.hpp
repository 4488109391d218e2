#pragma once
// The `ffmpc` command is assembled from self-registering pieces, so that each subcommand lives in
// its own file and nobody edits a shared list:
//
//   // apps/ffmpc/run.cpp
//   namespace {
//   void add_run_command(CLI::App& app, ffmpc::app::Context& ctx) {
//     auto* cmd = app.add_subcommand("run", "Run one closed-loop experiment");
//     auto opts = std::make_shared<RunOptions>();
//     ffmpc::app::add_config_argument(*cmd, opts->config);
//     ffmpc::app::add_set_option(*cmd, opts->overrides);
//     ffmpc::app::add_out_option(*cmd, opts->out);
//     cmd->callback([&ctx, opts] { ctx.exit_code = run(*opts, ctx); });
//   }
//   const ffmpc::app::CommandRegistration registration{30, add_run_command};
//   }  // namespace
//
// Likewise a ValidatorRegistration adds a check of config sections to `ffmpc check` (and to every
// command that calls open_checked_session), and a BuiltinsRegistration adds built-in factories
// (e.g. the standard cost terms) to every session's Registry.

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::app {

// Shared by the subcommands of one invocation.
struct Context {
  int exit_code = 0;  // set by the subcommand that ran: 0 ok, 1 runtime failure, 2 bad input
};

using AddCommand = void (*)(CLI::App& app, Context& ctx);
// Subcommands appear in `ffmpc --help` by increasing `order` (plugins 10, check 20, run 30,
// study 40, inspect 50, plot 60).
struct CommandRegistration {
  CommandRegistration(int order, AddCommand add);
};

// Validates the config sections it owns: reads them (which marks their keys as read) and returns
// the first error. The best validator is the code that later builds the real objects, called
// without running anything.
struct ConfigValidator {
  std::string name;                   // for messages: "controller"
  std::vector<std::string> sections;  // top-level keys it reads: {"controller", "cost", "task"}
  std::function<Status(const ConfigView& root, const plugin::Registry& registry)> check;
};
struct ValidatorRegistration {
  explicit ValidatorRegistration(ConfigValidator validator);
};

// Adds built-in factories to a Registry (before any plugin is loaded, so built-ins come first).
using RegisterBuiltins = void (*)(plugin::Registry& registry);
struct BuiltinsRegistration {
  explicit BuiltinsRegistration(RegisterBuiltins add);
};

// The top-level sections of the config schema (docs/architecture.md, "Config").
[[nodiscard]] std::span<const std::string_view> config_sections();

// --- Helpers for subcommands ------------------------------------------------------------------

// What ffmpc ships, `relative` to share/ffmpc of the install (e.g. "scripts/plot_run.py",
// "configs"), else to the first parent folder that holds it (the source tree of a build folder),
// looked for above the program's folder, then above the file this code is linked into (the
// Python package's module); nullopt when none has it.
[[nodiscard]] std::optional<std::filesystem::path> find_shipped(
    const std::filesystem::path& relative);
// The names of the shipped configs (find_shipped "configs": NAME of each NAME.toml), sorted.
[[nodiscard]] std::vector<std::string> shipped_config_names();
// A CONFIG argument: an existing file, else the shipped config NAME or NAME.toml (find_shipped
// "configs"); anything else is refused, listing the shipped configs.
[[nodiscard]] Result<std::filesystem::path> resolve_config(const std::string& name);
// Positional CONFIG argument, resolved by resolve_config (a failure is exit code 2).
void add_config_argument(CLI::App& cmd, std::string& config);
// The same for an option that takes a config (`ffmpc study CONFIG`).
[[nodiscard]] CLI::Validator config_validator();
// Repeatable `--set key.path=value`.
void add_set_option(CLI::App& cmd, std::vector<std::string>& overrides);
// `--out DIR`; see output_directory().
void add_out_option(CLI::App& cmd, std::string& out);
// `out` when given, else `runs/<config name>-<UTC time>/`, e.g. runs/polishing-20261214T040501Z.
[[nodiscard]] std::filesystem::path output_directory(const std::string& out,
                                                     const std::filesystem::path& config);
// Creates the result folder `out` with the folder `inside` in it (when not empty); the error
// names `out`.
[[nodiscard]] Status create_result_folder(const std::filesystem::path& out,
                                          const std::filesystem::path& inside = {});
// The result folder of a command that runs one experiment: output_directory(out, config_path),
// created, with config.toml in it (`config` as run, overrides applied).
[[nodiscard]] Result<std::filesystem::path> create_run_folder(
    const std::string& out, const std::filesystem::path& config_path, const Config& config);

struct Session {
  Config config;
  plugin::Registry registry;
  std::vector<plugin::SearchDirectory> search_path;
  std::vector<plugin::PluginInfo> plugins;
};

// The built-ins and the plugins of the default search path and, when `config` is not empty, of
// its `[plugins] paths`, building nothing (`ffmpc plugins`, `ffmpc config-reference`). A plugin
// that fails to load is in `plugins` with its error.
struct Plugins {
  plugin::Registry registry;
  std::vector<plugin::SearchDirectory> search_path;
  std::vector<plugin::PluginInfo> plugins;
};
[[nodiscard]] Result<Plugins> open_plugins(const std::filesystem::path& config);

// Loads the config, applies the overrides, registers the built-ins and loads the plugins of the
// default search path and of `[plugins] paths`. Any failure is refused (input errors exit 2),
// except a plugin that fails to load: a warning, and an error only if the config needs it.
[[nodiscard]] Result<Session> open_session(const std::filesystem::path& config,
                                           std::span<const std::string> overrides);
// The same for a config already parsed, its overrides applied (e.g. a study's snapshot of one).
[[nodiscard]] Result<Session> open_session(Config config);
// Runs every registered validator, then reports keys nobody read. Returns every error found.
[[nodiscard]] std::vector<Error> validate(const Session& session);
// The same for another config with a session's plugins (e.g. each sweep point of a study).
[[nodiscard]] std::vector<Error> validate(const Config& config, const plugin::Registry& registry);
// For a command that checks its config by building only its part of it (`ffmpc controller`,
// `ffmpc plant`: the other process builds and checks the rest): prints the keys nobody read in
// the tables that were read, and returns their exit code (0 when there are none).
[[nodiscard]] int report_unread_keys(const Session& session);
// open_session() + validate(): what a command that runs something calls first. Prints the errors
// and returns their exit code, or the session.
[[nodiscard]] std::expected<Session, int> open_checked_session(
    const std::filesystem::path& config, std::span<const std::string> overrides);
// `annotate` may add context to each error before it is printed (e.g. where a study wrote an
// override).
[[nodiscard]] std::expected<Session, int> open_checked_session(
    Config config, const std::function<Error(Error)>& annotate = {});

// Prints `error` to stderr; returns its exit code.
int report(const Error& error);
// Prints an error message of the command (one or more lines) to stderr: report()'s, and a study's
// failed runs.
void report_message(std::string_view message);
// Collects every message report_message prints while it lives, from any thread, so that a caller
// can pass them on (ffmpc.study raises them). One at a time.
class ReportCapture {
 public:
  ReportCapture();
  ~ReportCapture();
  ReportCapture(const ReportCapture&) = delete;
  ReportCapture& operator=(const ReportCapture&) = delete;
  [[nodiscard]] std::vector<std::string> messages() const;

 private:
  friend void report_message(std::string_view message);
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

}  // namespace ffmpc::app
