#pragma once
// Assembles the controller of a config (docs/architecture.md, "Assembly"): the formulation of
// [controller] on the robot, the constraints of [controller.constraints], the problem's nodes with
// the cost terms of [[cost]], the task of [task] and the controller's settings. It builds nothing
// of the plant: a controller process needs no plant plugin.
#include <memory>
#include <string>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::mpc {

// `root` is the whole config; `robot` its [robot] (multibody::read_robot).
[[nodiscard]] Result<std::unique_ptr<Controller>> build_controller(
    const ConfigView& root, const plugin::Registry& registry, const multibody::RobotSetup& robot);
// The declarations of the keys it reads itself: [controller]'s (with controller_settings_keys())
// and [task]'s.
[[nodiscard]] KeyList controller_keys();
[[nodiscard]] KeyList task_keys();

// What the other side of a split run knows of the controller without building it: [controller]'s
// formulation (the name a summary reports) and its settings' rate_hz, read as data. The other
// keys of [controller] count as read: the process that builds the controller checks them.
struct ControllerOutline {
  std::string formulation;
  double rate_hz = ControllerSettings{}.rate_hz;
};
[[nodiscard]] Result<ControllerOutline> read_controller_outline(const ConfigView& root);

}  // namespace ffmpc::mpc
