#pragma once
// Assembles the controller of a config (docs/architecture.md, "Assembly"): the formulation of
// [controller] on the robot, the constraints of [controller.constraints], the problem's nodes with
// the cost terms of [[cost]], the task of [task] and the controller's settings. It builds nothing
// of the plant: a controller process needs no plant plugin.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/mpc/task.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/ocp/standard_costs.hpp"
#include "ffmpc/plugin/registry.hpp"
#include "ffmpc/solver/solver.hpp"

namespace ffmpc::mpc {

// `root` is the whole config; `robot` its [robot] (multibody::read_robot).
[[nodiscard]] Result<std::unique_ptr<Controller>> build_controller(
    const ConfigView& root, const plugin::Registry& registry, const multibody::RobotSetup& robot);

// The steps of build_controller, for a caller that assembles the pieces itself (the Python
// Problem and Solver). The problem of [controller] and the [[cost]] tables, without a task and
// a solver: x0 is the robot's q0, v0.
struct ProblemParts {
  std::unique_ptr<Formulation> formulation;
  ocp::Problem problem;
  std::vector<ocp::CostTermSettings> costs;  // each [[cost]] table's node-level settings
  ControllerSettings settings;
};
[[nodiscard]] Result<ProblemParts> build_problem(const ConfigView& controller,
                                                 std::span<const ConfigView> costs,
                                                 const plugin::Registry& registry,
                                                 const multibody::RobotSetup& robot);
// The task of [task] on the parts' problem.
[[nodiscard]] Result<std::unique_ptr<Task>> build_task(const ConfigView& task,
                                                       const ProblemParts& parts,
                                                       const multibody::RobotSetup& robot,
                                                       const plugin::Registry& registry);
// The solver `name` of the registry on `problem`, with its keys of `controller`.
[[nodiscard]] Result<std::unique_ptr<solver::Solver>> build_solver(
    const std::string& name, ocp::Problem& problem, const ConfigView& controller,
    const plugin::Registry& registry);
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
