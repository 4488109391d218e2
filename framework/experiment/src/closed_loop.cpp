#include "ffmpc/experiment/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "ffmpc/core/try.hpp"

namespace ffmpc::experiment {
namespace {

// The first non-finite field of a measurement ("q", "v", "tau", "contact_force"), or "".
std::string_view non_finite_field(const plant::Measurement& m) {
  if (!m.q.allFinite()) return "q";
  if (!m.v.allFinite()) return "v";
  if (!m.tau.allFinite()) return "tau";
  if (!m.contact_force.allFinite() || !std::isfinite(m.normal_force)) return "contact_force";
  return {};
}

}  // namespace

Status check_finite(const plant::Measurement& m, std::int64_t cycle) {
  if (const std::string_view field = non_finite_field(m); !field.empty()) {
    return fail(ErrorKind::runtime,
                fmt::format("cycle {} (t = {:.4f} s): the plant's measurement has a non-finite {}; "
                            "the run is stopped",
                            cycle, m.time, field));
  }
  return {};
}

Status check_finite_command(Eigen::Ref<const Eigen::VectorXd> tau, std::int64_t cycle, double t) {
  if (!tau.allFinite()) {
    return fail(ErrorKind::runtime,
                fmt::format("cycle {} (t = {:.4f} s): the controller's command is not finite; the "
                            "run is stopped",
                            cycle, t));
  }
  return {};
}

Result<int> plan_divider(double plant_rate_hz, double controller_rate_hz,
                         const ConfigView& controller) {
  const double ratio = plant_rate_hz / controller_rate_hz;
  const int divider = static_cast<int>(std::lround(ratio));
  if (divider < 1 || std::abs(ratio - divider) > 1e-9) {
    return std::unexpected(controller.error(
        "rate_hz", "must divide the plant's rate (" + std::to_string(plant_rate_hz) + " Hz)"));
  }
  return divider;
}

namespace {

// The plant side of `root` with `outline` for its controller: what from_config and
// build_plant_side share.
Result<PlantSide> assemble_plant_side(const ConfigView& root, const plugin::Registry& registry,
                                      multibody::RobotSetup robot, mpc::ControllerOutline outline) {
  auto plant = plant::build_plant(root, registry, robot);
  if (!plant) return std::unexpected(plant.error());
  auto divider = plan_divider(plant->plant->rate_hz(), outline.rate_hz, *root.table("controller"));
  if (!divider) return std::unexpected(divider.error());
  auto metrics = read_metrics_settings(root);
  if (!metrics) return std::unexpected(metrics.error());
  return PlantSide{std::move(robot), std::move(*plant), std::move(outline), *divider, *metrics};
}

Result<multibody::RobotSetup> read_robot_of(const ConfigView& root,
                                            const multibody::FileTexts* texts) {
  auto robot_view = root.table("robot");
  if (!robot_view) return std::unexpected(robot_view.error());
  return multibody::read_robot(*robot_view, texts);
}

}  // namespace

Status refuse_plans_log(const ConfigView& root, std::string_view why) {
  const std::optional<ConfigView> view = FFMPC_TRY(root.optional_table("log"));
  if (!view) return {};
  const LogSettings log = FFMPC_TRY(parse<LogSettings>(*view));
  FFMPC_TRY(view->finish());
  if (log.plans) return std::unexpected(view->error("plans", std::string(why)));
  return {};
}

Result<PlantSide> build_plant_side(const ConfigView& root, const plugin::Registry& registry,
                                   const multibody::FileTexts* texts) {
  FFMPC_TRY(refuse_plans_log(root, kSplitRunPlans));
  auto robot = read_robot_of(root, texts);
  if (!robot) return std::unexpected(robot.error());
  auto outline = mpc::read_controller_outline(root);
  if (!outline) return std::unexpected(outline.error());
  return assemble_plant_side(root, registry, std::move(*robot), std::move(*outline));
}

Experiment::Experiment(PlantSide plant, std::unique_ptr<mpc::Controller> controller,
                       LogSettings log)
    : plant_(std::move(plant)), controller_(std::move(controller)), log_(log) {}

Result<std::unique_ptr<Experiment>> Experiment::from_config(const ConfigView& root,
                                                            const plugin::Registry& registry,
                                                            const multibody::FileTexts* texts) {
  // [transport] is for `ffmpc plant` and `ffmpc controller`; one process reads none of it.
  root.ignore("transport");
  auto robot = read_robot_of(root, texts);
  if (!robot) return std::unexpected(robot.error());
  auto controller = mpc::build_controller(root, registry, *robot);
  if (!controller) return std::unexpected(controller.error());
  mpc::ControllerOutline outline{std::string((*controller)->formulation().name()),
                                 (*controller)->settings().rate_hz};
  auto plant = assemble_plant_side(root, registry, std::move(*robot), std::move(outline));
  if (!plant) return std::unexpected(plant.error());
  auto log = read_log_settings(root);
  if (!log) return std::unexpected(log.error());
  return std::make_unique<Experiment>(std::move(*plant), std::move(*controller), *log);
}

ControllerCycle::ControllerCycle(mpc::Controller& controller, int plan_divider,
                                 double plant_rate_hz, RunLog* log)
    : controller_(controller), plan_divider_(plan_divider), rate_(plant_rate_hz), log_(log) {}

const solver::SolveReport& ControllerCycle::start(const mpc::Measurement& m) {
  const solver::SolveReport& offline = controller_.start(m);
  st_.offline_iterations = offline.iterations;
  st_.offline_kkt = offline.kkt;
  return offline;
}

const solver::SolveReport& ControllerCycle::plan(double t) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const solver::SolveReport& report = controller_.plan(t);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  iterations_ = report.iterations;
  kkt_ = report.kkt;
  if (log_ != nullptr) {
    log_->write_timing(t, seconds, iterations_, kkt_);
    log_->write_plan(controller_);
  }
  ++st_.plans;
  st_.converged += report.converged ? 1 : 0;
  sum_iterations_ += iterations_;
  st_.max_iterations = std::max(st_.max_iterations, iterations_);
  sum_kkt_ += kkt_;
  st_.max_kkt = std::max(st_.max_kkt, kkt_);
  sum_ms_ += 1e3 * seconds;
  st_.max_solve_ms = std::max(st_.max_solve_ms, 1e3 * seconds);
  return report;
}

