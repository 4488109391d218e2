// Fuzz target: a config's text through what `ffmpc check` and `ffmpc run` do before running
// anything: the TOML parse, [plugins], every registered validator (the experiment built without
// running: robot, controller, plant; the study; the transport) and the unknown-key check, with the
// session's registry of the built-ins and the plugins of the build tree. The text is parsed as if
// it were configs/fuzz.toml, so that the configs' relative paths resolve.
#include <string>
#include <string_view>

#include "commands.hpp"
#include "ffmpc/core/log.hpp"
#include "fuzz_target.hpp"

namespace {

const ffmpc::plugin::Registry* registry = nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // The validators' warnings would print once per input.
  ffmpc::set_log_level(ffmpc::LogLevel::error);
  // The session of an empty config: the built-ins and the default search path's plugins, loaded
  // once (plugins are never unloaded).
  auto empty = ffmpc::Config::parse("", FFMPC_FUZZ_CONFIG);
  if (!empty) ffmpc::fuzz::violated("an empty config does not parse");
  static auto session = ffmpc::app::open_session(std::move(*empty));
  if (!session) ffmpc::fuzz::violated(session.error().to_string().c_str());
  registry = &session->registry;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto config = ffmpc::Config::parse(text, FFMPC_FUZZ_CONFIG);
  if (!config) {
    ffmpc::fuzz::refused(config.error().to_string());
    return 0;
  }
  // open_session reads [plugins] too; the folders it names are not loaded here (a plugin cannot
  // be unloaded, and the loader is not this target).
  if (auto paths = ffmpc::plugin::config_search_path(config->root()); !paths) {
    ffmpc::fuzz::refused(paths.error().to_string());
    return 0;
  }
  for (const ffmpc::Error& e : ffmpc::app::validate(*config, *registry))
    ffmpc::fuzz::refused(e.to_string());
  return 0;
}
