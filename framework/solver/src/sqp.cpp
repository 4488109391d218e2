#include "ffmpc/solver/sqp.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace ffmpc::solver {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The seconds since `t`, and t <- now: one clock read per boundary between the solve's phases (a
// read costs 0.1-0.2 us on this kind of VM, whose kvm-clock is read through a system call).
double lap(Clock::time_point& t) {
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

}  // namespace

SqpSolver::SqpSolver(ocp::Problem& problem, SqpOptions options)
    : problem_(problem),
      options_(options),
      N_(problem.horizon()),
      ndx_(problem.ndx()),
      nu_(problem.nu()),
      riccati_step_(select_riccati_step(problem.ndx(), problem.nu())),
      riccati_ws_(problem.ndx(), problem.nu()),
      mu_(options.reg_init) {
  assert(options_.max_iterations >= 0 && options_.filter_size >= 1 &&
         options_.line_search_steps >= 1);
  const auto n = static_cast<std::size_t>(N_);
  const int nx = problem.nx();
  data_.reserve(n + 1);
  for (int k = 0; k < N_; ++k) data_.push_back(problem.running(k).make_data());
  data_.push_back(problem.terminal().make_data());
  shift_dynamics_ = true;
  for (int k = 1; k < N_; ++k) {
    shift_dynamics_ =
        shift_dynamics_ && problem.running(k).dynamics_ptr() == problem.running(0).dynamics_ptr();
  }

  auto vectors = [](std::size_t count, int size) {
    return std::vector<Eigen::VectorXd>(count, Eigen::VectorXd::Zero(size));
  };
  xs_ = vectors(n + 1, nx);
  us_ = vectors(n, nu_);
  xs_try_ = xs_;
  us_try_ = us_;
  gaps_ = vectors(n + 1, ndx_);
  gaps_try_ = gaps_;
  dx_ = vectors(n + 1, ndx_);
  du_ = vectors(n, nu_);
  lambda_ = vectors(n + 1, ndx_);
  Vx_ = vectors(n + 1, ndx_);
  k_ = vectors(n, nu_);
  Vxx_.assign(n + 1, Eigen::MatrixXd::Zero(ndx_, ndx_));
  K_.assign(std::max<std::size_t>(n, 1), Eigen::MatrixXd::Zero(nu_, ndx_));
  tmp_x_ = Eigen::VectorXd::Zero(ndx_);
  tmp_u_ = Eigen::VectorXd::Zero(nu_);
  set_options(options_);
  for (Eigen::VectorXd& x : xs_) x = problem.x0();
}

void SqpSolver::set_options(const SqpOptions& options) {
  assert(options.max_iterations >= 0 && options.filter_size >= 1 && options.line_search_steps >= 1);
  options_ = options;
  filter_cost_.assign(static_cast<std::size_t>(options_.filter_size), 0.0);
  filter_gap_.assign(static_cast<std::size_t>(options_.filter_size), 0.0);
  report_.step_lengths.reserve(static_cast<std::size_t>(options_.max_iterations));
}

void SqpSolver::set_initial_guess(std::span<const Eigen::VectorXd> xs,
                                  std::span<const Eigen::VectorXd> us) {
  assert(xs.size() == xs_.size() && us.size() == us_.size());
  for (std::size_t k = 0; k < xs.size(); ++k) xs_[k] = xs[k];
  for (std::size_t k = 0; k < us.size(); ++k) us_[k] = us[k];
}

void SqpSolver::shift() {
  for (int k = 0; k < N_; ++k) xs_[static_cast<std::size_t>(k)].swap(xs_[k + 1u]);
  // After the swaps the last state holds the old first one: give it the old last state again.
  xs_[static_cast<std::size_t>(N_)] = xs_[static_cast<std::size_t>(N_) - 1];
  for (int k = 0; k + 1 < N_; ++k) us_[static_cast<std::size_t>(k)].swap(us_[k + 1u]);
  if (N_ >= 2) us_[static_cast<std::size_t>(N_) - 1] = us_[static_cast<std::size_t>(N_) - 2];
  // Node k < N - 1 is now at node k + 1's old point: give it that node's dynamics data (node N - 1
  // gets node 0's, at another point, evaluated again by the next calc).
  if (shift_dynamics_) {
    for (int k = 0; k + 1 < N_; ++k)
      data_[static_cast<std::size_t>(k)]->swap_dynamics(*data_[k + 1u]);
  }
}