void ControllerCycle::cycle(std::int64_t i, const mpc::Measurement& m,
                            Eigen::Ref<Eigen::VectorXd> tau) {
  controller_.observe(m);
  if (plans_at(i)) (void)plan(static_cast<double>(i) / rate_);
  controller_.command(m, tau);
  count_command(i);
}

void PlanCounts::add(std::int64_t cycle, mpc::PlanStatus status) {
  if (status == mpc::PlanStatus::fallback) ++fallback;
  if (status == mpc::PlanStatus::safe_hold) ++safe_hold;
  if (status == mpc::PlanStatus::good) {
    bad_since_cycle.reset();
    safe_hold_since_cycle.reset();
  } else {
    if (!first_bad_cycle) first_bad_cycle = cycle;
    if (!bad_since_cycle) bad_since_cycle = cycle;
    if (status == mpc::PlanStatus::safe_hold && !safe_hold_since_cycle) {
      safe_hold_since_cycle = cycle;
    }
  }
  last = status;
}

std::optional<std::string> plan_failure(const PlanCounts& c) {
  if (c.last == mpc::PlanStatus::fallback) {
    return fmt::format(
        "the run ended commanding from the last good plan: the plans were bad from cycle {} on",
        c.bad_since_cycle.value_or(0));
  }
  if (c.last == mpc::PlanStatus::safe_hold) {
    return fmt::format(
        "the run ended in a safe hold (the plant's safe torque) from cycle {} on; the plans were "
        "bad from cycle {} on",
        c.safe_hold_since_cycle.value_or(0), c.bad_since_cycle.value_or(0));
  }
  return std::nullopt;
}

std::string plans_text(const RunSummary& s) {
  const PlanCounts& c = s.plans;
  std::string text;
  if (c.first_bad_cycle) {
    text = fmt::format("plans: {}{} cycles from the last good plan, {} cycles in a safe hold\n",
                       s.controller_plans ? fmt::format("{} bad plans, ", s.bad_plans) : "",
                       c.fallback, c.safe_hold);
  }
  if (const auto failure = plan_failure(c)) {
    text += fmt::format("failed: {} (summary.json, plans)\n", *failure);
  }
  return text;
}

