#pragma once
// CsqpSolver: the SQP of SqpSolver with the nodes' simple constraints (ocp/constraints.hpp:
// bounds on slices of (x, u), a friction cone on a 3D force state), in the manner of
// mim_solvers' CSQP (Jordana et al. 2023, "Stagewise Implementations of Sequential Quadratic
// Programming for Model-Predictive Control"; written from the published description). The outer
// loop (Gauss-Newton model, filter line search, regularisation) is SqpSolver's; what differs:
//
// Step: the QP of one SQP iteration,
//     min  sum_k 1/2 dz_k^T L_zz,k dz_k + L_z,k^T dz_k   s.t. the linearised dynamics and
//          S_k (w_k + dz_k) in C_k   (S_k selects the constrained components of w_k = (x_k, u_k))
// is solved by ADMM (an OSQP-like splitting whose equality-constrained subproblem keeps the
// stagewise structure): with the constrained values c = S w fixed,
//   1. first the unconstrained step (one Riccati pass); if c + S dz is feasible it is the QP's
//      solution (y = 0) and the QP stops there;
//   2. otherwise, from z = proj_C(c + S dz) and the multipliers y of the last QP, repeat
//        dz~  = Riccati step of the QP plus sigma/2 |dz - dz^j|^2 + rho/2 |c + S dz - z + y/rho|^2
//               (extra diagonal sigma + rho S^T S on L_zz, extra linear term on L_z)
//        c~   = c + S dz~,   c^ = a c~ + (1 - a) z   (over-relaxation a)
//        z+   = proj_C(c^ + y / rho),   y+ = y + rho (c^ - z+)
//      until the primal residual |c~ - z+|_inf and the dual residual (the QP's stationarity at
//      (dz~, Riccati multipliers, y+), = |-sigma (dz~ - dz^j) + rho S^T((1-a)(z - c~) + z - z+)|)
//      are below qp_tolerance_abs + qp_tolerance_rel * scale, or qp_max_iterations; rho is
//      rescaled every rho_update_interval iterations by sqrt(relative primal / relative dual
//      residual) when that changes it by more than 5x (OSQP's rule), within [rho_min, rho_max].
// Projection: the initial iterate and every line-search trial are projected onto the
//   constraints (clip the boxes, project onto the cone), so a returned iterate never violates a
//   bound (beyond rounding); the gaps this leaves are closed by the next iterations.
// KKT: max of the stationarity of the Lagrangian with the bound multipliers
//   (L_z + dynamics terms + S^T y), the gaps, the constraint violation and the complementarity
//   (box: min(|y_i|, distance to the bound y_i pushes against); cone: |y^T c|), so a solve with
//   an active bound stops at the tolerance.
//
// Real-time use as SqpSolver: construction allocates every workspace, solve() allocates nothing.
#include <vector>

#include <Eigen/Core>

#include "ffmpc/solver/sqp.hpp"

namespace ffmpc::solver {

struct CsqpOptions {
  int qp_max_iterations = 100;  // ADMM iterations per SQP iteration
  double qp_tolerance_abs = 1e-5;
  double qp_tolerance_rel = 1e-5;
  double rho_init = 0.1;
  double rho_min = 1e-6;
  double rho_max = 1e6;
  double sigma = 1e-6;
  double relaxation = 1.6;  // a in (0, 2)
  int rho_update_interval = 10;
};

class CsqpSolver final : public SqpSolver {
 public:
  // The nodes' constraints are read now (their structure and values are fixed from now on).
  explicit CsqpSolver(ocp::Problem& problem, SqpOptions options = {}, CsqpOptions qp = {});

  [[nodiscard]] const CsqpOptions& qp_options() const { return qp_; }
  // Setup only.
  void set_qp_options(const CsqpOptions& qp);
  // Number of constrained components over the horizon (0: the solver is SqpSolver).
  [[nodiscard]] int constraint_count() const { return rows_total_; }
  // The largest violation of any node's constraints by (xs, us) (0 when feasible).
  [[nodiscard]] double constraint_violation(const std::vector<Eigen::VectorXd>& xs,
                                            const std::vector<Eigen::VectorXd>& us) const;
  [[nodiscard]] double rho() const { return rho_; }

 protected:
  bool compute_step() override;
  double kkt() override;
  void project(std::vector<Eigen::VectorXd>& xs, std::vector<Eigen::VectorXd>& us) const override;

 private:
  // The constrained components of one node: rows index into w = (x, u) (x of the terminal node
  // only); boxes first, then the cone's (x, y, z) rows when there is one.
  struct Rows {
    std::vector<int> index;
    Eigen::VectorXd lower, upper;  // cone rows: -inf, +inf
    int cone = -1;                 // first cone row, or -1
    double mu = 0.0;
    Eigen::VectorXd c, ct, ct_new, chat, z, y, tmp;
    Eigen::VectorXd Lz_saved, diag_saved;  // the node's model before the ADMM terms
    Eigen::VectorXd residual;              // size nz
  };

  void project_rows(const Rows& rows, Eigen::Ref<Eigen::VectorXd> v) const;
  // c (and ct = c + S dz when `with_step`) of every node.
  void gather(bool with_step);
  void save_model();
  void restore_model();
  void augment();
  [[nodiscard]] double row_violation(const Rows& rows, const Eigen::VectorXd& v) const;

  CsqpOptions qp_;
  std::vector<Rows> rows_;  // one per node, terminal last
  int rows_total_ = 0;
  double rho_;
  mutable Eigen::VectorXd values_;  // scratch of the largest row count
};

}  // namespace ffmpc::solver
