#pragma once
// What a plan predicts at its nodes k = 0..N, in the formulation-independent terms of the node
// signals (docs/architecture.md "One MPC node"), so that every formulation, a user's included,
// has it without code of its own:
//   time_k    the plan's start time + dt[0] + .. + dt[k-1] (s)
//   p_k       the contact frame's origin at q_k, world axes (m)
//   lambda_k  the λ signal on the contact's axes in world axes: the force the environment applies
//             on the robot (a Measurement's convention, +z when pressing down on a table); zero
//             where the node's contact is inactive or the formulation has no force signal
//   q_k       the joint positions of x_k
// λ_k is what the formulation's Dynamics computes at (x_k, u_k) (a force state, the rigid
// contact's KKT dual of eq. 5b, torque_feedback's eq. 10b); the terminal node, which has no
// control, is evaluated with u_{N-1} held.
#include <memory>

#include <Eigen/Core>

#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/ocp/dynamics.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/plan.hpp"

namespace ffmpc::mpc {

class PlanPrediction {
 public:
  // Sized for plans of `horizon` nodes of `formulation` (which must outlive it).
  PlanPrediction(const Formulation& formulation, int horizon);

  // Fills every node from `plan` and the contact modes of `problem`'s nodes (those the plan was
  // solved with). Runs in the real-time loop: allocates nothing.
  void evaluate(const solver::Plan& plan, const ocp::Problem& problem);

  [[nodiscard]] int nodes() const { return static_cast<int>(times_.size()); }  // N + 1
  [[nodiscard]] const Eigen::VectorXd& times() const { return times_; }
  [[nodiscard]] const Eigen::Matrix3Xd& positions() const { return positions_; }
  [[nodiscard]] const Eigen::Matrix3Xd& forces() const { return forces_; }
  [[nodiscard]] const Eigen::MatrixXd& q() const { return q_; }  // nq x (N + 1)

 private:
  const Formulation* formulation_;
  std::unique_ptr<ocp::DynamicsData> dynamics_;
  Eigen::VectorXd times_;
  Eigen::Matrix3Xd positions_, forces_;
  Eigen::MatrixXd q_;
};

}  // namespace ffmpc::mpc