namespace {

Json tracking_json(const TrackingErrors& e) {
  return {{"E_P_mm", e.position_error_mm}, {"E_lambda_N", e.force_error_n}, {"cycles", e.cycles}};
}

Json counts_json(const PlanCounts& c, std::string_view unit) {
  Json o = {{"ok", !plan_failure(c)},
            {"ended_in", mpc::to_string(c.last)},
            {fmt::format("fallback_{}", unit), c.fallback},
            {fmt::format("safe_hold_{}", unit), c.safe_hold}};
  if (c.first_bad_cycle) o["first_bad_cycle"] = *c.first_bad_cycle;
  if (c.bad_since_cycle) o["bad_since_cycle"] = *c.bad_since_cycle;
  if (c.safe_hold_since_cycle) o["safe_hold_since_cycle"] = *c.safe_hold_since_cycle;
  return o;
}

}  // namespace

Json plans_json(const RunSummary& s) {
  Json o = counts_json(s.plans, "cycles");
  if (s.controller_plans) {
    Json c = counts_json(*s.controller_plans, "commands");
    c["bad_plans"] = s.bad_plans;
    o["controller"] = std::move(c);
  }
  return o;
}

SolverStatistics ControllerCycle::statistics() const {
  SolverStatistics st = st_;
  if (st.plans > 0) {
    st.mean_iterations = sum_iterations_ / st.plans;
    st.mean_kkt = sum_kkt_ / st.plans;
    st.mean_solve_ms = sum_ms_ / st.plans;
  }
  return st;
}

Status InProcessChannel::start(const plant::Measurement& m0) {
  (void)cycle_.start(to_mpc(m0));
  return {};
}

Status InProcessChannel::exchange(std::int64_t i, double /*t*/, const plant::Measurement& m,
                                  Eigen::Ref<Eigen::VectorXd> tau) {
  cycle_.cycle(i, to_mpc(m), tau);
  return {};
}

ClosedLoop::ClosedLoop(PlantSide& p, CommandChannel& channel, RunLog& log,
                       const RunControl& control)
    : p_(p),
      channel_(channel),
      log_(log),
      control_(control),
      cycles_(static_cast<std::int64_t>(std::llround(p.plant.duration * p.plant.plant->rate_hz()))),
      progress_every_(std::max<std::int64_t>(1, cycles_ / 100)),
      metrics_(p.plant.plant->nv(), p.metrics) {
  const int nv = p.plant.plant->nv();
  sample_.tau_meas = Eigen::VectorXd::Zero(nv);
  sample_.tau_des = Eigen::VectorXd::Zero(nv);
}

Status ClosedLoop::start() {
  wall_start_ = std::chrono::steady_clock::now();
  plant::ImperfectPlant& plant = *p_.plant.plant;
  if (auto s = plant.reset(p_.robot.q0, p_.robot.v0, p_.plant.seed); !s) return s;
  if (auto s = check_finite(plant.measurement(), 0); !s) return s;
  return channel_.start(plant.measurement());
}

bool ClosedLoop::running() {
  if (stopped_ || i_ >= cycles_) return false;
  if (control_.stop != nullptr && control_.stop->load(std::memory_order_relaxed)) {
    interrupted_ = true;
    stopped_ = true;
    return false;
  }
  return true;
}

double ClosedLoop::time() const {
  return static_cast<double>(i_) / p_.plant.plant->rate_hz();
}

const plant::Measurement& ClosedLoop::measurement() const {
  return p_.plant.plant->measurement();
}

