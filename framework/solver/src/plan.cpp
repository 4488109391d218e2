#include "ffmpc/solver/plan.hpp"

#include <cassert>

namespace ffmpc::solver {

Plan::Plan(int horizon, int nx, int ndx, int nu, double dt)
    : xs(static_cast<std::size_t>(horizon) + 1, Eigen::VectorXd::Zero(nx)),
      us(static_cast<std::size_t>(horizon), Eigen::VectorXd::Zero(nu)),
      K(static_cast<std::size_t>(horizon), Eigen::MatrixXd::Zero(nu, ndx)),
      dt(static_cast<std::size_t>(horizon), dt) {
  assert(horizon >= 1 && dt > 0.0);
}

}  // namespace ffmpc::solver
