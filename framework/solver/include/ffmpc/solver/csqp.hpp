#pragma once
// CsqpSolver: the SQP of SqpSolver with the nodes' simple constraints (ocp/constraints.hpp:
// bounds on slices of (x, u), a friction cone on a 3D force state), in the manner of
// mim_solvers' CSQP (Jordana et al. 2023, "Stagewise Implementations of Sequential Quadratic
// Programming for Model-Predictive Control"; written from the published description). The outer
// loop (Gauss-Newton model, filter line search, regularisation: run_sqp over an SqpIterate) is
// SqpSolver's; the step is ConstrainedBackwardPass's, which wraps SqpSolver's Riccati step:
//
// Step: the QP of one SQP iteration,
//     min  sum_k 1/2 dz_k^T L_zz,k dz_k + L_z,k^T dz_k   s.t. the linearised dynamics and
//          S_k (w_k + dz_k) in C_k   (S_k selects the constrained components of w_k = (x_k, u_k))
// keeps the stagewise structure: every inner iteration is one RiccatiBackwardPass with
// extra terms on the diagonal of L_zz and on L_z. With the constrained values c = S w fixed:
//   1. first the unconstrained step; if c + S dz is feasible it is the QP's solution (y = 0) and
//      the QP stops there (the usual case in MPC when no bound is active);
//   2. otherwise an augmented-Lagrangian iteration (the splitting of mim_solvers' CSQP/OSQP with
//      z = proj_C(c~ + y / rho), y+ = rho (c~ + y/rho - z), but penalising only the rows the
//      projection moves, i.e. a semismooth active-set method of multipliers): from c~ and the
//      multipliers y of the last QP,
//        z    = proj_C(c~ + y / rho)     (rows with z != c~ + y/rho are the active ones)
//        dz~  = Riccati step of the QP plus rho/2 |c + S dz - z + y/rho|^2_P on the active rows
//               (P = I on a box row; on a cone, P = n n^T with n its normal at z: the
//               tangential directions stay free, a semismooth Newton model of dist^2 to the cone)
//        c~+  = c + S dz~,   z+ = proj_C(c~+ + y / rho),   y+ = rho (c~+ + y/rho - z+)
//      until the primal residual |c~+ - z+|_inf and the dual residual (the QP's stationarity at
//      (dz~, the Riccati multipliers, y+): rho P (c~+ + y/rho - z) - y+ on the active rows, -y+
//      on the others) are below qp_tolerance_abs + qp_tolerance_rel * scale, or
//      qp_max_iterations. On an active box row the multiplier update is the method of
//      multipliers' y + rho (c~+ - bound); an active set that stops changing converges
//      linearly, fast for rho well above the QP's curvature along the row.
// Projection: the initial iterate and every line-search trial are projected onto the
//   constraints (clip the boxes, project onto the cone), so a returned iterate never violates a
//   bound (beyond rounding); the gaps this leaves are closed by the next iterations.
// KKT: max of the stationarity of the Lagrangian with the bound multipliers
//   (L_z + dynamics terms + S^T y), the gaps, the constraint violation and the complementarity
//   (box: min(|y_i|, distance to the bound y_i pushes against); cone: |y^T c|), so a solve with
//   an active bound stops at the tolerance.
//
// The constrained components are read in the coordinates of x and u (a bound on a block of x
// needs that block to be Euclidean).
//
// Real-time use as SqpSolver: construction allocates every workspace, solve() allocates nothing.
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/solver/backward_pass.hpp"
#include "ffmpc/solver/line_search.hpp"
#include "ffmpc/solver/solver.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc/solver/sqp_iterate.hpp"

namespace ffmpc::solver {

struct CsqpOptions {
  int qp_max_iterations = 100;  // inner (Riccati) iterations per SQP iteration
  double qp_tolerance_abs = 1e-5;
  double qp_tolerance_rel = 1e-5;
  double rho = 10.0;  // penalty of the active rows
};

// The step of CSQP: the QP of one SQP iteration with the nodes' constraints (the header
// comment), over a RiccatiBackwardPass.
class ConstrainedBackwardPass final : public BackwardPass {
 public:
  // The nodes' constraints are read now (their structure and values are fixed from now on).
  ConstrainedBackwardPass(const SqpIterate& it, const CsqpOptions& qp);

