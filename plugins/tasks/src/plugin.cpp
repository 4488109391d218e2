// The task plugins: polishing (section VI), force_profile (Experiment 1), trajectory_file.
#include "ffmpc/mpc/task.hpp"
#include "ffmpc/plugin/abi.hpp"
#include "ffmpc/plugin/registry.hpp"
#include "force_profile.hpp"
#include "polishing.hpp"
#include "trajectory_file.hpp"

namespace ffmpc::tasks {
namespace {

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Task>("polishing", make_polishing, polishing_keys());
  registry.add<mpc::Task>("force_profile", make_force_profile, force_profile_keys());
  registry.add<mpc::Task>("trajectory_file", make_trajectory_file, trajectory_file_keys());
}

}  // namespace
}  // namespace ffmpc::tasks

FFMPC_PLUGIN("1.0.0", ffmpc::tasks::register_factories)
