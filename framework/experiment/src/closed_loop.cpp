#include "ffmpc/experiment/closed_loop.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "ffmpc/mpc/constraints.hpp"
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/mpc/schedule.hpp"
#include "ffmpc/multibody/urdf.hpp"
#include "ffmpc/ocp/action.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/ocp/standard_costs.hpp"
#include "ffmpc/plant/imperfection_config.hpp"

namespace ffmpc::experiment {
namespace {

Result<Eigen::VectorXd> read_vector(const ConfigView& view, std::string_view key, std::size_t size,
                                    std::optional<Eigen::VectorXd> fallback) {
  if (!view.has(key) && fallback) return *fallback;
  auto values = view.get_doubles(key);
  if (!values) return std::unexpected(values.error());
  if (values->size() != size) {
    return std::unexpected(
        view.error(key, "needs " + std::to_string(size) +
                            " values (one per joint of the reduced model), got " +
                            std::to_string(values->size())));
  }
  return Eigen::Map<const Eigen::VectorXd>(values->data(), std::ssize(*values));
}

// ImperfectPlant::create names the key of a bad setting (`plant.low_level_rate_hz`, ...) but has
// no view to say where it was written: the position of its entry of [plant].
Error at_plant_key(const ConfigView& plant, Error error) {
  std::string_view key;
  if (!error.context().empty()) key = error.context().front().key_path;
  if (key.starts_with("plant.")) key.remove_prefix(6);
  const SourcePosition p = plant.position(key.substr(0, key.find('.')));
  return std::move(error).at(p.file, p.line, p.column);
}

}  // namespace

Result<RobotSetup> read_robot(const ConfigView& robot, const FileTexts* texts) {
  auto urdf = robot.get_existing_path("urdf");
  if (!urdf) return std::unexpected(urdf.error());
  multibody::LockedJoints locked;
  auto lock = robot.optional_table("lock");
  if (!lock) return std::unexpected(lock.error());
  if (lock->has_value()) {
    for (const std::string& joint : (*lock)->keys()) {
      auto value = (*lock)->get_double(joint);
      if (!value) return std::unexpected(value.error());
      locked.emplace(joint, *value);
    }
  }
  // The snapshot's text of this URDF, if the caller has one; else the file is read.
  const std::string* text = nullptr;
  if (texts != nullptr) {
    const auto found = texts->find(std::filesystem::absolute(*urdf).lexically_normal());
    if (found != texts->end()) text = &found->second;
  }
  auto model = text != nullptr ? multibody::parse_urdf(*text, urdf->string(), locked)
                               : multibody::load_urdf(urdf->string(), locked);
  if (!model) return std::unexpected(robot.locate(std::move(model.error()), "urdf"));
  RobotSetup setup;
  setup.model = std::make_shared<const multibody::Model>(std::move(*model));
  auto frame_name = robot.get_string("contact_frame", "contact");
  if (!frame_name) return std::unexpected(frame_name.error());
  auto frame = setup.model->frame_id(*frame_name);
  if (!frame) return std::unexpected(robot.locate(std::move(frame.error()), "contact_frame"));
  setup.contact_frame = *frame;
  const auto nq = static_cast<std::size_t>(setup.model->nq);
  const auto nv = static_cast<std::size_t>(setup.model->nv);
  auto q0 = read_vector(robot, "q0", nq, std::nullopt);
  if (!q0) return std::unexpected(q0.error());
  auto v0 = read_vector(robot, "v0", nv, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nv)));
  if (!v0) return std::unexpected(v0.error());
  setup.q0 = std::move(*q0);
  setup.v0 = std::move(*v0);
  return setup;
}

Experiment::Experiment(Parts parts)
    : robot_(std::move(parts.robot)),
      controller_(std::move(parts.controller)),
      plant_(std::move(parts.plant)),
      duration_(parts.duration),
      seed_(parts.seed),
      plan_divider_(parts.plan_divider),
      formulation_name_(std::move(parts.formulation_name)) {}

