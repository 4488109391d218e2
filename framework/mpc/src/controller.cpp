#include "ffmpc/mpc/controller.hpp"

#include <algorithm>
#include <array>
#include <cassert>

namespace ffmpc::mpc {
namespace {

constexpr std::array<std::string_view, 2> kCommandChoices = {"hold", "riccati"};
constexpr std::array<std::string_view, 2> kX0Choices = {"average", "newest"};
constexpr std::array<std::string_view, 2> kSolverChoices = {"sqp", "csqp"};

}  // namespace

Result<ControllerSettings> read_controller_settings(const ConfigView& c) {
  ControllerSettings s;
  auto rate = c.get_double("rate_hz", s.rate_hz, positive());
  if (!rate) return std::unexpected(rate.error());
  s.rate_hz = *rate;
  auto iterations = c.get_int("max_iterations", 8, at_least(1));
  if (!iterations) return std::unexpected(iterations.error());
  s.solver.max_iterations = static_cast<int>(*iterations);
  auto tolerance = c.get_double("kkt_tolerance", 1e-4, positive());
  if (!tolerance) return std::unexpected(tolerance.error());
  s.solver.kkt_tolerance = *tolerance;
  auto filter = c.get_int("filter_size", 1, at_least(1));
  if (!filter) return std::unexpected(filter.error());
  s.solver.filter_size = static_cast<int>(*filter);
  auto command = c.get_choice("command", kCommandChoices, "hold");
  if (!command) return std::unexpected(command.error());
  s.command = *command == "riccati" ? CommandMode::riccati : CommandMode::hold;
  auto x0 = c.get_choice("x0", kX0Choices, "average");
  if (!x0) return std::unexpected(x0.error());
  s.x0 = *x0 == "newest" ? InitialStateFilter::newest : InitialStateFilter::average;
  auto offline = c.get_int("offline_iterations", s.offline_iterations, at_least(0));
  if (!offline) return std::unexpected(offline.error());
  s.offline_iterations = static_cast<int>(*offline);
  auto disable = c.get_strings("offline_disable", s.offline_disable);
  if (!disable) return std::unexpected(disable.error());
  s.offline_disable = std::move(*disable);
  auto kind = c.get_choice("solver", kSolverChoices, "sqp");
  if (!kind) return std::unexpected(kind.error());
  s.solver_kind = *kind == "csqp" ? SolverKind::csqp : SolverKind::sqp;
  auto qp = c.optional_table("csqp");
  if (!qp) return std::unexpected(qp.error());
  if (*qp) {
    if (s.solver_kind != SolverKind::csqp) {
      return std::unexpected(c.error("csqp", "sets the constrained solver, but solver = \"sqp\""));
    }
    auto iterations = (*qp)->get_int("qp_max_iterations", s.qp.qp_max_iterations, at_least(1));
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
                       ocp::Problem problem, Schedule schedule, ControllerSettings settings)
    : formulation_(std::move(formulation)),
      data_(formulation_->make_data()),
      problem_(std::move(problem)),
      schedule_(std::move(schedule)),
      settings_(std::move(settings)) {
  const int nq = static_cast<int>(formulation_->model().nq);
  const int nv = static_cast<int>(formulation_->model().nv);
  const int nx = formulation_->nx();
  for (auto* v : {&sum_q_, &last_q_, &plan_q_}) *v = Eigen::VectorXd::Zero(nq);
  for (auto* v : {&sum_v_, &last_v_, &plan_v_, &sum_tau_, &last_tau_, &plan_tau_, &tau_plan_}) {
    *v = Eigen::VectorXd::Zero(nv);
  }
  for (auto* v : {&x0_, &x_hat_, &dx_}) *v = Eigen::VectorXd::Zero(nx);
}

Result<std::unique_ptr<Controller>> Controller::make(std::unique_ptr<Formulation> formulation,
                                                     ocp::Problem problem, Schedule schedule,
                                                     ControllerSettings settings) {
  assert(formulation != nullptr);
  if (problem.horizon() != schedule.settings().horizon) {
    return fail(ErrorKind::invalid_argument,
                "the problem has " + std::to_string(problem.horizon()) + " nodes, the schedule " +
                    std::to_string(schedule.settings().horizon));
  }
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
                                        std::move(schedule), std::move(settings));
  if (auto s = c->bind_costs(); !s) return std::unexpected(s.error());
  if (c->settings_.solver_kind == SolverKind::csqp) {
    c->solver_ =
        std::make_unique<solver::CsqpSolver>(c->problem_, c->settings_.solver, c->settings_.qp);
  } else {
    c->solver_ = std::make_unique<solver::SqpSolver>(c->problem_, c->settings_.solver);
  }
  return c;
}

Status Controller::bind_costs() {
  const int n = problem_.horizon();
  const auto names = schedule_.cost_names();
  costs_.assign(static_cast<std::size_t>(n) + 1, std::vector<ocp::Cost*>(names.size(), nullptr));
  for (std::size_t i = 0; i < names.size(); ++i) {
    bool found = false;
    for (int k = 0; k <= n; ++k) {
      ocp::Action& a = k < n ? problem_.running(k) : problem_.terminal();
      ocp::Cost* cost = a.find_cost(names[i]);
      costs_[static_cast<std::size_t>(k)][i] = cost;
      if (cost == nullptr) continue;
      found = true;
      for (const Phase& p : schedule_.phases()) {
        const auto& w = p.costs[i].axes_weights;
        if (w.size() != 0 && w.size() != cost->axes_weights().size()) {
          return fail(ErrorKind::config, "phase '" + p.name + "' gives the cost term '" + names[i] +
                                             "' " + std::to_string(w.size()) +
                                             " axes weights; it has " +
                                             std::to_string(cost->axes_weights().size()));
        }
      }
    }
    if (!found) {
      return fail(ErrorKind::config, "the task schedules the cost term '" + names[i] +
                                         "' but the problem has no term of that name");
    }
  }
  const ScheduleSettings& s = schedule_.settings();
  translation_ = schedule_.cost_index(s.translation_cost);
  rotation_ = schedule_.cost_index(s.rotation_cost);
  force_ = schedule_.cost_index(s.force_cost);
  // The references' sizes: translation 3, rotation 9 (column-major), force one per contact axis.
  const auto check_size = [&](std::optional<std::size_t> i, std::string_view what,
                              std::initializer_list<Eigen::Index> sizes) -> Status {
    if (!i) return {};
    for (const auto& node : costs_) {
      const ocp::Cost* cost = node[*i];
      if (cost == nullptr) continue;
      const Eigen::Index size = cost->reference().size();
      if (std::ranges::find(sizes, size) == sizes.end()) {
        return fail(ErrorKind::config, "the " + std::string(what) + " cost term '" +
                                           std::string(names[*i]) + "' has a reference of size " +
                                           std::to_string(size));
      }
    }
    return {};
  };
  if (auto st = check_size(translation_, "translation", {3}); !st) return st;
  if (auto st = check_size(rotation_, "rotation", {9}); !st) return st;
  if (auto st = check_size(force_, "force", {1, 3}); !st) return st;
  if (force_) {
    for (const auto& node : costs_) {
      if (node[*force_] != nullptr)
        reference_ = Eigen::VectorXd::Zero(node[*force_]->reference().size());
    }
  }
  for (const std::string& name : settings_.offline_disable) {
    const auto i = schedule_.cost_index(name);
    if (!i) {
      std::vector<std::string> candidates(names.begin(), names.end());
      return fail(ErrorKind::config, "controller.offline_disable names no cost term '" + name +
                                         "'" + did_you_mean(name, candidates));
    }
    for (const auto& node : costs_) {
      if (node[*i] != nullptr) offline_off_.push_back(node[*i]);
    }
  }
  return {};
}

void Controller::apply_schedule() {
  const int n = problem_.horizon();
  const auto count = schedule_.cost_names().size();
  for (int k = 0; k <= n; ++k) {
    ocp::Action& a = k < n ? problem_.running(k) : problem_.terminal();
    a.contact().active = schedule_.contact_at_node(k);
    a.contact().anchor = schedule_.anchor();
    const auto& node = costs_[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < count; ++i) {
      ocp::Cost* cost = node[i];
      if (cost == nullptr) continue;
      const double w = schedule_.weight_at_node(i, k);
      cost->set_active(w > 0.0);
      cost->set_weight(w);
      const CostSetting& s = schedule_.cost_at_node(i, k);
      if (s.axes_weights.size() != 0) cost->set_axes_weights(s.axes_weights);
    }
    if (translation_ && node[*translation_] != nullptr) {
      const Eigen::Vector3d p = schedule_.translation_reference(k);
      node[*translation_]->set_reference(p);
    }
    if (rotation_ && node[*rotation_] != nullptr) {
      const Eigen::Matrix3d& r = schedule_.rotation_reference();
      node[*rotation_]->set_reference(Eigen::Map<const Eigen::VectorXd>(r.data(), 9));
    }
    if (force_ && node[*force_] != nullptr) {
      reference_.setZero();
      reference_[reference_.size() - 1] = schedule_.force_reference(k);  // z, the last axis
      node[*force_]->set_reference(reference_);
    }
  }
  p_ref_ = schedule_.translation_reference(0);
  force_ref_ = schedule_.force_reference(0);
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

const solver::SolveReport& Controller::start(const Measurement& m) {
  observe(m);
  update_x0();
  schedule_.begin_plan(0.0, formulation_->contact_position(*data_, x0_));
  apply_schedule();
  // The offline solve: no contact, no task costs; a guess at rest at x0 with u = tau_g(q0).
  const int n = problem_.horizon();
  for (int k = 0; k <= n; ++k) {
    (k < n ? problem_.running(k) : problem_.terminal()).contact().active = false;
  }
  for (ocp::Cost* c : offline_off_) c->set_active(false);
  formulation_->measurement_to_state(*data_, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_},
                                     problem_.running(0).contact(), x0_);
  problem_.set_x0(x0_);
  std::vector<Eigen::VectorXd> xs(static_cast<std::size_t>(n) + 1, x0_);
  std::vector<Eigen::VectorXd> us(static_cast<std::size_t>(n),
                                  Eigen::VectorXd::Zero(formulation_->nu()));
  formulation_->initial_control(*data_, x0_, problem_.running(0).contact(), Eigen::Vector3d::Zero(),
                                us[0]);
  std::fill(us.begin() + 1, us.end(), us[0]);
  solver_->set_initial_guess(xs, us);
  solver::SqpOptions offline = settings_.solver;
  offline.max_iterations = std::max(1, settings_.offline_iterations);
  solver_->set_options(offline);
  const solver::SolveReport& report = solver_->solve();
  solver_->set_options(settings_.solver);
  store_command();
  plans_ = 0;
  return report;
}

const solver::SolveReport& Controller::plan(double t) {
  update_x0();
  schedule_.begin_plan(t, formulation_->contact_position(*data_, x0_));
  apply_schedule();
  // Node 0's contact mode may have changed: a force state is 0 out of contact.
  formulation_->measurement_to_state(*data_, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_},
                                     problem_.running(0).contact(), x0_);
  problem_.set_x0(x0_);
  // The offline solve was at t = 0: the first plan starts from it unshifted.
  if (plans_ > 0) solver_->shift();
  const solver::SolveReport& report = solver_->solve();
  store_command();
  ++plans_;
  return report;
}

void Controller::store_command() {
  const auto& xs = solver_->xs();
  const auto& us = solver_->us();
  formulation_->command(*data_, xs, us, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_},
                        tau_plan_);
}

void Controller::command(const Measurement& newest, Eigen::Ref<Eigen::VectorXd> tau) {
  tau = tau_plan_;
  if (settings_.command != CommandMode::riccati) return;
  // u = u0* + K0 (x_hat - x0*): the first node's optimal feedback, at the plant rate.
  formulation_->measurement_to_state(*data_, newest, problem_.running(0).contact(), x_hat_);
  dx_ = x_hat_ - solver_->xs()[0];
  tau.noalias() += solver_->K0() * dx_;
}

}  // namespace ffmpc::mpc
