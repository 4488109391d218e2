#pragma once
// State: the state space of one formulation, the manifold the solver works on
// (docs/architecture.md "State").
//
// Conventions every formulation follows (the cost terms rely on them):
// - x = (q, v, then either tau or lambda or nothing), blocks in that order, each contiguous:
//     classical        x = (q, v)          nx = nq + nv
//     torque_feedback  x = (q, v, tau)     nx = nq + nv + nv
//     force_feedback   x = (q, v, lambda)  nx = nq + nv + nc   (nc = 1 or 3)
// - The solver moves on the state space only through integrate (x ⊕ dx) and difference
//   (x1 ⊖ x0), with tangent vectors dx of size ndx (which may differ from nx), and their Jacobians.
//   The default is Euclidean (ndx == nx, x ⊕ dx = x + dx, x1 ⊖ x0 = x1 - x0): the robots have
//   revolute and prismatic joints only. A state with another geometry (a quaternion, an angle
//   stored as (cos, sin)) overrides the four of them and passes its ndx to the constructor.
#include <Eigen/Core>

namespace ffmpc::ocp {

struct StateLayout {
  int nq = 0;       // joint positions
  int nv = 0;       // joint velocities (== nq here)
  int ntau = 0;     // joint torques held in the state (torque_feedback: nv, else 0)
  int nlambda = 0;  // contact forces held in the state (force_feedback: nc, else 0)
};

// Which argument a Jacobian is taken with respect to.
enum class Argument { first, second };

class State {
 public:
  // Euclidean: ndx == nx.
  explicit State(StateLayout layout);
  // A manifold of tangent size ndx.
  State(StateLayout layout, int ndx);
  virtual ~State() = default;

  [[nodiscard]] const StateLayout& layout() const { return layout_; }
  [[nodiscard]] int nx() const { return layout_.nq + layout_.nv + layout_.ntau + layout_.nlambda; }
  [[nodiscard]] int ndx() const { return ndx_; }
  [[nodiscard]] int nq() const { return layout_.nq; }
  [[nodiscard]] int nv() const { return layout_.nv; }
  [[nodiscard]] int q_offset() const { return 0; }
  [[nodiscard]] int v_offset() const { return layout_.nq; }
  [[nodiscard]] int tau_offset() const { return layout_.nq + layout_.nv; }
  [[nodiscard]] int lambda_offset() const { return layout_.nq + layout_.nv + layout_.ntau; }

  // out = x ⊕ dx (x, out of size nx, dx of size ndx; out may alias x).
  virtual void integrate(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& dx,
                         Eigen::Ref<Eigen::VectorXd> out) const;
  // out = x1 ⊖ x0, the tangent vector at x0 with x0 ⊕ (x1 ⊖ x0) = x1 (size ndx).
  virtual void difference(const Eigen::Ref<const Eigen::VectorXd>& x0,
                          const Eigen::Ref<const Eigen::VectorXd>& x1,
                          Eigen::Ref<Eigen::VectorXd> out) const;
  // J = d(x ⊕ dx)/dx (first) or d(x ⊕ dx)/d(dx) (second), ndx x ndx, in tangent coordinates.
  virtual void integrate_jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& dx,
                                  Eigen::Ref<Eigen::MatrixXd> J, Argument wrt) const;
  // J = d(x1 ⊖ x0)/dx0 (first) or d(x1 ⊖ x0)/dx1 (second), ndx x ndx, in tangent coordinates.
  virtual void difference_jacobian(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                   const Eigen::Ref<const Eigen::VectorXd>& x1,
                                   Eigen::Ref<Eigen::MatrixXd> J, Argument wrt) const;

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
  int ndx_;
};

}  // namespace ffmpc::ocp
