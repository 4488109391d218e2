#include "ffmpc/split/split_loop.hpp"

#include <fmt/format.h>

#include <cmath>
#include <thread>

#include "ffmpc/core/log.hpp"

namespace ffmpc::split {

namespace {

// [transport]'s key of the split run (the transport's are read_transport_settings').
struct SplitKeys {
  double connect_timeout_s = SplitSettings{}.connect_timeout_s;
  static void declare(Declaration<SplitKeys>& d) {
    // At most one day: a larger value would overflow its conversion to nanoseconds.
    Bounds connect = positive();
    connect.max = 86'400.0;
    d.key("connect_timeout_s", &SplitKeys::connect_timeout_s)
        .bounds(connect)
        .unit("s")
        .doc("how long each side waits for the other at the start");
  }
};

}  // namespace

KeyList split_keys() {
  return keys<SplitKeys>();
}

Result<SplitSettings> read_split_settings(const ConfigView& root, const std::string& mode) {
  SplitSettings out;
  auto table = root.optional_table("transport");
  if (!table) return std::unexpected(table.error());
  if (table->has_value()) {
    const ConfigView& t = **table;
    auto settings = transport::read_transport_settings(t);
    if (!settings) return std::unexpected(settings.error());
    out.transport = std::move(*settings);
    out.connect_timeout_s = FFMPC_TRY(parse<SplitKeys>(t)).connect_timeout_s;
  }
  if (!mode.empty()) {
    auto m = transport::parse_mode(mode);
    if (!m) return std::unexpected(m.error().note("in the option --mode"));
    out.transport.mode = *m;
  }
  if (auto s = transport::validate(out.transport); !s) return std::unexpected(s.error());
  return out;
}

Result<SplitPlant> make_split_plant(const ConfigView& root, const plugin::Registry& registry,
                                    const std::string& mode) {
  auto settings = read_split_settings(root, mode);
  if (!settings) return std::unexpected(std::move(settings.error()));
  auto plant = experiment::build_plant_side(root, registry);
  if (!plant) return std::unexpected(std::move(plant.error()));
  return SplitPlant{std::move(*settings), std::move(*plant)};
}

Result<SplitController> make_split_controller(const ConfigView& root,
                                              const plugin::Registry& registry,
                                              const std::string& mode) {
  auto settings = read_split_settings(root, mode);
  if (!settings) return std::unexpected(std::move(settings.error()));
  if (auto s = experiment::refuse_plans_log(root, experiment::kSplitRunPlans); !s) {
    return std::unexpected(std::move(s.error()));
  }
  auto robot_view = root.table("robot");
  if (!robot_view) return std::unexpected(robot_view.error());
  auto robot = multibody::read_robot(*robot_view);
  if (!robot) return std::unexpected(robot.error());
  auto controller = mpc::build_controller(root, registry, *robot);
  if (!controller) return std::unexpected(std::move(controller.error()));
  return SplitController{std::move(*settings), std::move(*robot), std::move(*controller)};
}

transport::RobotDims robot_dims(const multibody::RobotSetup& robot) {
  const int nq = robot.model->nq;
  const int nv = robot.model->nv;
  return transport::RobotDims{nq, nv, nv, 3};
}

std::chrono::nanoseconds connect_timeout(const SplitSettings& split) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(split.connect_timeout_s));
}

Status await_peer(const SplitSettings& split,
                  const std::function<Result<bool>(std::chrono::nanoseconds)>& wait,
                  std::string_view peer_command) {
  auto found = wait(connect_timeout(split));
  if (!found) return std::unexpected(found.error());
  if (*found) return {};
  Error error(
      ErrorKind::runtime,
      fmt::format("no {} on DDS domain {} within {} s (start `ffmpc {}` with the same config)",
                  peer_command, split.transport.domain, split.connect_timeout_s, peer_command));
  if (split.transport.security) {
    // A peer refused by authentication or access control is never matched: nothing else says so.
    error.note(
        "with DDS Security on, a peer without credentials, with a certificate of another CA or "
        "with permissions that do not grant its topics is never matched; Cyclone's reason, when "
        "it gives one, is logged above as 'Cyclone DDS: ...'");
  }
  return std::unexpected(std::move(error));
}