double SqpSolver::calc(const std::vector<Eigen::VectorXd>& xs,
                       const std::vector<Eigen::VectorXd>& us, std::vector<Eigen::VectorXd>& gaps) {
  double cost = 0.0;
  gaps[0] = problem_.x0() - xs[0];
  for (int k = 0; k < N_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    ocp::ActionData& d = *data_[i];
    problem_.running(k).calc(d, xs[i], us[i]);
    gaps[i + 1] = d.xnext() - xs[i + 1];
    cost += d.cost;
  }
  ocp::ActionData& dT = *data_[static_cast<std::size_t>(N_)];
  problem_.terminal().calc(dT, xs[static_cast<std::size_t>(N_)], dT.u_terminal);
  return cost + dT.cost;
}

void SqpSolver::calc_diff() {
  for (int k = 0; k < N_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    problem_.running(k).calc_diff(*data_[i], xs_[i], us_[i]);
  }
  ocp::ActionData& dT = *data_[static_cast<std::size_t>(N_)];
  problem_.terminal().calc_diff(dT, xs_[static_cast<std::size_t>(N_)], dT.u_terminal);
}

bool SqpSolver::backward_pass() {
  const auto n = static_cast<std::size_t>(N_);
  const ocp::ActionData& dT = *data_[n];
  Vxx_[n] = dT.Lzz.topLeftCorner(ndx_, ndx_);
  Vx_[n] = dT.Lz.head(ndx_);
  Vxx_[n].diagonal().array() += mu_;
  for (int k = N_ - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    const ocp::ActionData& d = *data_[i];
    const RiccatiInput in{d.Lzz, d.Lz, d.Fx(), d.Fu(), gaps_[i + 1], Vxx_[i + 1], Vx_[i + 1], mu_};
    RiccatiOutput out{Vxx_[i], Vx_[i], K_[i], k_[i]};
    if (!riccati_step_(in, out, riccati_ws_)) return false;
  }
  return true;
}

bool SqpSolver::compute_step() {
  while (!backward_pass()) {
    mu_ = std::max(mu_ * options_.reg_factor, options_.reg_fallback);
    if (mu_ > options_.reg_max) return false;
  }
  forward_rollout();
  return true;
}

void SqpSolver::forward_rollout() {
  dx_[0] = gaps_[0];
  for (int k = 0; k < N_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const ocp::ActionData& d = *data_[i];
    du_[i] = k_[i];
    du_[i].noalias() += K_[i] * dx_[i];
    dx_[i + 1] = gaps_[i + 1];
    dx_[i + 1].noalias() += d.Fx() * dx_[i];
    dx_[i + 1].noalias() += d.Fu() * du_[i];
  }
  for (std::size_t i = 0; i <= static_cast<std::size_t>(N_); ++i) {
    lambda_[i] = Vx_[i];
    lambda_[i].noalias() += Vxx_[i] * dx_[i];
  }
}

double SqpSolver::kkt() {
  double worst = 0.0;
  Eigen::VectorXd& gx = tmp_x_;
  Eigen::VectorXd& gu = tmp_u_;
  for (int k = 0; k < N_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const ocp::ActionData& d = *data_[i];
    gx = d.Lz.head(ndx_) - lambda_[i];
    gx.noalias() += d.Fx().transpose() * lambda_[i + 1];
    gu = d.Lz.tail(nu_);
    gu.noalias() += d.Fu().transpose() * lambda_[i + 1];
    worst = std::max(
        {worst, gx.lpNorm<Eigen::Infinity>(), nu_ > 0 ? gu.lpNorm<Eigen::Infinity>() : 0.0});
  }
  const auto n = static_cast<std::size_t>(N_);
  gx = data_[n]->Lz.head(ndx_) - lambda_[n];
  worst = std::max(worst, gx.lpNorm<Eigen::Infinity>());
  for (const Eigen::VectorXd& f : gaps_) worst = std::max(worst, f.lpNorm<Eigen::Infinity>());
  return worst;
}

