#pragma once
// NodeConstraints: the simple inequality constraints of one shooting node, on signals that are
// slices of the node's (x, u) (selection signals, ocp/signals.hpp), so that they stay stagewise:
//   - boxes      lower <= s <= upper per component (-inf / +inf where a side is free), e.g. the
//                joint torque limits on tau (u of classical and force_feedback, a state block of
//                torque_feedback) and lambda_z >= 0 on the force state of force_feedback;
//   - a friction cone on a 3D contact force (lambda a state block, axes x, y, z):
//                mu * lambda_z >= ||(lambda_x, lambda_y)||.
// solver::CsqpSolver enforces them (solver::SqpSolver ignores them: the controller refuses that
// combination). A state constraint binds x_1..x_N only: x_0 is the measured initial state.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/error.hpp"
#include "ffmpc/ocp/signals.hpp"

namespace ffmpc::ocp {

struct SignalBound {
  Signal signal = Signal::tau;
  Eigen::VectorXd lower;  // size dim(signal)
  Eigen::VectorXd upper;
};

struct FrictionCone {
  double mu = 0.0;  // > 0
};

struct NodeConstraints {
  std::vector<SignalBound> bounds;
  std::optional<FrictionCone> friction_cone;

  [[nodiscard]] bool empty() const { return bounds.empty() && !friction_cone; }
  // Fails, naming the signal, when a bound's signal is absent or not a selection of (x, u), its
  // sizes are not dim(signal), a lower bound exceeds its upper bound or is NaN, or the cone's
  // lambda is not a 3D selection or mu is not positive.
  [[nodiscard]] Status check(const SignalLayout& layout) const;
};

}  // namespace ffmpc::ocp