void to_wire(const plant::Measurement& m, transport::RobotState& state) {
  state.q = m.q;
  state.v = m.v;
  state.tau = m.tau;
  state.contact_force = m.contact_force;
}

void wire_plan_log(const experiment::ControllerCycle& cycle, transport::JointCommand& command) {
  const mpc::Controller& c = cycle.controller();
  command.position_ref = c.translation_reference();
  command.normal_force_ref = c.force_reference();
  command.plan_iterations = static_cast<std::uint32_t>(cycle.iterations());
  command.plan_kkt = cycle.kkt();
  command.plan_status = to_wire(c.status());
}

transport::PlanStatus to_wire(mpc::PlanStatus status) {
  switch (status) {
    case mpc::PlanStatus::good: return transport::PlanStatus::good;
    case mpc::PlanStatus::fallback: return transport::PlanStatus::fallback;
    case mpc::PlanStatus::safe_hold: return transport::PlanStatus::safe_hold;
  }
  return transport::PlanStatus::safe_hold;
}

mpc::PlanStatus from_wire(transport::PlanStatus status) {
  switch (status) {
    case transport::PlanStatus::good: return mpc::PlanStatus::good;
    case transport::PlanStatus::fallback: return mpc::PlanStatus::fallback;
    case transport::PlanStatus::safe_hold: return mpc::PlanStatus::safe_hold;
  }
  return mpc::PlanStatus::safe_hold;
}

void wire_command(const mpc::Controller& c, transport::JointCommand& command) {
  command.tau_ff = c.planned_command();
  // A safe hold carries no torque law: the plant applies its safe torque.
  if (c.settings().command != mpc::CommandMode::riccati ||
      c.status() == mpc::PlanStatus::safe_hold) {
    command.feedback = transport::FeedbackState::none;
    command.force_axes = 0;
    command.gain.resize(0, 0);
    command.x_ref.resize(0);
    return;
  }
  const ocp::StateLayout& layout = c.formulation().state()->layout();
  const int nqv = layout.nq + layout.nv;
  const int nf = layout.nlambda;
  const Eigen::MatrixXd& k0 = c.feedback_gain();
  const Eigen::VectorXd& x0 = c.feedback_reference();
  const bool in_contact = c.problem().running(0).contact().active;
  if (nf == 0 || !in_contact) {
    // x = (q, v); out of contact the force state of x_hat is 0, so K_f (0 - x0*_f) is constant.
    command.feedback = transport::FeedbackState::q_v;
    command.force_axes = 0;
    command.gain = k0.leftCols(nqv);
    command.x_ref = x0.head(nqv);
    if (nf > 0) command.tau_ff.noalias() -= k0.rightCols(nf) * x0.tail(nf);
    return;
  }
  // x = (q, v, f) with f the formulation's force axes, in the wire's x, y, z order.
  const ocp::ContactFrame& contact = c.formulation().contact();
  std::uint8_t mask = 0;
  for (int i = 0; i < contact.naxes; ++i) {
    mask = static_cast<std::uint8_t>(mask | (1u << contact.axes[static_cast<std::size_t>(i)]));
  }
  command.feedback = transport::FeedbackState::q_v_force;
  command.force_axes = mask;
  command.gain.resize(k0.rows(), nqv + nf);
  command.x_ref.resize(nqv + nf);
  command.gain.leftCols(nqv) = k0.leftCols(nqv);
  command.x_ref.head(nqv) = x0.head(nqv);
  for (int i = 0; i < nf; ++i) {
    const int axis = contact.axes[static_cast<std::size_t>(i)];
    // The wire position of this axis: after the selected axes below it.
    int position = nqv;
    for (int below = 0; below < axis; ++below) position += (mask >> below) & 1u;
    command.gain.col(position) = k0.col(nqv + i);
    command.x_ref[position] = x0[nqv + i];
  }
}

transport::LogSink EventLog::sink() {
  return [this](LogLevel level, std::string_view line) {
    log_message(level, "[plant] {}", line);
    write(level, line);
  };
}

void EventLog::write(LogLevel level, std::string_view line) {
  const std::lock_guard lock(mutex_);
  file_ << fmt::format("t={:.4f} {}: {}\n", time_.load(std::memory_order_relaxed),
                       level >= LogLevel::error     ? "error"
                       : level >= LogLevel::warning ? "warning"
                                                    : "info",
                       line);
  file_.flush();
}

