#include "ffmpc/mpc/controller.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

namespace ffmpc::mpc {
namespace {

constexpr std::array<std::string_view, 2> kCommandChoices = {"hold", "riccati"};
constexpr std::array<std::string_view, 2> kX0Choices = {"average", "newest"};
constexpr std::array<std::string_view, 2> kSolverChoices = {"sqp", "csqp"};

bool all_finite(const std::vector<Eigen::VectorXd>& vs) {
  return std::ranges::all_of(vs, [](const Eigen::VectorXd& v) { return v.allFinite(); });
}

}  // namespace

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::good: return "good";
    case PlanStatus::fallback: return "fallback";
    case PlanStatus::safe_hold: return "safe_hold";
  }
  return "unknown";
}

// The counts are bounded so that they fit the solver's ints (and the filter, allocated up front,
// stays small).
Result<ControllerSettings> read_controller_settings(const ConfigView& c) {
  ControllerSettings s;
  auto rate = c.get_double("rate_hz", s.rate_hz, positive());
  if (!rate) return std::unexpected(rate.error());
  s.rate_hz = *rate;
  auto iterations = c.get_int("max_iterations", 8, in(1, 1000));
  if (!iterations) return std::unexpected(iterations.error());
  s.solver.max_iterations = static_cast<int>(*iterations);
  auto tolerance = c.get_double("kkt_tolerance", 1e-4, positive());
  if (!tolerance) return std::unexpected(tolerance.error());
  s.solver.kkt_tolerance = *tolerance;
  auto filter = c.get_int("filter_size", 1, in(1, 1000));
  if (!filter) return std::unexpected(filter.error());
  s.solver.filter_size = static_cast<int>(*filter);
  auto command = c.get_choice("command", kCommandChoices, "hold");
  if (!command) return std::unexpected(command.error());
  s.command = *command == "riccati" ? CommandMode::riccati : CommandMode::hold;
  auto x0 = c.get_choice("x0", kX0Choices, "average");
  if (!x0) return std::unexpected(x0.error());
  s.x0 = *x0 == "newest" ? InitialStateFilter::newest : InitialStateFilter::average;
  auto offline = c.get_int("offline_iterations", s.offline_iterations, in(0, 100000));
  if (!offline) return std::unexpected(offline.error());
  s.offline_iterations = static_cast<int>(*offline);
  if (c.has("offline_disable")) {
    auto disable = c.get_strings("offline_disable");
    if (!disable) return std::unexpected(disable.error());
    s.offline_disable = std::move(*disable);
  }
  auto bad = c.get_int("max_bad_plans", s.max_bad_plans, in(1, 1000000));
  if (!bad) return std::unexpected(bad.error());
  s.max_bad_plans = static_cast<int>(*bad);
  auto kind = c.get_choice("solver", kSolverChoices, "sqp");
  if (!kind) return std::unexpected(kind.error());
  s.solver_kind = *kind == "csqp" ? SolverKind::csqp : SolverKind::sqp;
  auto qp = c.optional_table("csqp");
  if (!qp) return std::unexpected(qp.error());
  if (*qp) {
    if (s.solver_kind != SolverKind::csqp) {
      return std::unexpected(c.error("csqp", "sets the constrained solver, but solver = \"sqp\""));
    }
    auto iterations = (*qp)->get_int("qp_max_iterations", s.qp.qp_max_iterations, in(1, 100000));
    if (!iterations) return std::unexpected(iterations.error());
    s.qp.qp_max_iterations = static_cast<int>(*iterations);
    auto qp_tolerance = (*qp)->get_double("qp_tolerance", s.qp.qp_tolerance_abs, positive());
    if (!qp_tolerance) return std::unexpected(qp_tolerance.error());
    s.qp.qp_tolerance_abs = s.qp.qp_tolerance_rel = *qp_tolerance;
    auto rho = (*qp)->get_double("rho", s.qp.rho, positive());
    if (!rho) return std::unexpected(rho.error());
    s.qp.rho = *rho;
  }
  return s;
}