Result<std::unique_ptr<Experiment>> Experiment::from_config(const ConfigView& root,
                                                            const plugin::Registry& registry,
                                                            const FileTexts* texts) {
  auto robot_view = root.table("robot");
  if (!robot_view) return std::unexpected(robot_view.error());
  auto robot = read_robot(*robot_view, texts);
  if (!robot) return std::unexpected(robot.error());

  // [controller]: the formulation and the solver.
  auto cv = root.table("controller");
  if (!cv) return std::unexpected(cv.error());
  auto settings = mpc::read_controller_settings(*cv);
  if (!settings) return std::unexpected(settings.error());
  auto horizon = cv->get_int("horizon", 5, at_least(1));
  if (!horizon) return std::unexpected(horizon.error());
  auto dt = cv->get_double("dt", 0.003, positive());
  if (!dt) return std::unexpected(dt.error());
  auto name = cv->get_string("formulation");
  if (!name) return std::unexpected(name.error());
  const mpc::FormulationContext context{robot->model, robot->contact_frame, *dt, settings->rate_hz,
                                        std::cref(registry)};
  auto formulation = registry.create<mpc::Formulation>(*name, context, *cv);
  if (!formulation)
    return std::unexpected(cv->locate(std::move(formulation.error()), "formulation"));

  // The task, then the cost terms of the nodes (a term is on the terminal node when some phase
  // gives it a terminal weight).
  auto schedule = mpc::Schedule::from_config(root, static_cast<int>(*horizon), *dt);
  if (!schedule) return std::unexpected(schedule.error());
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero((*formulation)->nx());
  x0.head(robot->q0.size()) = robot->q0;
  x0.segment(robot->q0.size(), robot->v0.size()) = robot->v0;
  // [controller.constraints]: the same on every node (the solver drops what a node cannot have).
  auto constraints = mpc::read_constraints(*cv, **formulation);
  if (!constraints) return std::unexpected(constraints.error());
  ocp::Action running((*formulation)->dynamics(), false);
  auto terminal = std::make_unique<ocp::Action>((*formulation)->dynamics(), true);
  if (auto s = running.set_constraints(*constraints); !s) return std::unexpected(s.error());
  if (auto s = terminal->set_constraints(*constraints); !s) return std::unexpected(s.error());
  auto problem = ocp::Problem::make(x0, running, static_cast<int>(*horizon), std::move(terminal));
  if (!problem) return std::unexpected(problem.error());
  auto cost_views = root.tables("cost");
  if (!cost_views) return std::unexpected(cost_views.error());
  const ocp::CostContext cost_context{robot->model, (*formulation)->dynamics()->signal_layout(),
                                      robot->contact_frame, robot->q0};
  for (const ConfigView& view : *cost_views) {
    if (auto s = ocp::add_configured_cost(*problem, view, registry, cost_context); !s) {
      return std::unexpected(s.error());
    }
  }
  std::string formulation_name((*formulation)->name());
  auto controller = mpc::Controller::make(std::move(*formulation), std::move(*problem),
                                          std::move(*schedule), std::move(*settings));
  if (!controller) return std::unexpected(controller.error());

  // [plant]: the plugin, the imperfections, the run's extent.
  auto pv = root.table("plant");
  if (!pv) return std::unexpected(pv.error());
  auto plugin_name = pv->get_string("plugin");
  if (!plugin_name) return std::unexpected(plugin_name.error());
  auto duration = pv->get_double("duration", 10.0, positive());
  if (!duration) return std::unexpected(duration.error());
  auto seed = pv->get_int("seed", 0, non_negative());
  if (!seed) return std::unexpected(seed.error());
  const plant::PlantSetup plant_setup{robot->model, robot->contact_frame};
  auto plant = registry.create<plant::Plant>(*plugin_name, *pv, plant_setup);
  if (!plant) return std::unexpected(pv->locate(std::move(plant.error()), "plugin"));
  const double plant_rate = (*plant)->rate_hz();
  auto imperfections = plant::read_imperfections(*pv, (*plant)->nv());
  if (!imperfections) return std::unexpected(imperfections.error());
  auto imperfect = plant::ImperfectPlant::create(std::move(*plant), *imperfections);
  if (!imperfect) return std::unexpected(at_plant_key(*pv, std::move(imperfect.error())));
  const double ratio = plant_rate / (*controller)->settings().rate_hz;
  const int divider = static_cast<int>(std::lround(ratio));
  if (divider < 1 || std::abs(ratio - divider) > 1e-9) {
    return std::unexpected(cv->error(
        "rate_hz", "must divide the plant's rate (" + std::to_string(plant_rate) + " Hz)"));
  }
  Parts parts{std::move(*robot),
              std::move(*controller),
              std::make_unique<plant::ImperfectPlant>(std::move(*imperfect)),
              *duration,
              static_cast<std::uint64_t>(*seed),
              divider,
              std::move(formulation_name)};
  return std::make_unique<Experiment>(std::move(parts));
}

ControllerCycle::ControllerCycle(mpc::Controller& controller, int plan_divider,
                                 double plant_rate_hz, RunLog* timing)
    : controller_(controller), plan_divider_(plan_divider), rate_(plant_rate_hz), timing_(timing) {}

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
  if (timing_ != nullptr) timing_->write_timing(t, seconds, iterations_, kkt_);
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