double SqpSolver::gap_norm_1(const std::vector<Eigen::VectorXd>& gaps) {
  double sum = 0.0;
  for (const Eigen::VectorXd& f : gaps) sum += f.lpNorm<1>();
  return sum;
}

bool SqpSolver::filter_accepts(double cost, double gap) const {
  for (int j = 0; j < filter_count_; ++j) {
    const auto i = static_cast<std::size_t>(j);
    if (cost >= filter_cost_[i] && gap >= filter_gap_[i]) return false;
  }
  return true;
}

void SqpSolver::filter_push(double cost, double gap) {
  filter_cost_[static_cast<std::size_t>(filter_next_)] = cost;
  filter_gap_[static_cast<std::size_t>(filter_next_)] = gap;
  filter_next_ = (filter_next_ + 1) % options_.filter_size;
  filter_count_ = std::min(filter_count_ + 1, options_.filter_size);
}

const SolveReport& SqpSolver::solve() {
  const Clock::time_point start = Clock::now();
  SolveReport& r = report_;
  r.converged = false;
  r.failed = false;
  r.iterations = 0;
  r.kkt = std::numeric_limits<double>::infinity();
  r.step_lengths.clear();
  r.step_lengths.reserve(static_cast<std::size_t>(options_.max_iterations));
  r.time_derivatives = r.time_backward_pass = r.time_line_search = 0.0;
  mu_ = std::max(options_.reg_init, options_.reg_min);
  filter_count_ = 0;
  filter_next_ = 0;

  r.qp_iterations = 0;
  project(xs_, us_);
  Clock::time_point t = start;
  cost_ = calc(xs_, us_, gaps_);
  gap_norm_ = gap_norm_1(gaps_);
  r.time_derivatives += lap(t);
  filter_push(cost_, gap_norm_);

  bool need_diff = true;
  for (int iter = 0; iter < options_.max_iterations; ++iter) {
    if (need_diff) {
      calc_diff();
      r.time_derivatives += lap(t);
    }
    if (!compute_step()) {
      r.failed = true;
      r.time_backward_pass += lap(t);
      break;
    }
    r.kkt = kkt();
    r.time_backward_pass += lap(t);
    if (r.kkt <= options_.kkt_tolerance) {
      r.converged = true;
      break;
    }

    double alpha = 1.0;
    bool accepted = false;
    for (int n = 0; n < options_.line_search_steps; ++n, alpha *= 0.5) {
      for (std::size_t i = 0; i < xs_.size(); ++i) xs_try_[i] = xs_[i] + alpha * dx_[i];
      for (std::size_t i = 0; i < us_.size(); ++i) us_try_[i] = us_[i] + alpha * du_[i];
      project(xs_try_, us_try_);
      const double cost_try = calc(xs_try_, us_try_, gaps_try_);
      const double gap_try = gap_norm_1(gaps_try_);
      if (std::isfinite(cost_try) && std::isfinite(gap_try) && filter_accepts(cost_try, gap_try)) {
        xs_.swap(xs_try_);
        us_.swap(us_try_);
        gaps_.swap(gaps_try_);
        cost_ = cost_try;
        gap_norm_ = gap_try;
        filter_push(cost_, gap_norm_);
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      // The data hold the last trial: evaluate the current iterate again.
      cost_ = calc(xs_, us_, gaps_);
      alpha = 0.0;
    }
    r.time_line_search += lap(t);
    need_diff = accepted;
    if (accepted) {
      ++r.iterations;
      r.step_lengths.push_back(alpha);
    }
    if (alpha >= 0.5) {
      mu_ = std::max(mu_ / options_.reg_factor, options_.reg_min);
    } else if (alpha <= 1.0 / 128.0) {
      mu_ = std::max(mu_ * options_.reg_factor, options_.reg_fallback);
      if (mu_ > options_.reg_max) {
        r.failed = true;
        break;
      }
    }
  }
  r.cost = cost_;
  r.gap_norm = gap_norm_;
  r.regularisation = mu_;
  r.time_total = seconds_since(start);
  return r;
}

}  // namespace ffmpc::solver
