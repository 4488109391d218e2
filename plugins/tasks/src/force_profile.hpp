#pragma once
// The force_profile task (the paper's Experiment 1, Fig. 4): hold the end effector at a pose and
// track a normal-force signal, piecewise constant or piecewise linear. Keys of [task]:
//   plugin        = "force_profile"
//   position      = [x, y, z]        the end-effector position held (world, m)
//   rotation_rpy  = [r, p, y]        the tool orientation held (default [pi, 0, pi]: pointing down)
//   times         = [t_0, t_1, ...]  s, strictly increasing
//   forces        = [f_0, f_1, ...]  N, one per time: f_0 before t_0, the last one after
//   interpolation = "step" | "linear"  (default "step": a square signal)
//   contact_axes_weights, translation_cost, rotation_cost, force_cost: tracking.hpp
// The contact is on where the reference is positive (e.g. forces = [0, 30, ...]: a free approach
// until t_1).
#include <memory>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/mpc/task.hpp"

namespace ffmpc::tasks {

[[nodiscard]] Result<std::unique_ptr<mpc::Task>> make_force_profile(
    const ConfigView& task, const mpc::TaskContext& context);

}  // namespace ffmpc::tasks
