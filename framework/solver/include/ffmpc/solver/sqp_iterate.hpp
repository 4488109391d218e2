#pragma once
// SqpIterate: the iterate of a stagewise SQP (sqp.hpp) and the model of its current iteration,
// which the SQP's two strategies read and write: a BackwardPass (backward_pass.hpp) computes the
// step and the multipliers from the model, a LineSearch (line_search.hpp) moves the iterate along
// the step. A solver outside the framework composes its own strategies over the same iterate.
// The constructor allocates every workspace; the member functions allocate nothing.
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/ocp/action.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/ocp/state.hpp"
#include "ffmpc/solver/plan.hpp"
#include "ffmpc/solver/solver.hpp"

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

// The cost and the gap norm of one evaluated trajectory.
struct Merit {
  double cost = 0.0;
  double gap_norm = 0.0;  // sum of ||f_k||_1
};

class BackwardPass;

struct SqpIterate {
  // The problem must outlive the iterate; the iterate starts at x0 with zero controls.
  SqpIterate(ocp::Problem& problem, const SqpOptions& options);
  SqpIterate(const SqpIterate&) = delete;
  SqpIterate& operator=(const SqpIterate&) = delete;

  // Evaluates the cost and the gaps f_0 = x0 ⊖ x_0, f_{k+1} = f_k(x_k, u_k) ⊖ x_{k+1} of (xs, us)
  // into `data` and `gaps`.
  Merit calc(const std::vector<Eigen::VectorXd>& xs, const std::vector<Eigen::VectorXd>& us,
             std::vector<Eigen::VectorXd>& gaps);
  // The Gauss-Newton model of every node at the iterate (after its calc).
  void calc_diff();
  // The trial (xs_try, us_try) = (xs ⊕ alpha dx, us + alpha du), projected by `step`, evaluated.
  Merit try_step(double alpha, const BackwardPass& step);
  // The trial becomes the iterate.
  void accept_trial(const Merit& trial);
  // No trial was accepted: the data hold the last one, evaluate the iterate again.
  void reject_trials();

  // The iteration limit of the next solves (it reserves the report's step lengths).
  void set_max_iterations(int iterations);
  void shift();
  void set_initial_guess(std::span<const Eigen::VectorXd> xs, std::span<const Eigen::VectorXd> us);

  ocp::Problem& problem;
  const ocp::State& state;
  SqpOptions options;
  int N;
  int ndx;
  int nu;
  // The model of node k (k == N: the terminal node) at the last evaluated point.
  std::vector<std::unique_ptr<ocp::ActionData>> data;
  bool shift_dynamics = false;  // the running nodes share one Dynamics: shift() moves its data
  Plan plan;                    // the iterate (xs, us) and the gains of the last backward pass
  std::vector<Eigen::VectorXd> xs_try, us_try, gaps, gaps_try;
  std::vector<Eigen::VectorXd> dx, du, lambda;  // the step and the multipliers
  std::vector<Eigen::MatrixXd> Vxx;
  std::vector<Eigen::VectorXd> Vx, k;
  double mu;    // the regularisation
  Merit merit;  // of the iterate
  SolveReport report;

 private:
  Eigen::VectorXd step_;  // alpha dx_k
};

}  // namespace ffmpc::solver
