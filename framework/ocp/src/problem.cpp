#include "ffmpc/ocp/problem.hpp"

#include <cassert>
#include <string>

namespace ffmpc::ocp {

Problem::Problem(Eigen::VectorXd x0, std::vector<std::unique_ptr<Action>> running,
                 std::unique_ptr<Action> terminal)
    : x0_(std::move(x0)), running_(std::move(running)), terminal_(std::move(terminal)) {}

Result<Problem> Problem::make(Eigen::VectorXd x0, std::vector<std::unique_ptr<Action>> running,
                              std::unique_ptr<Action> terminal) {
  if (terminal == nullptr || !terminal->terminal()) {
    return fail(ErrorKind::invalid_argument, "the problem needs a terminal action");
  }
  const int nx = terminal->dynamics().nx();
  const int nu = terminal->nu();
  if (x0.size() != nx) {
    return fail(ErrorKind::invalid_argument, "x0 has size " + std::to_string(x0.size()) +
                                                 ", the state has nx = " + std::to_string(nx));
  }
  for (std::size_t k = 0; k < running.size(); ++k) {
    const Action* a = running[k].get();
    if (a == nullptr || a->terminal()) {
      return fail(ErrorKind::invalid_argument,
                  "running node " + std::to_string(k) + " is missing or marked terminal");
    }
    if (a->dynamics().nx() != nx || a->nu() != nu) {
      return fail(ErrorKind::invalid_argument, "running node " + std::to_string(k) +
                                                   " has a state or control size different from "
                                                   "the terminal node's");
    }
  }
  return Problem(std::move(x0), std::move(running), std::move(terminal));
}

Result<Problem> Problem::make(Eigen::VectorXd x0, const Action& running, int horizon,
                              std::unique_ptr<Action> terminal) {
  if (horizon < 1) {
    return fail(ErrorKind::invalid_argument,
                "the horizon must have at least one node, got " + std::to_string(horizon));
  }
  std::vector<std::unique_ptr<Action>> nodes;
  nodes.reserve(static_cast<std::size_t>(horizon));
  for (int k = 0; k < horizon; ++k) nodes.push_back(running.clone(false));
  return make(std::move(x0), std::move(nodes), std::move(terminal));
}

void Problem::set_x0(const Eigen::Ref<const Eigen::VectorXd>& x0) {
  assert(x0.size() == x0_.size());
  x0_ = x0;
}

bool Problem::has_constraints() const {
  for (const auto& node : running_) {
    if (!node->constraints().empty()) return true;
  }
  return !terminal_->constraints().empty();
}

}  // namespace ffmpc::ocp
