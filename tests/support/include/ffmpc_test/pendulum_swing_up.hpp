#pragma once
// The pendulum swing-up of the solver tests: test::PendulumDynamics (dt 0.02 s) from x0 to
// upright (q = pi) over 100 nodes; running cost 1e-2 |tau|^2 + 1e-1 |q - pi|^2, terminal cost
// 1e3 |q - pi|^2 + 1e2 |v|^2. With a torque limit, |tau| <= limit at every running node.
#include <optional>

#include "ffmpc/ocp/problem.hpp"

namespace ffmpc::test {

inline constexpr int pendulum_swing_up_horizon = 100;

[[nodiscard]] ocp::Problem make_pendulum_swing_up(
    const Eigen::VectorXd& x0, std::optional<double> torque_limit = std::nullopt);

}  // namespace ffmpc::test
