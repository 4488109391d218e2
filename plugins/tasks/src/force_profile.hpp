#pragma once
// The force_profile task (the paper's Experiment 1, Fig. 4): hold the end effector at a pose and
// track a normal-force signal, piecewise constant or piecewise linear. The contact is on where the
// reference is positive (e.g. forces = [0, 30, ...]: a free approach until t_1). Its keys of
// [task]: docs/config.md.
#include <memory>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/task.hpp"

namespace ffmpc::tasks {

[[nodiscard]] Result<std::unique_ptr<mpc::Task>> make_force_profile(
    const ConfigView& task, const mpc::TaskContext& context);
[[nodiscard]] KeyList force_profile_keys();

}  // namespace ffmpc::tasks