Status ClosedLoop::step(Eigen::Ref<const Eigen::VectorXd> tau) {
  plant::ImperfectPlant& plant = *p_.plant.plant;
  if (auto s = check_finite_command(tau, i_, time()); !s) {
    (void)log_.flush();
    return s;
  }
  const mpc::PlanStatus status = channel_.plan_status();
  plans_.add(i_, status);
  const bool hold = status == mpc::PlanStatus::safe_hold || channel_.safe_torque();
  if (hold) {
    plant.step_safe_hold();
  } else {
    plant.step(tau);
  }

  const plant::PlantState& s = plant.true_state();
  const plant::Measurement& sensed = plant.measurement();
  const TaskReferences refs = channel_.references();
  row_.t = s.time;
  row_.q = s.q;
  row_.v = s.v;
  // In a safe hold the desired torque is the plant's safe torque.
  if (hold) {
    row_.tau_des = plant.requested_torque();
  } else {
    row_.tau_des = tau;
  }
  row_.tau_meas = plant.applied_torque();
  row_.tau_requested = plant.requested_torque();
  row_.lambda_true_z = s.normal_force;
  row_.lambda_meas_z = sensed.normal_force;
  row_.lambda_ref_z = refs.normal_force;
  row_.p = s.contact_position;
  row_.p_ref = refs.position;
  row_.push_force = plant.disturbances().force();
  row_.push_torque = plant.disturbances().torque();
  row_.sqp_iterations = channel_.iterations();
  row_.kkt = channel_.kkt();
  log_.write(row_);
  // A row that cannot be written ends the run (the file named), rather than a run whose log
  // silently lacks its end.
  if (auto s = log_.status(); !s) return s;

  sample_.t = s.time;
  sample_.p = s.contact_position;
  sample_.p_ref = row_.p_ref;
  sample_.lambda_z = s.normal_force;
  sample_.lambda_ref_z = row_.lambda_ref_z;
  sample_.tau_meas = row_.tau_meas;
  sample_.tau_des = row_.tau_des;
  sample_.pushed = plant.disturbances().active();
  metrics_.add(sample_);
  ++i_;
  if (control_.progress && i_ % progress_every_ == 0) control_.progress(s.time, p_.plant.duration);
  // The next cycle's measurement (the controller's input) must be finite: a NaN from the
  // simulator or a sensor ends the run here, naming the cycle, rather than reaching the robot.
  if (auto f = check_finite(sensed, i_); !f) {
    (void)log_.flush();
    return f;
  }
  auto go_on = channel_.after_step(i_ - 1);
  if (!go_on) {
    (void)log_.flush();
    return std::unexpected(go_on.error());
  }
  if (!*go_on) stopped_ = true;
  return {};
}

Result<RunSummary> ClosedLoop::finish() {
  if (auto f = log_.sync(); !f) return std::unexpected(f.error());
  RunSummary summary;
  summary.duration = p_.plant.duration;
  summary.interrupted = interrupted_;
  summary.plant_cycles = i_;
  summary.t_end = static_cast<double>(i_) / p_.plant.plant->rate_hz();
  summary.completed = i_ == cycles_;
  summary.metrics = metrics_.result();
  summary.plans = plans_;
  if (const auto& safety = p_.plant.plant->safety()) summary.safety = safety->counts();
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  summary.real_time_factor = summary.wall_seconds > 0 ? summary.t_end / summary.wall_seconds : 0;
  return summary;
}

Result<RunSummary> run_closed_loop(PlantSide& p, CommandChannel& channel, RunLog& log,
                                   const RunControl& control) {
  ClosedLoop loop(p, channel, log, control);
  if (auto s = loop.start(); !s) return std::unexpected(s.error());
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(p.plant.plant->nv());
  while (loop.running()) {
    if (auto s = channel.exchange(loop.cycle(), loop.time(), loop.measurement(), tau); !s) {
      loop.abandon();
      return std::unexpected(s.error());
    }
    if (auto s = loop.step(tau); !s) return std::unexpected(s.error());
  }
  return loop.finish();
}

Result<RunSummary> Experiment::run(RunLog& log, const RunControl& control) {
  InProcessChannel channel(*controller_, plant_.plan_divider, plant_.plant.plant->rate_hz(), &log);
  auto summary = run_closed_loop(plant_, channel, log, control);
  if (!summary) return summary;
  summary->solver = channel.cycle().statistics();
  summary->controller_plans = channel.cycle().plan_counts();
  summary->bad_plans = controller_->bad_plans();
  return summary;
}

Json safety_json(const RunSummary& s) {
  Json o = {{"enabled", s.safety.has_value()}};
  if (!s.safety) return o;
  const plant::SafetyCounts& c = *s.safety;
  o["ok"] = !safety_failure(s);
  o["command_accepted"] = c.command_accepted;
  o["rejected_commands"] = c.rejected_commands;
  o["clamped_cycles"] = c.clamped_cycles;
  o["rate_limited_cycles"] = c.rate_limited_cycles;
  o["position_limit_cycles"] = c.position_limit_cycles;
  o["velocity_limit_cycles"] = c.velocity_limit_cycles;
  o["safe_cycles"] = c.safe_cycles;
  o["safe_cycles_after_command"] = c.safe_cycles_after_command;
  if (c.first_safe_cycle) o["safe_mode_cycle"] = *c.first_safe_cycle;
  return o;
}

