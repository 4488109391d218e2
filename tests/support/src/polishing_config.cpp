#include "ffmpc_test/polishing_config.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

#include "ffmpc/ocp/standard_costs.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "ffmpc/solver/solver.hpp"

namespace ffmpc::test {

plugin::Registry project_registry() {
  plugin::Registry registry;
  ocp::register_standard_costs(registry);
  solver::register_standard_solvers(registry);
  const auto plugins = plugin::load_plugins(plugin::default_search_path(), registry);
  const Status loaded = plugin::first_error(plugins);
  EXPECT_TRUE(loaded) << (loaded ? "" : loaded.error().to_string());
  return registry;
}

LoadedConfig load_polishing(const std::string& formulation,
                            const std::vector<std::string>& overrides) {
  auto config = Config::load("configs/polishing_" + formulation + ".toml");
  if (!config) {
    // No test can go on without the config (and a Config cannot be made up).
    std::cerr << config.error().to_string() << "\n";
    std::abort();
  }
  const Status applied = config->apply_overrides(overrides);
  EXPECT_TRUE(applied) << (applied ? "" : applied.error().to_string());
  return {std::move(*config), project_registry()};
}

}  // namespace ffmpc::test
