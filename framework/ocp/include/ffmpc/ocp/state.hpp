#pragma once
// State: the state space of one formulation (docs/architecture.md "One MPC node").
//
// Conventions every formulation follows (the solver and the cost terms rely on them):
// - x = (q, v, then either tau or lambda or nothing), blocks in that order, each contiguous:
//     classical        x = (q, v)          nx = nq + nv
//     torque_feedback  x = (q, v, tau)     nx = nq + nv + nv
//     force_feedback   x = (q, v, lambda)  nx = nq + nv + nc   (nc = 1 or 3)
// - The robot has revolute (and prismatic) joints only, no quaternions: q is Euclidean, so the
//   tangent space equals the state space (ndx == nx), x1 ⊖ x0 = x1 - x0 and x ⊕ dx = x + dx. The
//   solver uses plain vector arithmetic on x.
#include <Eigen/Core>

namespace ffmpc::ocp {

struct StateLayout {
  int nq = 0;       // joint positions
  int nv = 0;       // joint velocities (== nq here)
  int ntau = 0;     // joint torques held in the state (torque_feedback: nv, else 0)
  int nlambda = 0;  // contact forces held in the state (force_feedback: nc, else 0)
};

class State {
 public:
  explicit State(StateLayout layout);
  virtual ~State() = default;

  [[nodiscard]] const StateLayout& layout() const { return layout_; }
  [[nodiscard]] int nx() const { return layout_.nq + layout_.nv + layout_.ntau + layout_.nlambda; }
  [[nodiscard]] int ndx() const { return nx(); }
  [[nodiscard]] int nq() const { return layout_.nq; }
  [[nodiscard]] int nv() const { return layout_.nv; }
  [[nodiscard]] int q_offset() const { return 0; }
  [[nodiscard]] int v_offset() const { return layout_.nq; }
  [[nodiscard]] int tau_offset() const { return layout_.nq + layout_.nv; }
  [[nodiscard]] int lambda_offset() const { return layout_.nq + layout_.nv + layout_.ntau; }

  // How a measurement fills the state. The default copies each block the layout has from the
  // matching measured signal (an absent block's argument is ignored, and may be empty). A
  // formulation overrides it when its state is not a plain copy of measured signals.
  virtual void fill(const Eigen::Ref<const Eigen::VectorXd>& q,
                    const Eigen::Ref<const Eigen::VectorXd>& v,
                    const Eigen::Ref<const Eigen::VectorXd>& tau,
                    const Eigen::Ref<const Eigen::VectorXd>& lambda,
                    Eigen::Ref<Eigen::VectorXd> x) const;

 private:
  StateLayout layout_;
};

}  // namespace ffmpc::ocp