Controller::Controller(Key /*only make()*/, std::unique_ptr<Formulation> formulation,
                       ocp::Problem problem, std::unique_ptr<Task> task,
                       ControllerSettings settings)
    : formulation_(std::move(formulation)),
      data_(formulation_->make_data()),
      problem_(std::move(problem)),
      task_(std::move(task)),
      plan_(problem_),
      settings_(std::move(settings)) {
  const int nq = static_cast<int>(formulation_->model().nq);
  const int nv = static_cast<int>(formulation_->model().nv);
  const int nx = formulation_->nx();
  for (auto* v : {&sum_q_, &last_q_, &plan_q_}) *v = Eigen::VectorXd::Zero(nq);
  for (auto* v : {&sum_v_, &last_v_, &plan_v_, &sum_tau_, &last_tau_, &plan_tau_, &tau_plan_}) {
    *v = Eigen::VectorXd::Zero(nv);
  }
  for (auto* v : {&x0_, &x_hat_, &dx_, &feedback_x_}) *v = Eigen::VectorXd::Zero(nx);
  const auto n = static_cast<std::size_t>(problem_.horizon());
  for (auto* xs : {&good_xs_, &shifted_xs_}) xs->assign(n + 1, Eigen::VectorXd::Zero(nx));
  for (auto* us : {&good_us_, &shifted_us_}) {
    us->assign(n, Eigen::VectorXd::Zero(formulation_->nu()));
  }
}

Result<std::unique_ptr<Controller>> Controller::make(std::unique_ptr<Formulation> formulation,
                                                     ocp::Problem problem,
                                                     std::unique_ptr<Task> task,
                                                     ControllerSettings settings) {
  assert(formulation != nullptr && task != nullptr);
  if (problem.nx() != formulation->nx() || problem.nu() != formulation->nu()) {
    return fail(ErrorKind::invalid_argument, "the problem's nx, nu are not the formulation's");
  }
  if (settings.command == CommandMode::riccati && formulation->state()->layout().ntau != 0) {
    return fail(ErrorKind::config,
                "controller.command = \"riccati\" needs u to be the joint torque; the '" +
                    std::string(formulation->name()) +
                    "' formulation's command is the low-pass interpolation of eq. (15)");
  }
  if (settings.solver_kind == SolverKind::sqp) {
    for (int k = 0; k <= problem.horizon(); ++k) {
      const ocp::Action& a = k < problem.horizon() ? problem.running(k) : problem.terminal();
      if (!a.constraints().empty()) {
        return fail(ErrorKind::config,
                    "the nodes have constraints ([controller.constraints]) but controller.solver "
                    "= \"sqp\" cannot enforce them; set controller.solver = \"csqp\"");
      }
    }
  }
  auto c = std::make_unique<Controller>(Key{}, std::move(formulation), std::move(problem),
                                        std::move(task), std::move(settings));
  if (auto s = c->bind_costs(); !s) return std::unexpected(s.error());
  if (c->settings_.solver_kind == SolverKind::csqp) {
    c->solver_ =
        std::make_unique<solver::CsqpSolver>(c->problem_, c->settings_.solver, c->settings_.qp);
  } else {
    c->solver_ = std::make_unique<solver::SqpSolver>(c->problem_, c->settings_.solver);
  }
  const Eigen::MatrixXd& k0 = c->solver_->K0();
  c->good_gain_ = c->feedback_gain_ = Eigen::MatrixXd::Zero(k0.rows(), k0.cols());
  return c;
}

Status Controller::bind_costs() {
  const int n = problem_.horizon();
  const std::vector<std::string> names = cost_term_names(problem_);
  costs_.assign(static_cast<std::size_t>(n) + 1, std::vector<ocp::Cost*>(names.size(), nullptr));
  for (int k = 0; k <= n; ++k) {
    ocp::Action& a = k < n ? problem_.running(k) : problem_.terminal();
    for (std::size_t i = 0; i < names.size(); ++i) {
      costs_[static_cast<std::size_t>(k)][i] = a.find_cost(names[i]);
    }
  }
  const auto disable_term = [&](std::size_t i) {
    for (const auto& node : costs_) {
      if (node[i] != nullptr) offline_off_.push_back(node[i]);
    }
  };
  if (!settings_.offline_disable) {
    for (const CostHandle h : task_->offline_disabled()) disable_term(h.index());
    return {};
  }
  for (const std::string& name : *settings_.offline_disable) {
    const auto it = std::ranges::find(names, name);
    if (it == names.end()) {
      return fail(ErrorKind::config, "controller.offline_disable names no cost term '" + name +
                                         "'" + did_you_mean(name, names));
    }
    disable_term(static_cast<std::size_t>(it - names.begin()));
  }
  return {};
}