ClosedLoop::ClosedLoop(Experiment& e, CommandChannel& channel, RunLog& log,
                       const RunControl& control)
    : e_(e),
      channel_(channel),
      log_(log),
      control_(control),
      cycles_(static_cast<std::int64_t>(std::llround(e.duration() * e.plant().rate_hz()))),
      progress_every_(std::max<std::int64_t>(1, cycles_ / 100)),
      metrics_(e.plant().nv()) {
  const int nv = e.plant().nv();
  sample_.tau_meas = Eigen::VectorXd::Zero(nv);
  sample_.tau_des = Eigen::VectorXd::Zero(nv);
}

Status ClosedLoop::start() {
  wall_start_ = std::chrono::steady_clock::now();
  plant::ImperfectPlant& plant = e_.plant();
  if (auto s = plant.reset(e_.robot().q0, e_.robot().v0, e_.seed()); !s) return s;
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
  return static_cast<double>(i_) / e_.plant().rate_hz();
}

const plant::Measurement& ClosedLoop::measurement() const {
  return e_.plant().measurement();
}

Status ClosedLoop::step(Eigen::Ref<const Eigen::VectorXd> tau) {
  plant::ImperfectPlant& plant = e_.plant();
  plant.step(tau);

  const plant::PlantState& s = plant.true_state();
  const plant::Measurement& sensed = plant.measurement();
  const mpc::Controller& refs = channel_.references();
  row_.t = s.time;
  row_.q = s.q;
  row_.v = s.v;
  row_.tau_des = tau;
  row_.tau_meas = plant.applied_torque();
  row_.lambda_true_z = s.normal_force;
  row_.lambda_meas_z = sensed.normal_force;
  row_.lambda_ref_z = refs.force_reference();
  row_.p = s.contact_position;
  row_.p_ref = refs.translation_reference();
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
  sample_.tau_des = tau;
  metrics_.add(sample_);
  ++i_;
  if (control_.progress && i_ % progress_every_ == 0) control_.progress(s.time, e_.duration());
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
  summary.duration = e_.duration();
  summary.interrupted = interrupted_;
  summary.plant_cycles = i_;
  summary.t_end = static_cast<double>(i_) / e_.plant().rate_hz();
  summary.completed = i_ == cycles_;
  summary.metrics = metrics_.result();
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  summary.real_time_factor = summary.wall_seconds > 0 ? summary.t_end / summary.wall_seconds : 0;
  return summary;
}

Result<RunSummary> run_closed_loop(Experiment& e, CommandChannel& channel, RunLog& log,
                                   const RunControl& control) {
  ClosedLoop loop(e, channel, log, control);
  if (auto s = loop.start(); !s) return std::unexpected(s.error());
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(e.plant().nv());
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
  InProcessChannel channel(*controller_, plan_divider_, plant_->rate_hz(), &log);
  auto summary = run_closed_loop(*this, channel, log, control);
  if (!summary) return summary;
  summary->solver = channel.cycle().statistics();
  return summary;
}

JsonObject summary_json(const RunSummary& s, const Experiment& e) {
  JsonObject solver;
  solver.add("plans", static_cast<long long>(s.solver.plans))
      .add("converged_plans", static_cast<long long>(s.solver.converged))
      .add("mean_iterations", s.solver.mean_iterations)
      .add("max_iterations", static_cast<long long>(s.solver.max_iterations))
      .add("mean_kkt", s.solver.mean_kkt)
      .add("max_kkt", s.solver.max_kkt)
      .add("mean_solve_ms", s.solver.mean_solve_ms)
      .add("max_solve_ms", s.solver.max_solve_ms)
      .add("offline_iterations", static_cast<long long>(s.solver.offline_iterations))
      .add("offline_kkt", s.solver.offline_kkt);
  JsonObject o;
  o.add("formulation", e.formulation_name())
      .add("seed", static_cast<long long>(e.seed()))
      .add("completed", s.completed)
      .add("interrupted", s.interrupted)
      .add("duration_s", s.duration)
      .add("t_end_s", s.t_end)
      .add("plant_cycles", static_cast<long long>(s.plant_cycles))
      .add("metric_cycles", static_cast<long long>(s.metrics.cycles))
      .add("E_P_mm", s.metrics.position_error_mm)
      .add("E_lambda_N", s.metrics.force_error_n)
      .add("lambda_max_N", s.metrics.force_max_n)
      .add("t_break_pct", s.metrics.break_pct)
      .add("E_tau_Nm", s.metrics.torque_error_nm)
      .add("solver", solver)
      .add("wall_s", s.wall_seconds)
      .add("real_time_factor", s.real_time_factor);
  return o;
}

}  // namespace ffmpc::experiment
