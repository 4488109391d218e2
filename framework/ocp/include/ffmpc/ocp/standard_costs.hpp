#pragma once
// The standard cost terms, registered in the plugin Registry under kind "cost" exactly as a
// plugin's would, and the problem-building step that turns one [[cost]] table into a term on
// every node.
//
//   type                    residual
//   joint_configuration     q - q_bar              (eq. 25.1)
//   joint_velocity          v                      (eq. 25.2)
//   torque_regularisation   tau - tau_g(q, lambda) (eq. 25.3)
//   ee_translation          p(q) - p_bar(t)        (eq. 25.4)
//   ee_orientation          log3(R_bar^T R(q))
//   ee_velocity             v_ee(q, v)             (eq. 25.5)
//   contact_force           lambda - lambda_bar(t) (eq. 25.6)
//   control_regularisation  w - tau_g(q, lambda)   (eq. 28)
//   contact_force_rate      lambda_rate            (eq. 29)
//
// Their keys and the node-level keys of every [[cost]] table (CostTermSettings): docs/config.md.
// A task (mpc/task.hpp) starts from these settings and changes them between solves.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/ocp/cost.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::ocp {

void register_standard_costs(plugin::Registry& registry);

// A running node's weight factor min(slope k, cap) (`node_gain`).
struct NodeGain {
  double slope = 0.0;
  double cap = 1.0;
  [[nodiscard]] double at(int k) const;
  static void declare(Declaration<NodeGain>& d);
};

// The node-level keys of one [[cost]] table.
struct CostTermSettings {
  std::string type;
  std::string name;
  bool active = true;
  double weight = 0.0;
  std::optional<double> terminal_weight;  // none: not on the terminal node
  Eigen::VectorXd axes_weights;           // empty: the term's own (ones)
  std::optional<NodeGain> node_gain;
  // The weight of running node k.
  [[nodiscard]] double running_weight(int k) const;
  static void declare(Declaration<CostTermSettings>& d);
};

// Reads the node-level keys of a [[cost]] table (not the term-specific ones).
[[nodiscard]] Result<CostTermSettings> read_cost_term_settings(const ConfigView& table);

// Creates the term of one [[cost]] table with the registered factory of its `type` and adds a
// copy to every running node (and to the terminal node when terminal_weight is given); returns
// the table's node-level settings.
[[nodiscard]] Result<CostTermSettings> add_configured_cost(Problem& problem,
                                                           const ConfigView& table,
                                                           const plugin::Registry& registry,
                                                           const CostContext& context);

}  // namespace ffmpc::ocp
