#pragma once
// SqpSolver: a stagewise SQP for the NLP of eq. (2), in the manner of mim_solvers' SolverSQP
// (written from its published description): Gauss-Newton multiple shooting with dynamics gaps,
// a Riccati backward pass that includes the gaps, with adaptive regularisation, a linear forward
// rollout of (dx, du), a filter line search over (cost, ||gaps||_1) with step lengths 2^-n,
// n = 0..9, and a KKT stopping test checked every iteration.
//
// One iteration at the iterate (x_0..x_N, u_0..u_{N-1}):
//   gaps   f_0 = x0_hat - x_0,  f_{k+1} = f_k(x_k, u_k) - x_{k+1}
//   model  l_k ~ Gauss-Newton quadratic (Action::calc_diff), x_{k+1} ~ F_x dx + F_u du + f_{k+1}
//   back   V_N = L_xx,N; v_N = L_x,N; for k = N-1..0, with v+ = v_{k+1} + V_{k+1} f_{k+1}:
//          Q_x = L_x + F_x^T v+,  Q_u = L_u + F_u^T v+,  Q_xx = L_xx + F_x^T V_{k+1} F_x,
//          Q_ux = L_ux + F_u^T V_{k+1} F_x,  Q_uu = L_uu + F_u^T V_{k+1} F_u + mu I,
//          K_k = -Q_uu^-1 Q_ux,  k_k = -Q_uu^-1 Q_u,  V_k = Q_xx + Q_ux^T K_k,  v_k = Q_x + Q_ux^T
//          k_k  (one step: riccati.hpp, fixed-size kernels for the common sizes)
//   fwd    dx_0 = f_0, du_k = k_k + K_k dx_k, dx_{k+1} = F_x dx_k + F_u du_k + f_{k+1}
//   mult.  lambda_k = v_k + V_k dx_k (the multipliers of x_{k+1} = f_k(x_k, u_k) and of x_0)
//   KKT    max( |L_x,k + F_x^T lambda_{k+1} - lambda_k|_inf, |L_u,k + F_u^T lambda_{k+1}|_inf,
//               |L_x,N - lambda_N|_inf, |f_k|_inf ); stop when <= kkt_tolerance
//   search alpha = 1, 1/2, .., 2^-9: accept the first trial (x + alpha dx, u + alpha du) that no
//          entry of the filter (the last filter_size accepted (cost, ||gaps||_1) pairs) dominates,
//          i.e. that has a lower cost or a lower gap norm than each of them.
//   reg.   mu grows by reg_factor when Q_uu is not positive definite (the pass restarts) or the
//          step is tiny (alpha <= 2^-7), and shrinks by reg_factor (down to reg_min) after a
//          step alpha >= 1/2.
//
// (With a State other than Euclidean, x + dx reads x ⊕ dx and the gaps are differences ⊖.)
//
// The pieces: the iterate and its model (SqpIterate, sqp_iterate.hpp), the step ("back", "fwd",
// "mult.", "KKT", "reg." on a failed factorisation: RiccatiBackwardPass, backward_pass.hpp) and
// the search ("search": FilterLineSearch, line_search.hpp), composed by run_sqp below. A solver
// with another step (CsqpSolver) or another search composes its own over the same iterate.
//
// Feedback gains: plan().K[k] is K_k of the last backward pass, in the convention
//     u = u_k* + K_k (x ⊖ x_k*)
// where (x_k*, u_k*) are the plan's xs[k], us[k]; K_0 linearises the optimal policy around the
// solution's first node (a plant-rate controller corrects the command with it).
//
// Real-time use: after construction (which allocates every workspace), solve(), shift(),
// set_initial_guess() and the accessors allocate nothing on the heap.
#include <span>

#include <Eigen/Core>

#include "ffmpc/core/parameters.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/backward_pass.hpp"
#include "ffmpc/solver/line_search.hpp"
#include "ffmpc/solver/solver.hpp"
#include "ffmpc/solver/sqp_iterate.hpp"

namespace ffmpc::solver {

// [controller] max_iterations (8), kkt_tolerance (1e-4), filter_size (1): the options a solver
// factory of this family reads.
[[nodiscard]] Result<SqpOptions> read_sqp_options(const ConfigView& controller);
// Their declaration (ffmpc/core/parameters.hpp), for a solver's registry entry.
[[nodiscard]] KeyList sqp_option_keys();

// The SQP's outer loop on `it` with the two strategies: evaluate, then per iteration the model,
// the step, the KKT test, the search and the regularisation update. Writes it.report.
const SolveReport& run_sqp(SqpIterate& it, BackwardPass& step, LineSearch& search,
                           double start_time);

class SqpSolver final : public Solver {
 public:
  // The problem must outlive the solver; its structure (horizon, cost terms) is fixed from now
  // on, its x0, weights, references, switches and contact modes may change between solves.
  explicit SqpSolver(ocp::Problem& problem, SqpOptions options = {});

  const SolveReport& solve(double start_time = 0.0) override;
  // Also moves the nodes' dynamics data with the iterate (when the running nodes share one
  // Dynamics), so the next solve evaluates the dynamics of the nodes k < N - 1 and of the
  // terminal node again only where their point or contact mode changed
  // (ocp::ActionData::dynamics_point): the same values, without recomputing them.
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
  [[nodiscard]] const SqpOptions& options() const { return it_.options; }
  // Setup only (it may allocate): new iteration limit, tolerance, filter size, regularisation.
  void set_options(const SqpOptions& options);
  [[nodiscard]] const ocp::Problem& problem() const { return it_.problem; }
  // The data of node k (k == horizon() is the terminal node) at the last evaluated point.
  [[nodiscard]] const ocp::ActionData& data(int k) const {
    return *it_.data[static_cast<std::size_t>(k)];
  }

 private:
  SqpIterate it_;
  RiccatiBackwardPass step_;
  FilterLineSearch search_;
};

}  // namespace ffmpc::solver
