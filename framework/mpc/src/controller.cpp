#include "ffmpc/mpc/controller.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ffmpc::mpc {
namespace {

// The keys of [controller] read_controller_settings reads. The counts are bounded so that they
// fit the solver's ints.
struct SettingsKeys {
  double rate_hz = ControllerSettings{}.rate_hz;
  std::string command = "hold", x0 = "average";
  int offline_iterations = ControllerSettings{}.offline_iterations;
  std::optional<std::vector<std::string>> offline_disable;
  int max_bad_plans = ControllerSettings{}.max_bad_plans;
  std::string solver = ControllerSettings{}.solver;
  static void declare(Declaration<SettingsKeys>& d) {
    d.key("rate_hz", &SettingsKeys::rate_hz).bounds(positive()).unit("Hz").doc("re-planning rate");
    d.key("command", &SettingsKeys::command)
        .choices({"hold", "riccati"})
        .doc("the torque between plans: u0* held, or u0* + K0 (x̂ ⊖ x0*)");
    d.key("x0", &SettingsKeys::x0)
        .choices({"average", "newest"})
        .doc("x0 from the mean of the measurements since the last plan, or the newest");
    d.key("offline_iterations", &SettingsKeys::offline_iterations)
        .bounds(in(0, 100000))
        .doc("SQP iterations of the offline solve at t = 0");
    d.key("offline_disable", &SettingsKeys::offline_disable)
        .doc("cost terms (names) off in the offline solve; absent: the task's choice");
    d.key("max_bad_plans", &SettingsKeys::max_bad_plans)
        .bounds(in(1, 1000000))
        .doc("consecutive bad plans before a safe hold");
    d.key("solver", &SettingsKeys::solver).doc("the solver: a registry entry of kind solver");
  }
};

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

Result<ControllerSettings> read_controller_settings(const ConfigView& c) {
  SettingsKeys k = FFMPC_TRY(parse<SettingsKeys>(c));
  ControllerSettings s;
  s.rate_hz = k.rate_hz;
  s.command = k.command == "riccati" ? CommandMode::riccati : CommandMode::hold;
  s.x0 = k.x0 == "newest" ? InitialStateFilter::newest : InitialStateFilter::average;
  s.offline_iterations = k.offline_iterations;
  s.offline_disable = std::move(k.offline_disable);
  s.max_bad_plans = k.max_bad_plans;
  s.solver = std::move(k.solver);
  return s;
}

KeyList controller_settings_keys() {
  return keys<SettingsKeys>();
}

Controller::Controller(Key /*only make()*/, std::unique_ptr<Formulation> formulation,
                       ocp::Problem problem, std::unique_ptr<Task> task,
                       ControllerSettings settings)
    : formulation_(std::move(formulation)),
      data_(formulation_->make_data()),
      problem_(std::move(problem)),
      task_(std::move(task)),
      settings_(std::move(settings)) {
  const int nq = formulation_->model().nq;
  const int nv = formulation_->model().nv;
  const int nx = formulation_->nx();
  for (auto* v : {&sum_q_, &last_q_, &plan_q_}) *v = Eigen::VectorXd::Zero(nq);
  for (auto* v : {&sum_v_, &last_v_, &plan_v_, &sum_tau_, &last_tau_, &plan_tau_, &tau_plan_}) {
    *v = Eigen::VectorXd::Zero(nv);
  }
  x_hat_ = Eigen::VectorXd::Zero(nx);
  dx_ = Eigen::VectorXd::Zero(formulation_->state()->ndx());
}

Result<std::unique_ptr<Controller>> Controller::make(std::unique_ptr<Formulation> formulation,
                                                     ocp::Problem problem,
                                                     std::unique_ptr<Task> task,
                                                     ControllerSettings settings,
                                                     const SolverMaker& make_solver) {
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
  auto c = std::make_unique<Controller>(Key{}, std::move(formulation), std::move(problem),
                                        std::move(task), std::move(settings));
  auto nodes =
      TaskNodes::make(*c->formulation_, c->problem_, *c->task_, c->settings_.offline_disable);
  if (!nodes) return std::unexpected(std::move(nodes.error()));
  c->nodes_.emplace(std::move(*nodes));
  auto made = make_solver(c->problem_);
  if (!made) return std::unexpected(std::move(made.error()));
  c->solver_ = std::move(*made);
  c->max_iterations_ = c->solver_->max_iterations();
  // The good and shifted plans have the solver's sizes: copying a plan allocates nothing.
  c->good_ = c->shifted_ = c->solver_->plan();
  return c;
}

TaskNodes::TaskNodes(const Formulation& formulation, ocp::Problem& problem, Task& task)
    : formulation_(&formulation),
      problem_(&problem),
      task_(&task),
      data_(formulation.make_data()),
      plan_(problem),
      x0_(Eigen::VectorXd::Zero(formulation.nx())) {}

Result<TaskNodes> TaskNodes::make(const Formulation& formulation, ocp::Problem& problem, Task& task,
                                  const std::optional<std::vector<std::string>>& offline_disable) {
  TaskNodes out(formulation, problem, task);
  const int n = problem.horizon();
  const std::vector<std::string> names = cost_term_names(problem);
  out.costs_.assign(static_cast<std::size_t>(n) + 1,
                    std::vector<ocp::Cost*>(names.size(), nullptr));
  for (int k = 0; k <= n; ++k) {
    ocp::Action& a = k < n ? problem.running(k) : problem.terminal();
    for (std::size_t i = 0; i < names.size(); ++i) {
      out.costs_[static_cast<std::size_t>(k)][i] = a.find_cost(names[i]);
    }
  }
  const auto disable_term = [&](std::size_t i) {
    for (const auto& node : out.costs_) {
      if (node[i] != nullptr) out.offline_off_.push_back(node[i]);
    }
  };
  if (!offline_disable) {
    for (const CostHandle h : task.offline_disabled()) disable_term(h.index());
    return out;
  }
  for (const std::string& name : *offline_disable) {
    const auto it = std::ranges::find(names, name);
    if (it == names.end()) {
      return fail(ErrorKind::config, "controller.offline_disable names no cost term '" + name +
                                         "'" + did_you_mean(name, names));
    }
    disable_term(static_cast<std::size_t>(it - names.begin()));
  }
  return out;
}

void TaskNodes::prepare(double t, const Measurement& m) {
  formulation_->measurement_to_state(*data_, m, problem_->running(0).contact(), x0_);
  task_->update({t, m, formulation_->contact_position(*data_, x0_)}, plan_);
  const int n = problem_->horizon();
  for (int k = 0; k <= n; ++k) {
    ocp::Action& a = k < n ? problem_->running(k) : problem_->terminal();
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
  // Node 0's contact mode may have changed: a force state is 0 out of contact.
  formulation_->measurement_to_state(*data_, m, problem_->running(0).contact(), x0_);
  problem_->set_x0(x0_);
}

void TaskNodes::prepare_offline(const Measurement& m) {
  // No contact, no task costs.
  const int n = problem_->horizon();
  for (int k = 0; k <= n; ++k) {
    (k < n ? problem_->running(k) : problem_->terminal()).contact().active = false;
  }
  for (ocp::Cost* c : offline_off_) c->set_active(false);
  formulation_->measurement_to_state(*data_, m, problem_->running(0).contact(), x0_);
  problem_->set_x0(x0_);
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
}

void Controller::set_rest_guess() {
  formulation_->rest_guess(*data_, nodes_->x0(), problem_.running(0).contact(), shifted_.xs,
                           shifted_.us);
  solver_->set_initial_guess(shifted_.xs, shifted_.us);
}

const solver::SolveReport& Controller::start(const Measurement& m) {
  observe(m);
  update_x0();
  // The offline solve: no contact, no task costs; a guess at rest at x0 with u = tau_g(q0).
  const Measurement x0{plan_q_, plan_v_, plan_tau_, plan_force_};
  nodes_->prepare(0.0, x0);
  nodes_->prepare_offline(x0);
  set_rest_guess();
  solver_->set_max_iterations(std::max(1, settings_.offline_iterations));
  const solver::SolveReport& report = solver_->solve(0.0);
  solver_->set_max_iterations(max_iterations_);
  conclude(report, 0.0);
  plans_ = 0;
  return report;
}

const solver::SolveReport& Controller::plan(double t) {
  update_x0();
  nodes_->prepare(t, Measurement{plan_q_, plan_v_, plan_tau_, plan_force_});
  // The offline solve was at t = 0: the first plan starts from it unshifted.
  if (plans_ > 0) solver_->shift();
  const solver::SolveReport& report = solver_->solve(t);
  conclude(report, t);
  ++plans_;
  return report;
}

bool Controller::is_good(const solver::SolveReport& report) const {
  const solver::Plan& p = solver_->plan();
  return !report.failed && std::isfinite(report.cost) && std::isfinite(report.kkt) &&
         all_finite(p.us) && all_finite(p.xs) &&
         std::ranges::all_of(p.K, [](const Eigen::MatrixXd& k) { return k.allFinite(); });
}

void Controller::conclude(const solver::SolveReport& report, double t) {
  if (is_good(report)) {
    good_ = solver_->plan();
    has_good_ = true;
    status_ = PlanStatus::good;
    bad_streak_ = 0;
    commanded_ = &good_;
    store_command(good_);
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
    shift_good_plan(t);
    solver_->set_initial_guess(shifted_.xs, shifted_.us);
  }
  if (status_ == PlanStatus::fallback) {
    commanded_ = &shifted_;
    store_command(shifted_);
  } else {
    tau_plan_.setZero();
  }
}

void Controller::shift_good_plan(double t) {
  // Node j of the shifted plan is the good plan at j + elapsed / dt nodes, linear between nodes
  // and held after the last (x is a vector: fixed-base robots, docs/protocol.md); the gains are
  // the good plan's.
  const double s = std::max(0.0, (t - good_.start_time) / formulation_->dt());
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
  for (std::size_t j = 0; j < shifted_.xs.size(); ++j) at(good_.xs, j, shifted_.xs[j]);
  for (std::size_t j = 0; j < shifted_.us.size(); ++j) at(good_.us, j, shifted_.us[j]);
  shifted_.K = good_.K;
  shifted_.dt = good_.dt;
  shifted_.start_time = t;
}

void Controller::store_command(const solver::Plan& plan) {
  formulation_->command(*data_, plan.xs, plan.us,
                        Measurement{plan_q_, plan_v_, plan_tau_, plan_force_}, tau_plan_);
}

void Controller::command(const Measurement& newest, Eigen::Ref<Eigen::VectorXd> tau) {
  tau = tau_plan_;
  if (status_ == PlanStatus::safe_hold || settings_.command != CommandMode::riccati) return;
  // u = u0* + K0 (x_hat ⊖ x0*): the first node's optimal feedback, at the plant rate.
  formulation_->measurement_to_state(*data_, newest, problem_.running(0).contact(), x_hat_);
  formulation_->state()->difference(commanded_->xs[0], x_hat_, dx_);
  tau.noalias() += commanded_->K[0] * dx_;
}

}  // namespace ffmpc::mpc
