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
// Feedback gain of the first node: K0() is K_0 of the last backward pass, in the convention
//     u = u_0* + K_0 (x - x_0*)
// where (x_0*, u_0*) are xs()[0], us()[0] of the solution; it linearises the optimal policy
// around the solution's first node (a plant-rate controller corrects the command with it).
//
// Real-time use: after construction (which allocates every workspace), solve(), shift(),
// set_initial_guess() and the accessors allocate nothing on the heap.
#include <chrono>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/ocp/action.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/riccati.hpp"

namespace ffmpc::solver {

struct SqpOptions {
  int max_iterations = 100;
  double kkt_tolerance = 1e-6;
  int filter_size = 1;         // filter entries kept (mim_solvers' filter_size)
  int line_search_steps = 10;  // alpha = 2^-n, n = 0..line_search_steps-1
  // Regularisation mu added to Q_uu (and to V's diagonal); reg_init = reg_min = 0 turns it off
  // (it still grows from reg_fallback if Q_uu is not positive definite).
  double reg_init = 1e-9;
  double reg_min = 1e-9;
  double reg_max = 1e6;
  double reg_factor = 10.0;
  double reg_fallback = 1e-9;
};

// One solve: every figure is of the returned iterate except `kkt`, which is the last value
// checked (at the start of the last iteration, i.e. before its step when max_iterations stops the
// solve). Times are wall-clock seconds.
struct SolveReport {
  bool converged = false;  // KKT <= tolerance was reached
  bool failed = false;     // the regularisation exceeded reg_max: no step could be computed
  int iterations = 0;      // steps taken
  double kkt = 0.0;
  double cost = 0.0;
  double gap_norm = 0.0;  // sum of ||f_k||_1
  int qp_iterations = 0;  // inner QP iterations summed over the solve (CsqpSolver; 0 for SqpSolver)
  double regularisation = 0.0;
  std::vector<double> step_lengths;  // capacity max_iterations; size() == iterations
  double time_derivatives = 0.0;     // problem calc_diff (and the initial projection and calc)
  double time_backward_pass = 0.0;   // Riccati, rollout, multipliers and KKT
  double time_line_search = 0.0;     // trial rollouts (calc of every node)
  double time_total = 0.0;
};

class SqpSolver {
 public:
  // The problem must outlive the solver; its structure (horizon, cost terms) is fixed from now
  // on, its x0, weights, references, switches and contact modes may change between solves.
  explicit SqpSolver(ocp::Problem& problem, SqpOptions options = {});
  virtual ~SqpSolver() = default;
  SqpSolver(const SqpSolver&) = delete;
  SqpSolver& operator=(const SqpSolver&) = delete;

  // Solves from the current iterate (zeros at first, then the previous solution, or what
  // set_initial_guess / shift left).
  const SolveReport& solve();

  void set_initial_guess(std::span<const Eigen::VectorXd> xs, std::span<const Eigen::VectorXd> us);
  // Warm start for the next MPC cycle: moves the solution one node earlier (x_k <- x_{k+1},
  // u_k <- u_{k+1}); the last node keeps its value. The nodes' dynamics data move with it (when
  // the running nodes share one Dynamics), so the next solve evaluates the dynamics of the
  // nodes k < N - 1 and of the terminal node again only where their point or contact mode
  // changed (ocp::ActionData::dynamics_point): the same values, without recomputing them.
  void shift();

  [[nodiscard]] const std::vector<Eigen::VectorXd>& xs() const { return xs_; }
  [[nodiscard]] const std::vector<Eigen::VectorXd>& us() const { return us_; }
  [[nodiscard]] const Eigen::MatrixXd& K0() const { return K_[0]; }
  [[nodiscard]] const std::vector<Eigen::MatrixXd>& feedback_gains() const { return K_; }
  [[nodiscard]] const SolveReport& report() const { return report_; }
  [[nodiscard]] const SqpOptions& options() const { return options_; }
  // Setup only (it may allocate): new iteration limit, tolerance, filter size, regularisation.
  void set_options(const SqpOptions& options);
  [[nodiscard]] const ocp::Problem& problem() const { return problem_; }
  // The data of node k (k == horizon() is the terminal node) at the last evaluated point.
  [[nodiscard]] const ocp::ActionData& data(int k) const {
    return *data_[static_cast<std::size_t>(k)];
  }

 protected:
  // Hooks of a constrained solver (CsqpSolver); the defaults are the unconstrained SQP.
  // The step (dx_, du_) and multipliers (lambda_) at the current model (data_, gaps_): Riccati
  // with mu_ grown until Q_uu is positive definite, then the rollout; false when mu_ exceeded
  // reg_max.
  virtual bool compute_step();
  // The KKT residual of the current iterate with the multipliers of the last step.
  virtual double kkt();
  // Maps an iterate onto the set of the nodes' simple constraints (the initial iterate and every
  // line-search trial); the default has none.
  virtual void project(std::vector<Eigen::VectorXd>& /*xs*/,
                       std::vector<Eigen::VectorXd>& /*us*/) const {}

  // Evaluates cost and gaps of (xs, us) into data_ and `gaps`; returns the cost.
  double calc(const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& us,
              std::vector<Eigen::VectorXd>& gaps);
  void calc_diff();
  bool backward_pass();  // false when Q_uu is not positive definite
  void forward_rollout();
  static double gap_norm_1(const std::vector<Eigen::VectorXd>& gaps);
  [[nodiscard]] bool filter_accepts(double cost, double gap) const;
  void filter_push(double cost, double gap);

  ocp::Problem& problem_;
  SqpOptions options_;
  int N_;
  int ndx_;
  int nu_;
  std::vector<std::unique_ptr<ocp::ActionData>> data_;
  bool shift_dynamics_ = false;  // the running nodes share one Dynamics: shift() moves its data
  std::vector<Eigen::VectorXd> xs_, us_, xs_try_, us_try_;
  std::vector<Eigen::VectorXd> gaps_, gaps_try_;
  std::vector<Eigen::VectorXd> dx_, du_, lambda_;
  std::vector<Eigen::MatrixXd> Vxx_, K_;
  std::vector<Eigen::VectorXd> Vx_, k_;
  // The backward pass's kernel (fixed-size for the common sizes, riccati.hpp) and workspaces.
  RiccatiStep riccati_step_;
  RiccatiWorkspace riccati_ws_;
  Eigen::VectorXd tmp_x_, tmp_u_;
  std::vector<double> filter_cost_, filter_gap_;
  int filter_count_ = 0;
  int filter_next_ = 0;
  double mu_;
  double cost_ = 0.0;
  double gap_norm_ = 0.0;
  SolveReport report_;
};

}  // namespace ffmpc::solver
