#pragma once
// Action: one shooting node of the NLP (eq. 2): the discrete dynamics (a shared Dynamics), the
// node's weighted Cost terms (each its own copy, switchable), and the node's contact mode.
// calc gives l_k and f_k(x, u); calc_diff the Gauss-Newton quadratic model of l_k and F_x, F_u.
// A running node's cost is multiplied by dt, a terminal node's is not (docs/architecture.md
// "One MPC node").
// The terminal node is evaluated at u = 0 and only its cost's x-derivatives are used: its
// calc_diff asks the Dynamics for what its active terms read (Dynamics::calc_diff_terminal with
// the union of their Cost::derivative_needs), so its F_x, F_u are not computed. A node may carry
// simple constraints (bounds, a friction cone) for the constrained solver.
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/error.hpp"
#include "ffmpc/ocp/constraints.hpp"
#include "ffmpc/ocp/cost.hpp"
#include "ffmpc/ocp/dynamics.hpp"

namespace ffmpc::ocp {

struct ActionData {
  ActionData() = default;
  ActionData(const ActionData&) = delete;
  ActionData& operator=(const ActionData&) = delete;

  std::unique_ptr<DynamicsData> dynamics;
  std::vector<std::unique_ptr<CostData>> costs;  // one per term, same order as the Action's
  double cost = 0.0;                             // l_k (dt included for running nodes)
  // Gauss-Newton model of l_k over z = (dx, du): gradient Lz and Hessian Lzz.
  Eigen::VectorXd Lz;
  Eigen::MatrixXd Lzz;
  Eigen::VectorXd u_terminal;  // zeros, the u of a terminal node
  // The (x, u) of the last calc (u_terminal for a terminal node), for calc_diff's check.
  Eigen::VectorXd x_calc;
  Eigen::VectorXd u_calc;
  bool calc_done = false;
  // Where `dynamics` was evaluated (the Action alone writes it): the (x, u) and contact mode of
  // its last calc, and whether calc_diff followed there (`needs`: the full derivatives, or what
  // a terminal node asked for). Action::calc and calc_diff evaluate the Dynamics only at another
  // point (it is a function of (x, u) and the mode: the values would be the same), so dynamics
  // data that move with the iterate (swap_dynamics, SqpSolver::shift) are not evaluated again.
  struct DynamicsPoint {
    Eigen::VectorXd x, u;
    ContactMode contact;
    bool calc = false;
    bool diff = false;
    DerivativeNeeds needs;
  };
  DynamicsPoint dynamics_point;

  // Exchanges the dynamics data, with their point, with `other` (a data of a node with the same
  // Dynamics). The costs of both must then be evaluated again (calc_done is cleared).
  void swap_dynamics(ActionData& other) {
    dynamics.swap(other.dynamics);
    DynamicsPoint& a = dynamics_point;
    DynamicsPoint& b = other.dynamics_point;
    a.x.swap(b.x);
    a.u.swap(b.u);
    std::swap(a.contact, b.contact);
    std::swap(a.calc, b.calc);
    std::swap(a.diff, b.diff);
    std::swap(a.needs, b.needs);
    calc_done = other.calc_done = false;
  }

  [[nodiscard]] const Eigen::VectorXd& xnext() const { return dynamics->xnext; }
  [[nodiscard]] const Eigen::MatrixXd& Fx() const { return dynamics->Fx; }
  [[nodiscard]] const Eigen::MatrixXd& Fu() const { return dynamics->Fu; }
  [[nodiscard]] const Signals& signals() const { return dynamics->signals; }
};

class Action {
 public:
  Action(std::shared_ptr<const Dynamics> dynamics, bool terminal);
  Action(const Action&) = delete;
  Action& operator=(const Action&) = delete;

  [[nodiscard]] const Dynamics& dynamics() const { return *dynamics_; }
  [[nodiscard]] const std::shared_ptr<const Dynamics>& dynamics_ptr() const { return dynamics_; }
  [[nodiscard]] bool terminal() const { return terminal_; }
  [[nodiscard]] int ndx() const { return dynamics_->ndx(); }
  [[nodiscard]] int nu() const { return dynamics_->nu(); }
  // The factor of this node's costs: dt for a running node, 1 for the terminal one.
  [[nodiscard]] double cost_scale() const { return terminal_ ? 1.0 : dynamics_->dt(); }

  // Setup only (before make_data): adds a term under a name unique in this node. Fails when the
  // name is taken or the term's signals are missing from the dynamics' layout.
  [[nodiscard]] Result<Cost*> add_cost(std::string name, std::unique_ptr<Cost> cost);
  [[nodiscard]] std::size_t cost_count() const { return costs_.size(); }
  [[nodiscard]] Cost& cost(std::size_t i) { return *costs_[i].cost; }
  [[nodiscard]] const Cost& cost(std::size_t i) const { return *costs_[i].cost; }
  [[nodiscard]] const std::string& cost_name(std::size_t i) const { return costs_[i].name; }
  // nullptr when no term has that name.
  [[nodiscard]] Cost* find_cost(std::string_view name);
  [[nodiscard]] const Cost* find_cost(std::string_view name) const;

  // Setup only: the node's simple constraints (ocp/constraints.hpp); fails when they do not fit
  // the dynamics' signal layout.
  [[nodiscard]] Status set_constraints(NodeConstraints constraints);
  [[nodiscard]] const NodeConstraints& constraints() const { return constraints_; }

  [[nodiscard]] ContactMode& contact() { return contact_; }
  [[nodiscard]] const ContactMode& contact() const { return contact_; }

  [[nodiscard]] std::unique_ptr<ActionData> make_data() const;
  // l_k and f(x, u). For a terminal node u is ignored (pass an empty vector).
  void calc(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const;
  // Lz, Lzz, Fx, Fu at (x, u) (a terminal node: Lz, Lzz only, see above). The contract
  // (Crocoddyl's): calc_diff follows calc at the same (x, u) on the same data, and reuses what calc
  // computed there: the forward dynamics, the kinematics and the cost residuals
  // (Dynamics::calc_diff and Cost::calc_diff rely on it). The solvers honour it (their calc_diff
  // runs at the iterate whose calc was the last one on each node). Called at another point than the
  // last calc's, it runs calc there first (a comparison of 2 vectors, so that a caller who forgets
  // gets the right derivatives, only slower); calling it twice after one calc gives the same
  // result.
  void calc_diff(ActionData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& u) const;

  // A copy with its own copies of the cost terms, sharing the dynamics.
  [[nodiscard]] std::unique_ptr<Action> clone(bool terminal) const;

 private:
  struct NamedCost {
    std::string name;
    std::unique_ptr<Cost> cost;
  };
  std::shared_ptr<const Dynamics> dynamics_;
  bool terminal_;
  std::vector<NamedCost> costs_;
  ContactMode contact_;
  NodeConstraints constraints_;
};

}  // namespace ffmpc::ocp
