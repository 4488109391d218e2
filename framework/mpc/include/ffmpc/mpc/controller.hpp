#pragma once
// Controller: the MPC loop of the study (section VI) around one Formulation, one Problem, one
// Solver (solver/solver.hpp, chosen by name from the registry) and one Task (task.hpp).
//   - before every solve the task writes each node's settings (contact, cost weights,
//     references), which the controller applies to the nodes as they are;
//   - observe() every plant measurement; plan() re-solves from x0 = the mean of the
//     measurements since the last plan (the reference's anti-aliasing) or the newest one;
//   - before the run, start() solves once with up to `offline_iterations` iterations, the
//     contact and the `offline_disable` cost terms (by default the task's choice) off, from a
//     guess at x0 and u = tau_g(q0);
//   - each plan warm-starts from the previous solution shifted by one node;
//   - every solve produces a solver::Plan; the plan in force (commanded_plan(): the newest good
//     plan, or a fallback's) is what the command, the feedback law and the logs read;
//   - command() gives the torque between plans: the formulation's command held (u0* for
//     classical and force_feedback, eq. 15 for torque_feedback), or, with Command::riccati, u0*
//     corrected at the plant rate by the first node's Riccati gain, u0* + K0 (x_hat ⊖ x0*);
//   - a plan is good when the solve did not fail and its controls, gains, cost and KKT residual
//     are finite. After a bad plan the command comes from the last good plan (fallback: the
//     formulation's command on that plan shifted by the time elapsed since it was solved,
//     interpolated between nodes, with the good plan's gains) and the next solve warm-starts from
//     that shifted plan, not from the failed iterate; after `max_bad_plans` bad plans in a row the
//     controller asks for a safe hold (the plant applies its safe torque). A good plan ends either.
// Nothing here reads a clock: a run is deterministic; the caller times plan() if it wants to.
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/mpc/task.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/plan.hpp"
#include "ffmpc/solver/solver.hpp"

namespace ffmpc::mpc {

enum class CommandMode { hold, riccati };
enum class InitialStateFilter { average, newest };
// Where the newest command comes from (the class comment).
enum class PlanStatus { good, fallback, safe_hold };
[[nodiscard]] std::string_view to_string(PlanStatus status);

struct ControllerSettings {
  double rate_hz = 500.0;
  std::string solver = "sqp";  // the registry's name of the solver
  CommandMode command = CommandMode::hold;
  InitialStateFilter x0 = InitialStateFilter::average;
  int offline_iterations = 100;
  // Cost terms off in the offline solve, by name; none given: Task::offline_disabled().
  std::optional<std::vector<std::string>> offline_disable;
  int max_bad_plans = 3;  // consecutive bad plans before a safe hold
};

// Reads the settings' keys of [controller] (the solver's factory reads its own keys, the
// formulation its own, read_constraints the constraints'); controller_settings_keys() declares
// them.
[[nodiscard]] Result<ControllerSettings> read_controller_settings(const ConfigView& controller);
[[nodiscard]] KeyList controller_settings_keys();

// The nodes of a problem as its task sets them before each solve: the Controller's steps, for a
// caller that solves the problem itself too (the Python Problem). Holds the problem's cost terms
// by CostHandle; the formulation, problem and task must outlive it at the same addresses.
class TaskNodes {
 public:
  // `offline_disable`: the cost terms (names) off in the offline solve; none: the task's choice.
  [[nodiscard]] static Result<TaskNodes> make(
      const Formulation& formulation, ocp::Problem& problem, Task& task,
      const std::optional<std::vector<std::string>>& offline_disable);

  // Before a solve at time t from measurement m: x0 from m under node 0's contact mode, the
  // task's plan at (t, m) applied to every node, then x0 under node 0's new mode, which becomes
  // the problem's x0.
  void prepare(double t, const Measurement& m);
  // The offline solve's nodes, after prepare(0, m): every contact off, the offline terms off, x0
  // from m again.
  void prepare_offline(const Measurement& m);
  // The problem's x0 as prepare() set it.
  [[nodiscard]] const Eigen::VectorXd& x0() const { return x0_; }
  // What the task wrote last (node 0's references for logs and metrics).
  [[nodiscard]] const TaskPlan& plan() const { return plan_; }

 private:
  TaskNodes(const Formulation& formulation, ocp::Problem& problem, Task& task);

  const Formulation* formulation_;
  ocp::Problem* problem_;
  Task* task_;
  std::unique_ptr<FormulationData> data_;
  TaskPlan plan_;
  // costs_[k][i]: node k's term of CostHandle i, or nullptr.
  std::vector<std::vector<ocp::Cost*>> costs_;
  std::vector<ocp::Cost*> offline_off_;  // every node's terms disabled for the offline solve
  Eigen::VectorXd x0_;
};

class Controller {
  // Construction goes through make() only: the key's type is private.
  struct Key {
    explicit Key() = default;
  };

