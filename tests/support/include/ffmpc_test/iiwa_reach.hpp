#pragma once
// The 7-DoF iiwa end-effector reach in free space, the problem of the solver tests and of
// bench_solver: from the study's initial posture at rest, move the `contact` frame to
// (0.65, 0, 0.01), with the study's cost terms (eq. 25.1-25.5 and the tool orientation) and
// weights of the same order.
#include <memory>

#include "ffmpc/ocp/problem.hpp"
#include "ffmpc_test/free_dynamics.hpp"

namespace ffmpc::test {

[[nodiscard]] Eigen::VectorXd iiwa_q0();  // the study's q0 with A7 = 0
[[nodiscard]] ocp::Problem make_iiwa_reach(std::shared_ptr<const multibody::Model> model,
                                           int horizon, double dt);

}  // namespace ffmpc::test