namespace {
// Late commands and missed periods are logged one by one up to this many, then only counted.
constexpr int kDeadlineLines = 10;
}  // namespace

PlantChannel::PlantChannel(const experiment::PlantSide& plant, transport::PlantNode& node,
                           const SplitSettings& split, EventLog& events)
    : node_(node),
      events_(events),
      lockstep_(split.transport.mode == transport::Mode::lockstep),
      divider_(plant.plan_divider),
      rate_hz_(plant.plant.plant->rate_hz()),
      run_cycles_(static_cast<std::uint64_t>(std::llround(plant.plant.duration * rate_hz_))),
      connect_(connect_timeout(split)),
      timeout_(split.transport.command_timeout),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(1.0 / rate_hz_))),
      monitor_(plant.plan_divider, static_cast<std::int64_t>(std::llround(1e9 / rate_hz_)),
               static_cast<std::size_t>(run_cycles_)) {}

Status PlantChannel::start(const plant::Measurement& /*m0*/) {
  next_ = Clock::now();
  return {};
}

void PlantChannel::log_deadline(std::string_view line) {
  if (deadline_lines_ < kDeadlineLines) {
    events_.sink()(LogLevel::warning, line);
  } else if (deadline_lines_ == kDeadlineLines) {
    events_.sink()(LogLevel::warning,
                   "deadline: further misses are counted (summary.json, transport.deadlines), "
                   "not logged");
  }
  ++deadline_lines_;
}

void PlantChannel::count_safe_mode(bool safe_mode) {
  if (!safe_mode) return;
  ++counts_.safe_mode_cycles;
  if (last_command_seq_) ++counts_.safe_mode_cycles_after_command;
}

void PlantChannel::note_new_command(std::int64_t now_ns) {
  const auto& c = node_.command();
  if (!c || (last_command_seq_ && *last_command_seq_ == c->seq)) return;
  last_command_seq_ = c->seq;
  const std::int64_t latency = monitor_.command_arrived(c->state_seq, now_ns);
  if (!lockstep_ && monitor_.last_was_late()) {
    log_deadline(
        fmt::format("deadline: command seq {} answering state seq {} arrived {} after that state "
                    "(limit {:.2f} ms, one control period)",
                    c->seq, c->state_seq,
                    latency >= 0 ? fmt::format("{:.3f} ms", static_cast<double>(latency) / 1e6)
                                 : std::string("more than 4096 cycles"),
                    static_cast<double>(monitor_.period_ns()) / 1e6));
  }
}

std::int64_t PlantChannel::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

void PlantChannel::fill_state(double t, const plant::Measurement& m, transport::RobotState& state) {
  events_.set_time(t);
  to_wire(m, state);
  state.awaits_command = lockstep_;
  state.rate_hz = rate_hz_;
  state.run_cycles = run_cycles_;
  // Lockstep stamps the simulation time (the run must not depend on the wall clock); realtime
  // the steady clock, as a robot driver would.
  state.stamp_ns = lockstep_ ? static_cast<std::int64_t>(std::llround(t * 1e9)) : now_ns();
}

void PlantChannel::take_plan_log(const transport::JointCommand* command) {
  if (command == nullptr) return;
  references_.position = command->position_ref;
  references_.normal_force = command->normal_force_ref;
  iterations_ = static_cast<int>(command->plan_iterations);
  kkt_ = command->plan_kkt;
  plan_status_ = from_wire(command->plan_status);
}

Status PlantChannel::exchange(std::int64_t i, double t, const plant::Measurement& m,
                              Eigen::Ref<Eigen::VectorXd> tau) {
  const std::int64_t now = now_ns();
  fill_state(t, m, state_);
  auto seq = node_.publish_state(state_);
  if (!seq) return std::unexpected(seq.error());
  seq_ = *seq;
  monitor_.state_published(seq_, now);
  if (lockstep_) {
    // Wait for the answer; without one within the timeout the watchdog decides (safe torque).
    // The first answer follows the controller's offline solve: wait as long as for connecting.
    auto answered = node_.wait_for_command(seq_, i == 0 ? connect_ : timeout_);
    if (!answered) return std::unexpected(answered.error());
    if (!*answered) ++counts_.unanswered_states;
  } else {
    if (auto s = node_.poll(); !s) return s;
  }
  note_new_command(now_ns());
  safe_torque_ = node_.torque(state_, tau);
  if (const auto& c = node_.command()) take_plan_log(&*c);
  count_safe_mode(node_.safe_mode());
  return {};
}

