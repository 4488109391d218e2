#pragma once
// The polishing task of the paper's simulation study (section VI), `[task] plugin = "polishing"`:
// reach a table point, raise the translation weights, switch the contact on with the anchor at
// the current position and ramp the normal force up, then draw a circle (schedule.hpp has the
// phases). It drives the weights of every [[cost]] term and the references of three of them,
// named by translation_cost (reference size 3: the end-effector position, world), rotation_cost
// (size 9: the tool's rotation matrix, column-major) and force_cost (size 1 or 3: the contact
// force, its last axis normal). Its keys of [task]: docs/config.md.
#include <memory>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/task.hpp"

namespace ffmpc::tasks {

[[nodiscard]] Result<std::unique_ptr<mpc::Task>> make_polishing(const ConfigView& task,
                                                                const mpc::TaskContext& context);
[[nodiscard]] KeyList polishing_keys();

}  // namespace ffmpc::tasks
