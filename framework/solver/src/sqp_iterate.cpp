#include "ffmpc/solver/sqp_iterate.hpp"

#include <cassert>

#include "ffmpc/solver/backward_pass.hpp"

namespace ffmpc::solver {

namespace {

double gap_norm_1(const std::vector<Eigen::VectorXd>& gaps) {
  double sum = 0.0;
  for (const Eigen::VectorXd& f : gaps) sum += f.lpNorm<1>();
  return sum;
}

}  // namespace

SqpIterate::SqpIterate(ocp::Problem& problem_, const SqpOptions& options_)
    : problem(problem_),
      state(problem_.terminal().dynamics().state()),
      options(options_),
      N(problem_.horizon()),
      ndx(problem_.ndx()),
      nu(problem_.nu()),
      plan(problem_.horizon(), problem_.nx(), problem_.ndx(), problem_.nu(),
           problem_.running(0).dynamics().dt()),
      mu(options_.reg_init) {
  const auto n = static_cast<std::size_t>(N);
  data.reserve(n + 1);
  for (int i = 0; i < N; ++i) data.push_back(problem.running(i).make_data());
  data.push_back(problem.terminal().make_data());
  shift_dynamics = true;
  for (int i = 1; i < N; ++i) {
    shift_dynamics =
        shift_dynamics && problem.running(i).dynamics_ptr() == problem.running(0).dynamics_ptr();
  }
  for (int i = 0; i < N; ++i)
    plan.dt[static_cast<std::size_t>(i)] = problem.running(i).dynamics().dt();

  auto vectors = [](std::size_t count, int size) {
    return std::vector<Eigen::VectorXd>(count, Eigen::VectorXd::Zero(size));
  };
  xs_try = plan.xs;
  us_try = plan.us;
  gaps = vectors(n + 1, ndx);
  gaps_try = gaps;
  dx = vectors(n + 1, ndx);
  du = vectors(n, nu);
  lambda = vectors(n + 1, ndx);
  Vx = vectors(n + 1, ndx);
  k = vectors(n, nu);
  Vxx.assign(n + 1, Eigen::MatrixXd::Zero(ndx, ndx));
  step_ = Eigen::VectorXd::Zero(ndx);
  set_max_iterations(options.max_iterations);
  for (Eigen::VectorXd& x : plan.xs) x = problem.x0();
}

void SqpIterate::set_max_iterations(int iterations) {
  assert(iterations >= 0);
  options.max_iterations = iterations;
  report.step_lengths.reserve(static_cast<std::size_t>(iterations));
}

Merit SqpIterate::calc(const std::vector<Eigen::VectorXd>& xs,
                       const std::vector<Eigen::VectorXd>& us, std::vector<Eigen::VectorXd>& f) {
  double cost = 0.0;
  state.difference(xs[0], problem.x0(), f[0]);
  for (int i = 0; i < N; ++i) {
    const auto j = static_cast<std::size_t>(i);
    ocp::ActionData& d = *data[j];
    problem.running(i).calc(d, xs[j], us[j]);
    state.difference(xs[j + 1], d.xnext(), f[j + 1]);
    cost += d.cost;
  }
  ocp::ActionData& dT = *data[static_cast<std::size_t>(N)];
  problem.terminal().calc(dT, xs[static_cast<std::size_t>(N)], dT.u_terminal);
  return {cost + dT.cost, gap_norm_1(f)};
}

void SqpIterate::calc_diff() {
  for (int i = 0; i < N; ++i) {
    const auto j = static_cast<std::size_t>(i);
    problem.running(i).calc_diff(*data[j], plan.xs[j], plan.us[j]);
  }
  ocp::ActionData& dT = *data[static_cast<std::size_t>(N)];
  problem.terminal().calc_diff(dT, plan.xs[static_cast<std::size_t>(N)], dT.u_terminal);
}

Merit SqpIterate::try_step(double alpha, const BackwardPass& step) {
  for (std::size_t i = 0; i < plan.xs.size(); ++i) {
    step_ = alpha * dx[i];
    state.integrate(plan.xs[i], step_, xs_try[i]);
  }
  for (std::size_t i = 0; i < plan.us.size(); ++i) us_try[i] = plan.us[i] + alpha * du[i];
  step.project(xs_try, us_try);
  return calc(xs_try, us_try, gaps_try);
}

void SqpIterate::accept_trial(const Merit& trial) {
  plan.xs.swap(xs_try);
  plan.us.swap(us_try);
  gaps.swap(gaps_try);
  merit = trial;
}

void SqpIterate::reject_trials() {
  merit.cost = calc(plan.xs, plan.us, gaps).cost;
}

void SqpIterate::set_initial_guess(std::span<const Eigen::VectorXd> xs,
                                   std::span<const Eigen::VectorXd> us) {
  assert(xs.size() == plan.xs.size() && us.size() == plan.us.size());
  for (std::size_t i = 0; i < xs.size(); ++i) plan.xs[i] = xs[i];
  for (std::size_t i = 0; i < us.size(); ++i) plan.us[i] = us[i];
}

void SqpIterate::shift() {
  std::vector<Eigen::VectorXd>& xs = plan.xs;
  std::vector<Eigen::VectorXd>& us = plan.us;
  const auto n = static_cast<std::size_t>(N);
  for (std::size_t i = 0; i < n; ++i) xs[i].swap(xs[i + 1]);
  // After the swaps the last state holds the old first one: give it the old last state again.
  xs[n] = xs[n - 1];
  for (std::size_t i = 0; i + 1 < n; ++i) us[i].swap(us[i + 1]);
  if (n >= 2) us[n - 1] = us[n - 2];
  // Node k < N - 1 is now at node k + 1's old point: give it that node's dynamics data (node N - 1
  // gets node 0's, at another point, evaluated again by the next calc).
  if (shift_dynamics) {
    for (std::size_t i = 0; i + 1 < n; ++i) data[i]->swap_dynamics(*data[i + 1]);
  }
}

}  // namespace ffmpc::solver
