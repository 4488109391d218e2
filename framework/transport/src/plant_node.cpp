#include "ffmpc/transport/plant_node.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <thread>

#include "node_common.hpp"

namespace ffmpc::transport {

using detail::steady_now_ns;

namespace {
// The serving node whose state this thread is publishing (lock held): in one process Cyclone
// delivers to local readers on the writing thread, so a controller answering in its listener
// (ControllerNode::serve) in this process would call our listener from inside that write.
thread_local const PlantNode* t_publishing = nullptr;
}  // namespace

PlantNode::PlantNode(Key, const TransportSettings& settings, const RobotDims& dims,
                     SafeTorque safe_torque, LogSink log)
    : NodeBase(settings, dims, std::move(log)),
      safe_torque_(std::move(safe_torque)),
      validator_(dims),
      watchdog_(settings.command_timeout) {}

PlantNode::~PlantNode() {
  // The listener first (Cyclone waits for a running call): it uses the members below.
  command_arrived_.reset();
  if (heartbeat_) (void)heartbeat_->update(steady_now_ns(), NodeStatus::stopping, false);
}

Result<std::unique_ptr<PlantNode>> PlantNode::create(const TransportSettings& settings,
                                                     const RobotDims& dims, SafeTorque safe_torque,
                                                     LogSink log) {
  if (!safe_torque) return fail(ErrorKind::invalid_argument, "plant node needs a safe torque");
  auto node =
      std::make_unique<PlantNode>(Key{}, settings, dims, std::move(safe_torque), std::move(log));
  if (auto ok = node->open(); !ok) return std::unexpected(ok.error());
  return node;
}

Status PlantNode::open() {
  if (auto ok = detail::open_participant(settings_, log_, domain_, security_log_, participant_);
      !ok)
    return ok;
  if (settings_.wait_spin.count() > 0) {
    // On a single CPU the spin would hold off the very threads that deliver the answer (this
    // process's receive thread, and a controller pinned to the same CPU).
    auto cpus = thread_affinity();
    if (cpus && cpus->size() == 1) {
      log_(LogLevel::info, fmt::format("transport.wait_spin_us = {} not used: this process runs "
                                       "on CPU {} only, where a spin holds off the answer",
                                       settings_.wait_spin.count() / 1000, cpus->front()));
      settings_.wait_spin = nanoseconds(0);
    }
  }
  auto sw = Writer<RobotState>::create(*participant_, state_topic_name(settings_),
                                       state_writer_qos(settings_));
  if (!sw) return std::unexpected(sw.error());
  state_writer_.emplace(std::move(*sw));
  auto cr = Reader<JointCommand>::create(*participant_, command_topic_name(settings_),
                                         command_qos(settings_));
  if (!cr) return std::unexpected(cr.error());
  command_reader_.emplace(std::move(*cr));
  auto hb = HeartbeatLink::create(*participant_, settings_, NodeRole::plant);
  if (!hb) return std::unexpected(hb.error());
  heartbeat_.emplace(std::move(*hb));
  auto nl = NoticeLink::create(*participant_, settings_, NodeRole::plant);
  if (!nl) return std::unexpected(nl.error());
  notices_.emplace(std::move(*nl));
  auto notifier =
      DataNotifier::attach(command_reader_->entity().handle(), [this] { on_commands_arrived(); });
  if (!notifier) return std::unexpected(notifier.error());
  command_arrived_ = std::move(*notifier);
  endpoints_.push_back({state_writer_->entity().handle(), false, state_topic_name(settings_)});
  endpoints_.push_back({command_reader_->entity().handle(), true, command_topic_name(settings_)});
  detail::add_link_endpoints(endpoints_, *heartbeat_, *notices_, settings_);
  log_(LogLevel::info,
       fmt::format("plant node up: domain {}, {} mode, topics '{}' and '{}', watchdog {} ms{}",
                   settings_.domain, to_string(settings_.mode), state_topic_name(settings_),
                   command_topic_name(settings_), settings_.command_timeout.count() / 1e6,
                   detail::setup_note(settings_)));
  return heartbeat_->update(steady_now_ns(), status(), false);
}

NodeStatus PlantNode::status() const {
  if (!command_) return NodeStatus::starting;
  return safe_mode() ? NodeStatus::safe_mode : NodeStatus::running;
}

Result<bool> PlantNode::matched() const {
  auto readers = state_writer_->matched_readers();
  if (!readers) return std::unexpected(readers.error());
  auto writers = command_reader_->matched_writers();
  if (!writers) return std::unexpected(writers.error());
  return *readers > 0 && *writers > 0;
}

Result<bool> PlantNode::wait_for_controller(std::chrono::nanoseconds timeout) {
  const std::int64_t deadline = steady_now_ns() + timeout.count();
  for (;;) {
    if (auto ok = poll(); !ok) return std::unexpected(ok.error());
    const auto& peer = heartbeat_->peer();
    if (matched_ && peer && peer->peer_matched) return true;
    if (const auto& v = heartbeat_->foreign_version(); v && !peer) {
      return fail(ErrorKind::runtime, detail::version_mismatch_text("controller", "plant", *v));
    }
    if (steady_now_ns() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

Result<std::uint64_t> PlantNode::publish_state(RobotState& state) {
  if (serving_) return fail(ErrorKind::runtime, "publish_state: the plant is stepped by serve()");
  return publish_locked(state);
}

Result<std::uint64_t> PlantNode::publish_locked(RobotState& state) {
  state.version = kProtocolVersion;
  state.seq = last_state_seq_ ? *last_state_seq_ + 1 : 0;
  if (auto ok = state_writer_->write(state); !ok) {
    return std::unexpected(std::move(ok.error()).note("while publishing the robot state"));
  }
  last_state_seq_ = state.seq;
  ++counters_.states_published;
  return state.seq;
}

void PlantNode::on_watchdog(WatchdogEvent event) {
  if (event == WatchdogEvent::entered_safe_mode) {
    ++counters_.safe_mode_entries;
    log_(LogLevel::warning,
         fmt::format("watchdog: no fresh command for {:.1f} ms (timeout {:.1f} ms): safe mode, "
                     "applying the safe torque",
                     static_cast<double>(*watchdog_.last_silence_ns()) / 1e6,
                     static_cast<double>(watchdog_.timeout_ns()) / 1e6));
  } else if (event == WatchdogEvent::left_safe_mode) {
    log_(LogLevel::info,
         fmt::format("watchdog: commands resumed (command seq {} answering state seq {}): "
                     "leaving safe mode",
                     command_->seq, command_->state_seq));
  }
}

Status PlantNode::poll() {
  if (serving_) return fail(ErrorKind::runtime, "poll: the plant is stepped by serve()");
  const std::int64_t now = steady_now_ns();
  if (auto ok = take_commands(now); !ok) return ok;
  return update_peer(now);
}

Status PlantNode::take_commands(std::int64_t now) {
  detail::note_departed_writers(command_writers_, *command_arrived_);
  auto n = command_reader_->take(inbox_, &inbox_meta_);
  if (!n) return std::unexpected(n.error());
  const std::int64_t arrival = inbox_.empty() ? 0 : command_arrived_->last_arrival_ns();
  for (std::size_t k = 0; k < inbox_.size(); ++k) {
    JointCommand& c = inbox_[k];
    const std::uint64_t writer = inbox_meta_[k].writer;
    if (!detail::pass_writer_gate(command_writers_, validator_, writer, c.seq, "command", log_)) {
      ++counters_.commands_ignored;
      continue;
    }
    if (auto ok = validator_.admit(c, last_state_seq_); !ok) {
      ++counters_.commands_rejected;
      log_(LogLevel::warning, ok.error().text);
      detail::tell_peer(*notices_, c.seq, ok.error(), log_);
      continue;
    }
    detail::follow_writer(command_writers_, writer, "controller's command", log_);
    ++counters_.commands_accepted;
    command_arrival_ns_ = arrival;
    if (command_) {
      std::swap(*command_, c);
    } else {
      command_ = std::move(c);
    }
    on_watchdog(watchdog_.command_arrived(now));
  }
  on_watchdog(watchdog_.update(now));
  return {};
}

Status PlantNode::update_peer(std::int64_t now) {
  if (auto ok = detail::report_incompatible_qos(endpoints_, "plant", log_); !ok) return ok;
  auto live = command_reader_->liveliness();
  if (!live) return std::unexpected(live.error());
  detail::note_departed_writers(command_writers_, *command_arrived_);
  command_writers_.update(*live);
  switch (peer_.update(*live)) {
    case PeerEvent::appeared: log_(LogLevel::info, "controller is alive (liveliness)"); break;
    case PeerEvent::lost:
      // An expired lease leaves the writer matched but not alive; a writer deleted by its
      // process (a clean exit) is unmatched instead.
      log_(LogLevel::warning,
           live->not_alive > 0
               ? fmt::format(
                     "controller lost: its command writer's liveliness lease ({} ms) expired",
                     settings_.liveliness_lease.count() / 1'000'000)
               : std::string("controller lost: its command writer is gone"));
      break;
    case PeerEvent::none: break;
  }
  auto changed = heartbeat_->take_peer();
  if (!changed) return std::unexpected(changed.error());
  if (*changed) {
    log_(LogLevel::info,
         fmt::format("controller reports status {}", to_string(heartbeat_->peer()->status)));
  }
  if (heartbeat_->take_new_foreign_version()) {
    log_(LogLevel::error,
         detail::version_mismatch_text("controller", "plant", *heartbeat_->foreign_version()));
  }
  if (auto ok = detail::log_peer_notices(*notices_, peer_notices_, "controller", log_); !ok) {
    return ok;
  }
  auto m = matched();
  if (!m) return std::unexpected(m.error());
  matched_ = *m;
  return heartbeat_->update(now, status(), matched_);
}

Result<bool> PlantNode::wait_for_command(std::uint64_t state_seq,
                                         std::chrono::nanoseconds timeout) {
  if (serving_)
    return fail(ErrorKind::runtime, "wait_for_command: the plant is stepped by serve()");
  const std::int64_t start = steady_now_ns();
  const std::int64_t deadline = start + timeout.count();
  // The spin is for the whole call, not per command that arrives.
  const std::int64_t spin_end = start + settings_.wait_spin.count();
  for (;;) {
    const std::uint32_t seen = command_arrived_->generation();
    if (auto ok = poll(); !ok) return std::unexpected(ok.error());
    if (command_ && command_->state_seq >= state_seq) return true;
    const std::int64_t now = steady_now_ns();
    const std::int64_t left = deadline - now;
    if (left <= 0) return false;
    // Spin, then sleep, until a command arrives after the take above (at once if one already
    // has).
    (void)command_arrived_->wait(
        seen, std::chrono::nanoseconds(left),
        std::chrono::nanoseconds(std::max<std::int64_t>(0, spin_end - now)));
  }
}

bool PlantNode::torque(const RobotState& measured, Eigen::Ref<Eigen::VectorXd> tau) {
  assert(tau.size() == dims_.nu);
  on_watchdog(watchdog_.update(steady_now_ns()));
  if (watchdog_.safe_mode() || !command_ || command_->plan_status == PlanStatus::safe_hold) {
    safe_torque_(measured, tau);
    return true;
  }
  command_torque(*command_, measured, x_scratch_, tau);
  return false;
}

Status PlantNode::serve(PlantStepper& stepper, RobotState first,
                        std::chrono::nanoseconds first_timeout) {
  if (settings_.mode != Mode::lockstep) {
    return fail(ErrorKind::invalid_argument,
                "serve: the plant steps on the receive thread in "
                "lockstep only (transport.plant_dispatch)");
  }
  const std::lock_guard lock(mutex_);
  if (serving_) return fail(ErrorKind::runtime, "serve: already serving");
  stepper_ = &stepper;
  served_state_ = std::move(first);
  served_state_.awaits_command = true;
  served_tau_.resize(dims_.nu);
  serve_ended_ = false;
  serve_error_.reset();
  // Serving before the state goes out: its answer's listener call waits for this lock, then
  // steps.
  serving_ = true;
  auto seq = publish_served();
  if (!seq) {
    serving_ = false;
    stepper_ = nullptr;
    return std::unexpected(seq.error());
  }
  awaiting_ = true;
  awaited_since_ns_ = steady_now_ns();
  awaited_timeout_ns_ = first_timeout.count();
  if (auto ok = stepper_->published(*seq); !ok) {
    end_serving(ok.error());
    return std::unexpected(*std::exchange(serve_error_, std::nullopt));
  }
  step_deferred();
  if (serve_error_) return std::unexpected(*std::exchange(serve_error_, std::nullopt));
  return {};
}

Result<std::uint64_t> PlantNode::publish_served() {
  t_publishing = this;
  auto seq = publish_locked(served_state_);
  t_publishing = nullptr;
  return seq;
}

void PlantNode::step_deferred() {
  while (deferred_ && serving_ && !serve_ended_) {
    deferred_ = false;
    if (auto ok = take_commands(steady_now_ns()); !ok) return end_serving(ok.error());
    if (awaiting_ && command_ && command_->state_seq >= served_state_.seq) step_awaited(true);
  }
}

void PlantNode::stop_serving() {
  const std::lock_guard lock(mutex_);
  serving_ = false;
  awaiting_ = false;
  stepper_ = nullptr;
}

bool PlantNode::serve_ended() const {
  const std::lock_guard lock(mutex_);
  return serve_ended_;
}

void PlantNode::end_serving(std::optional<Error> failure) {
  awaiting_ = false;
  serve_ended_ = true;
  if (failure) {
    log_(LogLevel::error, failure->message());
    if (!serve_error_) serve_error_ = std::move(failure);
  }
  served_.notify_all();
}

void PlantNode::on_commands_arrived() {
  if (!serving_.load()) return;
  if (t_publishing == this) {
    // Called from inside our own write (lock held): the writer steps it after the write.
    deferred_ = true;
    return;
  }
  const std::lock_guard lock(mutex_);
  if (!serving_.load()) return;  // stopped while this call waited for the lock
  if (auto ok = take_commands(steady_now_ns()); !ok) return end_serving(ok.error());
  if (awaiting_ && command_ && command_->state_seq >= served_state_.seq) step_awaited(true);
  step_deferred();
}

void PlantNode::step_awaited(bool answered) {
  const bool safe_torque = torque(served_state_, served_tau_);
  const PlantStep step{served_state_.seq, answered ? &*command_ : nullptr, watchdog_.safe_mode(),
                       safe_torque, command_arrival_ns_};
  awaiting_ = false;
  auto go_on = stepper_->step(step, served_tau_, served_state_);
  if (!go_on) return end_serving(go_on.error());
  if (!*go_on) return end_serving(std::nullopt);
  served_state_.awaits_command = true;
  auto seq = publish_served();
  if (!seq) return end_serving(seq.error());
  awaiting_ = true;
  awaited_since_ns_ = steady_now_ns();
  awaited_timeout_ns_ = settings_.command_timeout.count();
  if (auto ok = stepper_->published(*seq); !ok) return end_serving(ok.error());
}

Status PlantNode::service() {
  const std::lock_guard lock(mutex_);
  const std::int64_t now = steady_now_ns();
  if (serving_) {
    on_watchdog(watchdog_.update(now));
    if (awaiting_ && now - awaited_since_ns_ >= awaited_timeout_ns_) step_awaited(false);
    step_deferred();
  }
  if (auto ok = update_peer(steady_now_ns()); !ok) return ok;
  if (serve_error_) return std::unexpected(*std::exchange(serve_error_, std::nullopt));
  return {};
}

void PlantNode::wait_serving(std::chrono::nanoseconds limit) {
  std::unique_lock lock(mutex_);
  std::int64_t until = steady_now_ns() + limit.count();
  if (awaiting_) until = std::min(until, awaited_since_ns_ + awaited_timeout_ns_);
  const auto deadline = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(until));
  served_.wait_until(lock, deadline, [this] { return serve_ended_ || !serving_.load(); });
}

}  // namespace ffmpc::transport