 public:
  // Makes the solver on the controller's problem (e.g. a registry's factory of kind "solver").
  using SolverMaker = std::function<Result<std::unique_ptr<solver::Solver>>(ocp::Problem&)>;
  // `task` was made with make_task_context(problem, ...) (its CostHandles index the problem's
  // terms).
  [[nodiscard]] static Result<std::unique_ptr<Controller>> make(
      std::unique_ptr<Formulation> formulation, ocp::Problem problem, std::unique_ptr<Task> task,
      ControllerSettings settings, const SolverMaker& make_solver);
  Controller(Key, std::unique_ptr<Formulation> formulation, ocp::Problem problem,
             std::unique_ptr<Task> task, ControllerSettings settings);
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // The offline solve at t = 0 from measurement m (also the first observed sample).
  const solver::SolveReport& start(const Measurement& m);
  // One plant-rate sample for the next plan's x0.
  void observe(const Measurement& m);
  // Re-plans at time t (see the header comment); returns the solver's report.
  const solver::SolveReport& plan(double t);
  // The torque command for one plant cycle (size nv); `newest` is the newest measurement (used
  // by the Riccati correction only). In a safe hold it is 0: the plant applies its safe torque.
  void command(const Measurement& newest, Eigen::Ref<Eigen::VectorXd> tau);

  [[nodiscard]] const Formulation& formulation() const { return *formulation_; }
  [[nodiscard]] const ControllerSettings& settings() const { return settings_; }
  [[nodiscard]] const solver::Solver& solver() const { return *solver_; }
  [[nodiscard]] const ocp::Problem& problem() const { return problem_; }
  // Node 0's references of the last plan as the task reported them (end-effector position, world
  // axes; normal force, N), for logs and metrics.
  [[nodiscard]] const Eigen::Vector3d& translation_reference() const {
    return nodes_->plan().translation_reference;
  }
  [[nodiscard]] double force_reference() const { return nodes_->plan().force_reference; }
  [[nodiscard]] int plans() const { return plans_; }
  // The newest plan's command before any Riccati correction (u0* for classical and
  // force_feedback, eq. 15 for torque_feedback): what command() holds between plans.
  [[nodiscard]] const Eigen::VectorXd& planned_command() const { return tau_plan_; }
  // The plan in force: the newest good plan, or on a fallback the last good plan shifted to now
  // (its start_time the fallback's time); in a safe hold, the last one in force.
  [[nodiscard]] const solver::Plan& commanded_plan() const { return *commanded_; }
  // The Riccati law of that command, u = planned_command() + K (x_hat ⊖ x_ref): the commanded
  // plan's K_0 and x_0.
  [[nodiscard]] const Eigen::MatrixXd& feedback_gain() const { return commanded_->K[0]; }
  [[nodiscard]] const Eigen::VectorXd& feedback_reference() const { return commanded_->xs[0]; }
  // The newest plan's status (good after start() unless the offline solve was bad).
  [[nodiscard]] PlanStatus status() const { return status_; }
  [[nodiscard]] int bad_plans() const { return bad_plans_; }  // over the run

 private:
  // The measurement of the next plan from the averaged (or newest) samples.
  void update_x0();
  // The solver's iterate at rest at x0 with u = tau_g(q0) (through shifted_).
  void set_rest_guess();
  // After a solve at time t: keeps a good plan, or falls back on the last good one.
  void conclude(const solver::SolveReport& report, double t);
  [[nodiscard]] bool is_good(const solver::SolveReport& report) const;
  // shifted_: the last good plan advanced to time t.
  void shift_good_plan(double t);
  void store_command(const solver::Plan& plan);

  std::unique_ptr<Formulation> formulation_;
  std::unique_ptr<FormulationData> data_;
  ocp::Problem problem_;
  std::unique_ptr<Task> task_;
  std::optional<TaskNodes> nodes_;  // made by make() on problem_ and task_
  ControllerSettings settings_;
  std::unique_ptr<solver::Solver> solver_;
  int max_iterations_ = 0;  // the solver's, restored after the offline solve
  // Anti-aliasing sums since the last plan, and the newest sample.
  Eigen::VectorXd sum_q_, sum_v_, sum_tau_, last_q_, last_v_, last_tau_;
  Eigen::Vector3d sum_force_ = Eigen::Vector3d::Zero(), last_force_ = Eigen::Vector3d::Zero();
  int samples_ = 0;
  Eigen::VectorXd x_hat_, tau_plan_, dx_;
  Eigen::VectorXd plan_q_, plan_v_, plan_tau_;
  Eigen::Vector3d plan_force_ = Eigen::Vector3d::Zero();
  int plans_ = 0;
  // The last good plan, the shifted copy a fallback commands from, and which is in force.
  solver::Plan good_, shifted_;
  const solver::Plan* commanded_ = &good_;
  bool has_good_ = false;
  PlanStatus status_ = PlanStatus::good;
  int bad_streak_ = 0;
  int bad_plans_ = 0;
};

}  // namespace ffmpc::mpc
