#include "ffmpc/mpc/build_controller.hpp"

#include "ffmpc/mpc/constraints.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/mpc/task.hpp"
#include "ffmpc/ocp/action.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/ocp/standard_costs.hpp"
#include "ffmpc/solver/solver.hpp"

namespace ffmpc::mpc {

namespace {

// The keys of [controller] that shape the problem. Every node is allocated before anything runs:
// a bound on the horizon keeps a typo from eating memory.
struct ProblemKeys {
  std::string formulation;
  int horizon = 5;
  double dt = 0.003;
  static void declare(Declaration<ProblemKeys>& d) {
    d.key("formulation", &ProblemKeys::formulation)
        .required()
        .doc("the formulation: a registry entry of kind formulation");
    d.key("horizon", &ProblemKeys::horizon).bounds(in(1, 1000)).doc("N, the nodes of the horizon");
    d.key("dt", &ProblemKeys::dt).bounds(positive()).unit("s").doc("Δt, the step between nodes");
  }
};

// [task] `plugin`; the task reads the other keys.
struct TaskKeys {
  std::string plugin;
  static void declare(Declaration<TaskKeys>& d) {
    d.key("plugin", &TaskKeys::plugin).required().doc("the task: a registry entry of kind task");
  }
};

}  // namespace

KeyList controller_keys() {
  KeyList out = keys<ProblemKeys>();
  for (KeyInfo& k : controller_settings_keys()) out.push_back(std::move(k));
  return out;
}

KeyList task_keys() {
  return keys<TaskKeys>();
}

Result<ProblemParts> build_problem(const ConfigView& controller, std::span<const ConfigView> costs,
                                   const plugin::Registry& registry,
                                   const multibody::RobotSetup& robot) {
  // [controller]: the formulation and the solver's name.
  auto settings = read_controller_settings(controller);
  if (!settings) return std::unexpected(settings.error());
  const ProblemKeys keys = FFMPC_TRY(parse<ProblemKeys>(controller));
  const FormulationContext context{robot.model, robot.contact_frame, keys.dt, settings->rate_hz,
                                   std::cref(registry)};
  auto formulation = registry.create<Formulation>(keys.formulation, context, controller);
  if (!formulation)
    return std::unexpected(controller.locate(std::move(formulation.error()), "formulation"));

  Eigen::VectorXd x0 = Eigen::VectorXd::Zero((*formulation)->nx());
  x0.head(robot.q0.size()) = robot.q0;
  x0.segment(robot.q0.size(), robot.v0.size()) = robot.v0;
  // [controller.constraints]: the same on every node (the solver drops what a node cannot have).
  auto constraints = read_constraints(controller, **formulation);
  if (!constraints) return std::unexpected(constraints.error());
  ocp::Action running((*formulation)->dynamics(), false);
  auto terminal = std::make_unique<ocp::Action>((*formulation)->dynamics(), true);
  if (auto s = running.set_constraints(*constraints); !s) return std::unexpected(s.error());
  if (auto s = terminal->set_constraints(*constraints); !s) return std::unexpected(s.error());
  auto problem = ocp::Problem::make(x0, running, keys.horizon, std::move(terminal));
  if (!problem) return std::unexpected(problem.error());
  const ocp::CostContext cost_context{robot.model, (*formulation)->dynamics()->signal_layout(),
                                      robot.contact_frame, robot.q0};
  std::vector<ocp::CostTermSettings> cost_settings;
  for (const ConfigView& view : costs) {
    auto added = ocp::add_configured_cost(*problem, view, registry, cost_context);
    if (!added) return std::unexpected(added.error());
    cost_settings.push_back(std::move(*added));
  }
  return ProblemParts{std::move(*formulation), std::move(*problem), std::move(cost_settings),
                      std::move(*settings)};
}

Result<std::unique_ptr<Task>> build_task(const ConfigView& task, const ProblemParts& parts,
                                         const multibody::RobotSetup& robot,
                                         const plugin::Registry& registry) {
  // The task plugin drives the cost terms by their names.
  const TaskKeys keys = FFMPC_TRY(parse<TaskKeys>(task));
  auto context = make_task_context(parts.problem, parts.costs, robot.model, robot.contact_frame);
  if (!context) return std::unexpected(context.error());
  auto made = registry.create<Task>(keys.plugin, task, *context);
  if (!made) return std::unexpected(task.locate(std::move(made.error()), "plugin"));
  return made;
}

Result<std::unique_ptr<solver::Solver>> build_solver(const std::string& name, ocp::Problem& problem,
                                                     const ConfigView& controller,
                                                     const plugin::Registry& registry) {
  auto made = registry.create<solver::Solver>(name, problem, controller);
  if (!made) return std::unexpected(controller.locate(std::move(made.error()), "solver"));
  return made;
}

Result<std::unique_ptr<Controller>> build_controller(const ConfigView& root,
                                                     const plugin::Registry& registry,
                                                     const multibody::RobotSetup& robot) {
  auto cv = root.table("controller");
  if (!cv) return std::unexpected(cv.error());
  auto cost_views = root.tables("cost");
  if (!cost_views) return std::unexpected(cost_views.error());
  auto parts = build_problem(*cv, *cost_views, registry, robot);
  if (!parts) return std::unexpected(parts.error());
  auto tv = root.table("task");
  if (!tv) return std::unexpected(tv.error());
  auto task = build_task(*tv, *parts, robot, registry);
  if (!task) return std::unexpected(task.error());
  const ConfigView& controller = *cv;
  const std::string solver = parts->settings.solver;
  const Controller::SolverMaker make_solver = [&](ocp::Problem& p) {
    return build_solver(solver, p, controller, registry);
  };
  return Controller::make(std::move(parts->formulation), std::move(parts->problem),
                          std::move(*task), std::move(parts->settings), make_solver);
}

Result<ControllerOutline> read_controller_outline(const ConfigView& root) {
  auto cv = root.table("controller");
  if (!cv) return std::unexpected(cv.error());
  for (const std::string& key : cv->keys()) cv->ignore(key);
  ControllerOutline out;
  out.formulation = FFMPC_TRY(parse<ProblemKeys>(*cv)).formulation;
  auto settings = read_controller_settings(*cv);
  if (!settings) return std::unexpected(settings.error());
  out.rate_hz = settings->rate_hz;
  return out;
}

}  // namespace ffmpc::mpc
