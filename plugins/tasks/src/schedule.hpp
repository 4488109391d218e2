#pragma once
// The schedule of the polishing task (section VI): phases that switch cost terms on and off,
// change their weights and references, and switch the contact on, over the run's time. The
// polishing task (polishing.hpp) writes what it says into each node's settings before a solve.
//
// A phase's settings accumulate: each [[task.phase]] starts from the previous one and overrides
// what it names. A phase change takes effect on the whole horizon as soon as the phase's start
// enters it (t + N dt >= start), as the reference implementation did, or, with
// `task.switch = "per_node"`, on each node k from the plan where t + k dt >= start.
// Time-dependent references (force ramp, circle) are evaluated at each node's own time t + k dt.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/task.hpp"
#include "ffmpc/ocp/standard_costs.hpp"

namespace ffmpc::tasks {

enum class PhaseSwitch { whole_horizon, per_node };

// The resolved setting of one cost term in one phase.
struct CostSetting {
  bool active = true;
  double weight = 1.0;           // running nodes, before the node gain
  double terminal_weight = 1.0;  // terminal node
  Eigen::VectorXd axes_weights;  // empty: the term's own
  std::optional<ocp::NodeGain> node_gain;
  // The weight of running node k.
  [[nodiscard]] double running_weight(int k) const;
};

// What the translation cost tracks.
enum class TranslationTarget {
  point,           // task.target
  contact_switch,  // p_s, the contact-frame position at the last anchor reset
  circle,          // p_s + R (1 - cos w(t - t_c), -sin w(t - t_c), 0), t >= t_c
};

struct ForceRamp {
  double from = 0.0;
  double to = 0.0;
  double start = 0.0;  // s, the ramp is `from` before and `to` after `until`
  double until = 0.0;
  [[nodiscard]] double at(double t) const;
};

struct Phase {
  std::string name;
  double start = 0.0;
  bool contact = false;
  bool reset_anchor = false;  // on entry: anchor and p_s = the current contact-frame position
  TranslationTarget translation = TranslationTarget::point;
  ForceRamp force;
  std::vector<CostSetting> costs;  // one per cost term, in Schedule::cost_names() order
};

struct Circle {
  double radius = 0.07;
  double omega = 3.0;
  double start = 3.0;
  static void declare(Declaration<Circle>& d);
};

struct ScheduleSettings {
  PhaseSwitch mode = PhaseSwitch::whole_horizon;
  int horizon = 5;
  double dt = 0.003;
  Eigen::Vector3d target = Eigen::Vector3d(0.65, 0.0, 0.01);
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Circle circle;
};

class Schedule {
 public:
  // Reads `[task]` (switch, target, rotation_rpy, circle) with its `[[task.phase]]` tables; each
  // term starts from its [[cost]] settings (terms[i].configured).
  [[nodiscard]] static Result<Schedule> from_config(const ConfigView& task,
                                                    std::span<const mpc::CostTerm> terms,
                                                    int horizon, double dt);
  // The declaration of those keys.
  [[nodiscard]] static KeyList keys();
  [[nodiscard]] static Result<Schedule> make(ScheduleSettings settings, std::vector<Phase> phases,
                                             std::vector<std::string> cost_names);

  // Before each solve at time t: moves to the phases in effect, resets the anchor when a phase
  // that asks for it enters (p_contact: the contact-frame position of x0). Returns whether the
  // anchor was reset.
  bool begin_plan(double t, const Eigen::Vector3d& p_contact);

  // Node k = 0..N (N: terminal) of the plan begun last.
  [[nodiscard]] const Phase& phase_at_node(int k) const;
  [[nodiscard]] bool contact_at_node(int k) const { return phase_at_node(k).contact; }
  [[nodiscard]] Eigen::Vector3d translation_reference(int k) const;
  [[nodiscard]] double force_reference(int k) const;
  [[nodiscard]] const Eigen::Matrix3d& rotation_reference() const { return settings_.rotation; }
  // Weight of cost i at node k (terminal weight at k = N), 0 when the term is off.
  [[nodiscard]] const CostSetting& cost_at_node(std::size_t i, int k) const;
  [[nodiscard]] double weight_at_node(std::size_t i, int k) const;

  [[nodiscard]] const Eigen::Vector3d& anchor() const { return anchor_; }
  [[nodiscard]] bool anchor_set() const { return anchor_set_; }
  [[nodiscard]] std::span<const Phase> phases() const { return phases_; }
  [[nodiscard]] std::span<const std::string> cost_names() const { return cost_names_; }
  // Index of a cost term, or nullopt.
  [[nodiscard]] std::optional<std::size_t> cost_index(std::string_view name) const;
  [[nodiscard]] const ScheduleSettings& settings() const { return settings_; }
  // Index of the phase in effect at time t (for the last node of a plan at t - N dt in
  // whole-horizon mode).
  [[nodiscard]] std::size_t phase_index_at(double t) const;

 private:
  Schedule(ScheduleSettings settings, std::vector<Phase> phases,
           std::vector<std::string> cost_names);
  [[nodiscard]] double node_time(int k) const { return t_ + k * settings_.dt; }
  [[nodiscard]] Eigen::Vector3d translation_at(const Phase& phase, double t) const;

  ScheduleSettings settings_;
  std::vector<Phase> phases_;
  std::vector<std::string> cost_names_;
  std::vector<bool> entered_;
  std::vector<std::size_t> node_phase_;  // N + 1 entries, phase index per node
  double t_ = 0.0;
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();
  bool anchor_set_ = false;
};

// Rotation matrix of roll-pitch-yaw angles, R = Rz(yaw) Ry(pitch) Rx(roll) (Pinocchio's
// rpyToMatrix).
[[nodiscard]] Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy);

}  // namespace ffmpc::tasks
