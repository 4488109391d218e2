#pragma once
// Problem: the NLP of eq. (2): the initial state x0 (eq. 2b), N running Actions and a terminal
// Action, all on the same Dynamics state space (same nx, nu).
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/error.hpp"
#include "ffmpc/ocp/action.hpp"

namespace ffmpc::ocp {

class Problem {
 public:
  // Fails when the nodes do not share nx and nu, a node's terminal flag is wrong, or x0 has the
  // wrong size.
  [[nodiscard]] static Result<Problem> make(Eigen::VectorXd x0,
                                            std::vector<std::unique_ptr<Action>> running,
                                            std::unique_ptr<Action> terminal);
  // N running copies of `running` (fresh copies of its cost terms) and the terminal node.
  [[nodiscard]] static Result<Problem> make(Eigen::VectorXd x0, const Action& running, int horizon,
                                            std::unique_ptr<Action> terminal);

  [[nodiscard]] int horizon() const { return static_cast<int>(running_.size()); }
  [[nodiscard]] int nx() const { return terminal_->dynamics().nx(); }
  [[nodiscard]] int ndx() const { return terminal_->ndx(); }
  [[nodiscard]] int nu() const { return terminal_->nu(); }
  [[nodiscard]] const Eigen::VectorXd& x0() const { return x0_; }
  void set_x0(const Eigen::Ref<const Eigen::VectorXd>& x0);
  // Whether any node has simple constraints (a solver that cannot enforce them refuses them).
  [[nodiscard]] bool has_constraints() const;

  [[nodiscard]] Action& running(int k) { return *running_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const Action& running(int k) const {
    return *running_[static_cast<std::size_t>(k)];
  }
  [[nodiscard]] Action& terminal() { return *terminal_; }
  [[nodiscard]] const Action& terminal() const { return *terminal_; }

 private:
  Problem(Eigen::VectorXd x0, std::vector<std::unique_ptr<Action>> running,
          std::unique_ptr<Action> terminal);

  Eigen::VectorXd x0_;
  std::vector<std::unique_ptr<Action>> running_;
  std::unique_ptr<Action> terminal_;
};

}  // namespace ffmpc::ocp