void Controller::apply_task(double t) {
  const Measurement x0{plan_q_, plan_v_, plan_tau_, plan_force_};
  task_->update({t, x0, formulation_->contact_position(*data_, x0_)}, plan_);
  const int n = problem_.horizon();
  for (int k = 0; k <= n; ++k) {
    ocp::Action& a = k < n ? problem_.running(k) : problem_.terminal();
    const NodeSetting& node = plan_.node(k);
    a.contact() = node.contact;
    const auto& costs = costs_[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < costs.size(); ++i) {
      ocp::Cost* cost = costs[i];
      if (cost == nullptr) continue;
      const TermSetting& s = node.terms[i];
      cost->set_active(s.active);
      cost->set_weight(s.weight);
      cost->set_axes_weights(s.axes_weights);
      cost->set_reference(s.reference);
    }
  }
}

void Controller::observe(const Measurement& m) {
  last_q_ = m.q;
  last_v_ = m.v;
  last_tau_ = m.tau;
  last_force_ = m.force;
  sum_q_ += m.q;
  sum_v_ += m.v;
  sum_tau_ += m.tau;
  sum_force_ += m.force;
  ++samples_;
}

void Controller::update_x0() {
  if (settings_.x0 == InitialStateFilter::newest || samples_ == 0) {
    plan_q_ = last_q_;
    plan_v_ = last_v_;
    plan_tau_ = last_tau_;
    plan_force_ = last_force_;
  } else {
    // The mean of the samples since the last plan: the reference's anti-aliasing of x0.
    const double inv = 1.0 / samples_;
    plan_q_ = inv * sum_q_;
    plan_v_ = inv * sum_v_;
    plan_tau_ = inv * sum_tau_;
    plan_force_ = inv * sum_force_;
  }
  sum_q_.setZero();
  sum_v_.setZero();
  sum_tau_.setZero();
  sum_force_.setZero();
  samples_ = 0;
  formulation_->measurement_to_state(*data_, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_},
                                     problem_.running(0).contact(), x0_);
}

void Controller::set_rest_guess() {
  // At rest at x0 with u = tau_g(q0) (the offline solve's guess).
  const int n = problem_.horizon();
  std::fill(shifted_xs_.begin(), shifted_xs_.end(), x0_);
  formulation_->initial_control(*data_, x0_, problem_.running(0).contact(), Eigen::Vector3d::Zero(),
                                shifted_us_[0]);
  std::fill(shifted_us_.begin() + 1, shifted_us_.begin() + n, shifted_us_[0]);
  solver_->set_initial_guess(shifted_xs_, shifted_us_);
}

const solver::SolveReport& Controller::start(const Measurement& m) {
  observe(m);
  update_x0();
  apply_task(0.0);
  // The offline solve: no contact, no task costs; a guess at rest at x0 with u = tau_g(q0).
  const int n = problem_.horizon();
  for (int k = 0; k <= n; ++k) {
    (k < n ? problem_.running(k) : problem_.terminal()).contact().active = false;
  }
  for (ocp::Cost* c : offline_off_) c->set_active(false);
  formulation_->measurement_to_state(*data_, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_},
                                     problem_.running(0).contact(), x0_);
  problem_.set_x0(x0_);
  set_rest_guess();
  solver::SqpOptions offline = settings_.solver;
  offline.max_iterations = std::max(1, settings_.offline_iterations);
  solver_->set_options(offline);
  const solver::SolveReport& report = solver_->solve();
  solver_->set_options(settings_.solver);
  conclude(report, 0.0);
  plans_ = 0;
  return report;
}

