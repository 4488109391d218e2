#pragma once
// The configs users run, opened as `ffmpc run` opens them (tests run from the source root): a
// Registry with the built-in cost terms and the build tree's plugins, and
// configs/polishing_<formulation>.toml with `--set`-style overrides. A failure to load either is
// a test failure.
#include <string>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::test {

[[nodiscard]] plugin::Registry project_registry();

struct LoadedConfig {
  Config config;
  plugin::Registry registry;  // project_registry()
};

[[nodiscard]] LoadedConfig load_polishing(const std::string& formulation,
                                          const std::vector<std::string>& overrides);

}  // namespace ffmpc::test
