#pragma once
// Task: what the robot should do over a run, as a plugin (`[task] plugin = "..."`, plugin kind
// "task"; docs/architecture.md "Tasks"). Before every solve the Controller hands the task the
// time and x0's measurement; the task writes, for each node k = 0..N (N: terminal), the node's
// contact mode and anchor and, for each cost term, its activity, weight, axes weights and
// reference. The controller then applies every field to every node without knowing any term.
//
// A task names cost terms by their [[cost]] names; the factory resolves the names it uses to
// CostHandles once (TaskContext::find: a name the problem lacks is an error naming the key), and
// update() indexes the plan with them. update() runs in the real-time loop: it allocates nothing.
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/ocp/standard_costs.hpp"

namespace ffmpc::mpc {

// A cost term of the problem, resolved from its name (an index into TaskContext::terms and into
// each node of a TaskPlan).
class CostHandle {
 public:
  explicit constexpr CostHandle(std::size_t index) : index_(index) {}
  [[nodiscard]] constexpr std::size_t index() const { return index_; }
  friend constexpr bool operator==(CostHandle, CostHandle) = default;

 private:
  std::size_t index_;
};

// One cost term as a task sees it.
struct CostTerm {
  std::string name;                  // its [[cost]] name
  Eigen::Index nr = 0;               // residual size: the size of its axes weights
  Eigen::Index reference_size = 0;   // 0: the term has no reference
  bool on_terminal = false;          // whether the terminal node carries it
  ocp::CostTermSettings configured;  // its [[cost]] node-level keys
};

// What a task's factory knows besides its [task] table.
struct TaskContext {
  int horizon = 0;  // N
  double dt = 0.0;  // node step (s): node k of a plan at t is at t + k dt
  std::vector<CostTerm> terms;
  std::shared_ptr<const multibody::Model> model;  // the robot (locked joints removed)
  multibody::FrameId contact_frame{};             // [robot] contact_frame: the end effector

  // The term called `name`, which `view`'s key `key` gave; an error at that key (with a "did you
  // mean") when the problem has no such term.
  [[nodiscard]] Result<CostHandle> find(std::string_view name, const ConfigView& view,
                                        std::string_view key) const;
  [[nodiscard]] const CostTerm& term(CostHandle h) const { return terms[h.index()]; }
};

// The names of a problem's cost terms in CostHandle order: first appearance over the nodes
// (running 0..N-1, then the terminal node).
[[nodiscard]] std::vector<std::string> cost_term_names(const ocp::Problem& problem);

// The cost terms of a problem, in order of first appearance over the nodes (running 0..N-1, then
// the terminal node), with the [[cost]] settings of each by name (`configured`: one per term).
[[nodiscard]] Result<TaskContext> make_task_context(
    const ocp::Problem& problem, std::span<const ocp::CostTermSettings> configured,
    std::shared_ptr<const multibody::Model> model, multibody::FrameId contact_frame);

// One cost term's setting at one node. The weight is the node's own (a task that applies a node
// gain writes weight * min(slope k, cap)); a running node's cost is multiplied by dt, the
// terminal node's is not.
struct TermSetting {
  bool active = true;
  double weight = 0.0;
  Eigen::VectorXd axes_weights;  // size CostTerm::nr
  Eigen::VectorXd reference;     // size CostTerm::reference_size
};

struct NodeSetting {
  ocp::ContactMode contact;        // active, and the anchor (world, eq. 16)
  std::vector<TermSetting> terms;  // by CostHandle
};

// What the task writes before each solve: one NodeSetting per node, sized once. It starts as the
// problem's nodes were built (the [[cost]] settings, contact off), and keeps what the task wrote
// last; a task writes only what it changes.
class TaskPlan {
 public:
  explicit TaskPlan(const ocp::Problem& problem);

  [[nodiscard]] int horizon() const { return static_cast<int>(nodes_.size()) - 1; }
  [[nodiscard]] NodeSetting& node(int k) { return nodes_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const NodeSetting& node(int k) const { return nodes_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] TermSetting& term(int k, CostHandle h) { return node(k).terms[h.index()]; }

  // Node 0's end-effector position reference (world) and normal-force reference (N), for logs
  // and metrics.
  Eigen::Vector3d translation_reference = Eigen::Vector3d::Zero();
  double force_reference = 0.0;

 private:
  std::vector<NodeSetting> nodes_;
};

// What a task may read at each solve.
struct TaskInput {
  double t = 0.0;                    // time of node 0 (s)
  const Measurement& x0;             // the measurement the solve starts from
  Eigen::Vector3d contact_position;  // of the contact frame at x0's q (world)
};

class Task {
 public:
  static constexpr std::string_view plugin_kind = "task";
  static constexpr std::string_view config_table = "task";
  // `task` is the config's [task] table (the factory reads every key it accepts).
  using Factory =
      std::function<Result<std::unique_ptr<Task>>(const ConfigView& task, const TaskContext&)>;

  virtual ~Task() = default;
  // Before every solve, t non-decreasing; first at t = 0 before the offline solve. Fills `plan`;
  // allocates nothing.
  virtual void update(const TaskInput& input, TaskPlan& plan) = 0;
  // The terms the offline solve before the run turns off, unless [controller] offline_disable
  // names them (e.g. the terms whose references only make sense once the task has begun).
  [[nodiscard]] virtual std::span<const CostHandle> offline_disabled() const { return {}; }
};

}  // namespace ffmpc::mpc