const solver::SolveReport& Controller::plan(double t) {
  update_x0();
  apply_task(t);
  // Node 0's contact mode may have changed: a force state is 0 out of contact.
  formulation_->measurement_to_state(*data_, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_},
                                     problem_.running(0).contact(), x0_);
  problem_.set_x0(x0_);
  // The offline solve was at t = 0: the first plan starts from it unshifted.
  if (plans_ > 0) solver_->shift();
  const solver::SolveReport& report = solver_->solve();
  conclude(report, t);
  ++plans_;
  return report;
}

bool Controller::is_good(const solver::SolveReport& report) const {
  return !report.failed && std::isfinite(report.cost) && std::isfinite(report.kkt) &&
         all_finite(solver_->us()) && all_finite(solver_->xs()) &&
         std::ranges::all_of(solver_->feedback_gains(),
                             [](const Eigen::MatrixXd& k) { return k.allFinite(); });
}

void Controller::conclude(const solver::SolveReport& report, double t) {
  if (is_good(report)) {
    const auto& xs = solver_->xs();
    const auto& us = solver_->us();
    std::copy(xs.begin(), xs.end(), good_xs_.begin());
    std::copy(us.begin(), us.end(), good_us_.begin());
    good_gain_ = solver_->K0();
    good_t_ = t;
    has_good_ = true;
    status_ = PlanStatus::good;
    bad_streak_ = 0;
    store_command(xs, us);
    feedback_gain_ = good_gain_;
    feedback_x_ = xs[0];
    return;
  }
  ++bad_plans_;
  ++bad_streak_;
  status_ = has_good_ && bad_streak_ < settings_.max_bad_plans ? PlanStatus::fallback
                                                               : PlanStatus::safe_hold;
  if (!has_good_) {
    // Nothing to fall back on: the next solve starts from rest again, not from the failed iterate.
    set_rest_guess();
  } else {
    shift_good_plan(t - good_t_);
    solver_->set_initial_guess(shifted_xs_, shifted_us_);
  }
  if (status_ == PlanStatus::fallback) {
    store_command(shifted_xs_, shifted_us_);
    feedback_gain_ = good_gain_;
    feedback_x_ = shifted_xs_[0];
  } else {
    tau_plan_.setZero();
    feedback_gain_.setZero();
  }
}

void Controller::shift_good_plan(double elapsed) {
  // Node j of the shifted plan is the good plan at j + elapsed / dt nodes, linear between nodes
  // and held after the last (x is a vector: fixed-base robots, docs/protocol.md).
  const double s = std::max(0.0, elapsed / formulation_->dt());
  const auto at = [s](const std::vector<Eigen::VectorXd>& from, std::size_t j,
                      Eigen::VectorXd& out) {
    const std::size_t last = from.size() - 1;
    const double p = static_cast<double>(j) + s;
    const auto k = static_cast<std::size_t>(std::floor(p));
    if (k >= last) {
      out = from[last];
      return;
    }
    const double a = p - static_cast<double>(k);
    out = (1.0 - a) * from[k] + a * from[k + 1];
  };
  for (std::size_t j = 0; j < shifted_xs_.size(); ++j) at(good_xs_, j, shifted_xs_[j]);
  for (std::size_t j = 0; j < shifted_us_.size(); ++j) at(good_us_, j, shifted_us_[j]);
}

void Controller::store_command(std::span<const Eigen::VectorXd> xs,
                               std::span<const Eigen::VectorXd> us) {
  formulation_->command(*data_, xs, us, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_},
                        tau_plan_);
}

void Controller::command(const Measurement& newest, Eigen::Ref<Eigen::VectorXd> tau) {
  tau = tau_plan_;
  if (status_ == PlanStatus::safe_hold || settings_.command != CommandMode::riccati) return;
  // u = u0* + K0 (x_hat - x0*): the first node's optimal feedback, at the plant rate.
  formulation_->measurement_to_state(*data_, newest, problem_.running(0).contact(), x_hat_);
  dx_ = x_hat_ - feedback_x_;
  tau.noalias() += feedback_gain_ * dx_;
}

}  // namespace ffmpc::mpc
