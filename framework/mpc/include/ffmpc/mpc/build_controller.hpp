#pragma once
// Assembles the controller of a config (docs/architecture.md, "Assembly"): the formulation of
// [controller] on the robot, the constraints of [controller.constraints], the problem's nodes with
// the cost terms of [[cost]], the task of [task] and the controller's settings. It builds nothing
// of the plant: a controller process needs no plant plugin.
#include <memory>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::mpc {

// `root` is the whole config; `robot` its [robot] (multibody::read_robot).
[[nodiscard]] Result<std::unique_ptr<Controller>> build_controller(
    const ConfigView& root, const plugin::Registry& registry, const multibody::RobotSetup& robot);

}  // namespace ffmpc::mpc