  bool compute_step(SqpIterate& it) override;
  double kkt(SqpIterate& it) override;
  void project(std::vector<Eigen::VectorXd>& xs, std::vector<Eigen::VectorXd>& us) const override;

  [[nodiscard]] const CsqpOptions& qp_options() const { return qp_; }
  // Setup only.
  void set_qp_options(const CsqpOptions& qp);
  // Number of constrained components over the horizon (0: the step is RiccatiBackwardPass's).
  [[nodiscard]] int constraint_count() const { return rows_total_; }
  // The largest violation of any node's constraints by (xs, us) (0 when feasible).
  [[nodiscard]] double constraint_violation(const std::vector<Eigen::VectorXd>& xs,
                                            const std::vector<Eigen::VectorXd>& us) const;

 private:
  // The constrained components of one node: rows index into w = (x, u) (x of the terminal node
  // only); boxes first, then the cone's (x, y, z) rows when there is one.
  struct Rows {
    std::vector<int> index;
    Eigen::VectorXd lower, upper;  // cone rows: -inf, +inf
    int cone = -1;                 // first cone row, or -1
    double mu = 0.0;
    Eigen::VectorXd c, ct, ct_new, chat, z, y, tmp;
    Eigen::VectorXd rho;        // per row penalty (qp.rho)
    Eigen::VectorXd penalised;  // last pass: 0 free, 1 penalised, 2 cone normal only
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // the cone's normal at z (penalised 2)
    Eigen::VectorXd Lz_saved, diag_saved;              // the node's model before the penalties
    Eigen::VectorXd residual;                          // size nz
  };

  void project_rows(const Rows& rows, Eigen::Ref<Eigen::VectorXd> v) const;
  // c (and ct = c + S dz when `with_step`) of every node.
  void gather(const SqpIterate& it, bool with_step);
  void save_model(const SqpIterate& it);
  void restore_model(SqpIterate& it);
  void augment(SqpIterate& it);
  [[nodiscard]] double row_violation(const Rows& rows, const Eigen::VectorXd& v) const;

  RiccatiBackwardPass riccati_;
  int ndx_;
  CsqpOptions qp_;
  std::vector<Rows> rows_;  // one per node, terminal last
  int rows_total_ = 0;
  mutable Eigen::VectorXd values_;  // scratch of the largest row count
};

// SqpSolver's peer with the nodes' constraints: run_sqp with a ConstrainedBackwardPass.
class CsqpSolver final : public Solver {
 public:
  // The nodes' constraints are read now (their structure and values are fixed from now on).
  explicit CsqpSolver(ocp::Problem& problem, SqpOptions options = {}, CsqpOptions qp = {});

  const SolveReport& solve(double start_time = 0.0) override;
  void shift() override { it_.shift(); }
  void set_initial_guess(std::span<const Eigen::VectorXd> xs,
                         std::span<const Eigen::VectorXd> us) override {
    it_.set_initial_guess(xs, us);
  }
  void set_max_iterations(int iterations) override { it_.set_max_iterations(iterations); }
  [[nodiscard]] int max_iterations() const override { return it_.options.max_iterations; }
  [[nodiscard]] const Plan& plan() const override { return it_.plan; }
  [[nodiscard]] const SolveReport& report() const override { return it_.report; }

  [[nodiscard]] const std::vector<Eigen::VectorXd>& xs() const { return it_.plan.xs; }
  [[nodiscard]] const std::vector<Eigen::VectorXd>& us() const { return it_.plan.us; }
  [[nodiscard]] const Eigen::MatrixXd& K0() const { return it_.plan.K[0]; }
  // Setup only (it may allocate).
  void set_options(const SqpOptions& options);
  [[nodiscard]] const ConstrainedBackwardPass& step() const { return step_; }
  [[nodiscard]] int constraint_count() const { return step_.constraint_count(); }
  [[nodiscard]] double constraint_violation(const std::vector<Eigen::VectorXd>& xs,
                                            const std::vector<Eigen::VectorXd>& us) const {
    return step_.constraint_violation(xs, us);
  }

 private:
  SqpIterate it_;
  ConstrainedBackwardPass step_;
  FilterLineSearch search_;
};

}  // namespace ffmpc::solver
