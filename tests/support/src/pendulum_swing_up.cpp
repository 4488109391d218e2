#include "ffmpc_test/pendulum_swing_up.hpp"

#include <memory>
#include <numbers>

#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc_test/linear_dynamics.hpp"
#include "value_or_abort.hpp"

namespace ffmpc::test {

namespace {

std::unique_ptr<ocp::Cost> regularisation(ocp::Signal signal, double weight,
                                          std::optional<double> reference = std::nullopt) {
  auto cost = std::make_unique<ocp::SignalRegularisation>(signal, 1);
  cost->set_weight(weight);
  if (reference) cost->set_reference(Eigen::VectorXd::Constant(1, *reference));
  return cost;
}

}  // namespace

ocp::Problem make_pendulum_swing_up(const Eigen::VectorXd& x0, std::optional<double> torque_limit) {
  auto dynamics = std::make_shared<PendulumDynamics>(0.02);
  constexpr double upright = std::numbers::pi;
  ocp::Action running(dynamics, false);
  value_or_abort(running.add_cost("tau", regularisation(ocp::Signal::tau, 1e-2)));
  value_or_abort(running.add_cost("q", regularisation(ocp::Signal::q, 1e-1, upright)));
  if (torque_limit) {
    ocp::NodeConstraints limits;
    limits.bounds.push_back({ocp::Signal::tau, Eigen::VectorXd::Constant(1, -*torque_limit),
                             Eigen::VectorXd::Constant(1, *torque_limit)});
    value_or_abort(running.set_constraints(limits));
  }
  auto terminal = std::make_unique<ocp::Action>(dynamics, true);
  value_or_abort(terminal->add_cost("q", regularisation(ocp::Signal::q, 1e3, upright)));
  value_or_abort(terminal->add_cost("v", regularisation(ocp::Signal::v, 1e2)));
  return value_or_abort(
      ocp::Problem::make(x0, running, pendulum_swing_up_horizon, std::move(terminal)));
}

}  // namespace ffmpc::test