std::string safety_text(const RunSummary& s) {
  if (!s.safety) return "safety: off (plant.safety.enabled = false)\n";
  const plant::SafetyCounts& c = *s.safety;
  std::string text;
  if (c.events() > 0 || c.safe_cycles > 0) {
    text = fmt::format(
        "safety: {} rejected commands, {} clamped cycles, {} rate-limited cycles, "
        "{} cycles outside the position limits, {} beyond the velocity limits, {} "
        "safe-torque cycles\n",
        c.rejected_commands, c.clamped_cycles, c.rate_limited_cycles, c.position_limit_cycles,
        c.velocity_limit_cycles, c.safe_cycles);
  }
  if (const auto failure = safety_failure(s)) {
    text += fmt::format("failed: {} (summary.json, safety)\n", *failure);
  }
  return text;
}

std::optional<std::string> safety_failure(const RunSummary& s) {
  if (!s.safety) return std::nullopt;
  if (s.safety->safe_cycles_after_command > 0) {
    return fmt::format(
        "the plant applied its safe torque for {} cycles from cycle {} on (a joint "
        "limit was left)",
        s.safety->safe_cycles_after_command, s.safety->first_safe_cycle.value_or(0));
  }
  if (!s.safety->command_accepted && s.plant_cycles > 0) {
    return std::string("the plant accepted no command (every one beyond the reject limit)");
  }
  return std::nullopt;
}

Json summary_json(const RunSummary& s, const PlantSide& p) {
  Json o = {{"formulation", p.controller.formulation},
            {"seed", p.plant.seed},
            {"completed", s.completed},
            {"interrupted", s.interrupted},
            {"duration_s", s.duration},
            {"t_end_s", s.t_end},
            {"plant_cycles", s.plant_cycles},
            {"metric_cycles", s.metrics.cycles},
            {"E_P_mm", s.metrics.position_error_mm},
            {"E_lambda_N", s.metrics.force_error_n},
            {"lambda_max_N", s.metrics.force_max_n},
            {"t_break_pct", s.metrics.break_pct},
            {"E_tau_Nm", s.metrics.torque_error_nm}};
  if (p.metrics.period > 0.0) {
    Json periods = Json::array();
    for (const TrackingErrors& e : s.metrics.periods) periods.push_back(tracking_json(e));
    const PeriodStats st = period_stats(s.metrics.periods);
    o["periods"] = {{"period_s", p.metrics.period},       {"count", s.metrics.periods.size()},
                    {"E_P_mm_mean", st.position_mean_mm}, {"E_P_mm_std", st.position_std_mm},
                    {"E_lambda_N_mean", st.force_mean_n}, {"E_lambda_N_std", st.force_std_n},
                    {"each", std::move(periods)}};
  }
  if (s.metrics.pushes) {
    o["pushes"] = {{"window_s", p.metrics.push_window},
                   {"during", tracking_json(s.metrics.pushes->during)},
                   {"after", tracking_json(s.metrics.pushes->after)},
                   {"clear", tracking_json(s.metrics.pushes->clear)}};
  }
  o["solver"] = {{"plans", s.solver.plans},
                 {"converged_plans", s.solver.converged},
                 {"mean_iterations", s.solver.mean_iterations},
                 {"max_iterations", s.solver.max_iterations},
                 {"mean_kkt", s.solver.mean_kkt},
                 {"max_kkt", s.solver.max_kkt},
                 {"mean_solve_ms", s.solver.mean_solve_ms},
                 {"max_solve_ms", s.solver.max_solve_ms},
                 {"offline_iterations", s.solver.offline_iterations},
                 {"offline_kkt", s.solver.offline_kkt}};
  o["safety"] = safety_json(s);
  o["plans"] = plans_json(s);
  o["wall_s"] = s.wall_seconds;
  o["real_time_factor"] = s.real_time_factor;
  return o;
}

}  // namespace ffmpc::experiment