Status PlantChannel::serve(experiment::ClosedLoop& loop, const std::atomic<bool>* stop) {
  if (!loop.running()) return {};
  loop_ = &loop;
  fill_state(loop.time(), loop.measurement(), state_);
  publish_ns_ = now_ns();
  // The first answer follows the controller's offline solve: wait as long as for connecting.
  Status status = node_.serve(*this, state_, connect_);
  while (status && !node_.serve_ended()) {
    if (stop != nullptr && stop->load()) break;
    node_.wait_serving(std::chrono::milliseconds(10));
    status = node_.service();
  }
  node_.stop_serving();
  // A step's failure after the last service() (it ended serving) is returned by this one.
  if (status) status = node_.service();
  loop_ = nullptr;
  (void)loop.running();  // marks a run stopped by `stop` interrupted
  return status;
}

Result<bool> PlantChannel::step(const transport::PlantStep& step,
                                Eigen::Ref<const Eigen::VectorXd> tau,
                                transport::RobotState& next) {
  if (step.command == nullptr) ++counts_.unanswered_states;
  take_plan_log(step.command);
  safe_torque_ = step.safe_torque;
  note_new_command(now_ns());
  count_safe_mode(step.safe_mode);
  if (auto s = loop_->step(tau); !s) return std::unexpected(s.error());
  if (!loop_->running()) return false;
  fill_state(loop_->time(), loop_->measurement(), next);
  publish_ns_ = now_ns();
  return true;
}

Status PlantChannel::published(std::uint64_t seq) {
  seq_ = seq;
  monitor_.state_published(seq_, publish_ns_);
  return {};
}

Result<bool> PlantChannel::after_step(std::int64_t /*i*/) {
  if (monitor_.cycle_done() && !lockstep_) {
    log_deadline(fmt::format("deadline: no new command for {} plant cycles ({:.2f} ms)",
                             2 * divider_, 2.0 * static_cast<double>(monitor_.period_ns()) / 1e6));
  }
  if (node_.controller() == transport::PeerState::lost) {
    counts_.controller_lost = true;
    // Lockstep cannot go on without the controller: end the run (the log says why). Realtime
    // goes on in safe mode until commands resume.
    if (lockstep_) return false;
  }
  if (!lockstep_) {
    next_ += period_;
    if (Clock::now() > next_) monitor_.overrun();
    std::this_thread::sleep_until(next_);
  }
  return true;
}

PlantChannelCounts PlantChannel::counts() const {
  PlantChannelCounts c = counts_;
  c.controller_lost = c.controller_lost || node_.controller() == transport::PeerState::lost;
  c.deadlines = monitor_.counts();
  return c;
}

Json transport_json(const transport::TransportSettings& ts, const transport::PlantCounters& c,
                    const PlantChannelCounts& counts) {
  const transport::DeadlineCounts& d = counts.deadlines;
  return {{"mode", transport::to_string(ts.mode)},
          {"domain", ts.domain},
          {"states_published", c.states_published},
          {"commands_accepted", c.commands_accepted},
          {"commands_rejected", c.commands_rejected},
          {"commands_ignored", c.commands_ignored},
          {"safe_mode_entries", c.safe_mode_entries},
          {"safe_mode_cycles", counts.safe_mode_cycles},
          {"safe_mode_cycles_after_command", counts.safe_mode_cycles_after_command},
          {"unanswered_states", counts.unanswered_states},
          {"controller_lost", counts.controller_lost},
          {"deadlines",
           {{"control_period_ms", d.period_ms},
            {"commands", d.commands},
            {"late_commands", d.late_commands},
            {"missed_periods", d.missed_periods},
            {"plant_overruns", d.overruns},
            {"round_trip_median_ms", d.latency_median_ms},
            {"round_trip_p99_ms", d.latency_p99_ms},
            {"round_trip_max_ms", d.latency_max_ms}}}};
}

}  // namespace ffmpc::split
