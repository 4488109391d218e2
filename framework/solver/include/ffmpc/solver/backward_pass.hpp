#pragma once
// BackwardPass: the step strategy of the SQP (sqp.hpp), one of its two extension points (the
// other is LineSearch). From the model of the iterate (SqpIterate::data, gaps) it computes the
// step (dx, du), the multipliers lambda and the gains K, and the KKT residual; it may also hold
// simple constraints that every trial iterate is projected onto. RiccatiBackwardPass is the
// unconstrained step; CsqpSolver's ConstrainedBackwardPass (csqp.hpp) wraps one.
#include <vector>

#include <Eigen/Core>

#include "ffmpc/solver/riccati.hpp"
#include "ffmpc/solver/sqp_iterate.hpp"

namespace ffmpc::solver {

class BackwardPass {
 public:
  virtual ~BackwardPass() = default;
  // The step, multipliers and gains at the iterate's model; false when none could be computed
  // (the regularisation exceeded reg_max).
  virtual bool compute_step(SqpIterate& it) = 0;
  // The KKT residual of the iterate with the multipliers of the last step.
  virtual double kkt(SqpIterate& it) = 0;
  // Maps an iterate onto the set of the nodes' simple constraints (the initial iterate and every
  // trial); the default has none.
  virtual void project(std::vector<Eigen::VectorXd>& /*xs*/,
                       std::vector<Eigen::VectorXd>& /*us*/) const {}
};

// The Riccati recursion with the gaps (sqp.hpp's "back"), mu grown by reg_factor until Q_uu is
// positive definite, the linear rollout of (dx, du) and the multipliers lambda_k = v_k + V_k dx_k.
class RiccatiBackwardPass final : public BackwardPass {
 public:
  explicit RiccatiBackwardPass(const SqpIterate& it);

  bool compute_step(SqpIterate& it) override;
  double kkt(SqpIterate& it) override;

 private:
  bool backward(SqpIterate& it);  // false when Q_uu is not positive definite
  static void rollout(SqpIterate& it);

  // The kernel of one step (fixed-size for the common sizes, riccati.hpp) and its workspaces.
  RiccatiStep riccati_step_;
  RiccatiWorkspace ws_;
  Eigen::VectorXd tmp_x_, tmp_u_;
};

}  // namespace ffmpc::solver
