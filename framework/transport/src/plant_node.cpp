#include "ffmpc/transport/plant_node.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <thread>

#include "node_common.hpp"

namespace ffmpc::transport {

using detail::steady_now_ns;

PlantNode::PlantNode(Key, const TransportSettings& settings, const RobotDims& dims,
                     SafeTorque safe_torque, LogSink log)
    : settings_(settings),
      dims_(dims),
      safe_torque_(std::move(safe_torque)),
      log_(std::move(log)),
      validator_(dims),
      watchdog_(settings.command_timeout) {}

PlantNode::~PlantNode() {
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
  if (auto ok = detail::open_participant(settings_, domain_, participant_); !ok) return ok;
  auto sw =
      Writer<RobotState>::create(*participant_, state_topic_name(settings_), state_qos(settings_));
  if (!sw) return std::unexpected(sw.error());
  state_writer_.emplace(std::move(*sw));
  auto cr = Reader<JointCommand>::create(*participant_, command_topic_name(settings_),
                                         command_qos(settings_));
  if (!cr) return std::unexpected(cr.error());
  command_reader_.emplace(std::move(*cr));
  auto hb = HeartbeatLink::create(*participant_, settings_, NodeRole::plant);
  if (!hb) return std::unexpected(hb.error());
  heartbeat_.emplace(std::move(*hb));
  auto notifier = DataNotifier::attach(command_reader_->entity().handle());
  if (!notifier) return std::unexpected(notifier.error());
  command_arrived_ = std::move(*notifier);
  log_(LogLevel::info,
       fmt::format("plant node up: domain {}, {} mode, topics '{}' and '{}', watchdog {} ms",
                   settings_.domain, to_string(settings_.mode), state_topic_name(settings_),
                   command_topic_name(settings_), settings_.command_timeout.count() / 1e6));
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
  auto n = command_reader_->take(inbox_);
  if (!n) return std::unexpected(n.error());
  const std::int64_t now = steady_now_ns();
  const std::int64_t arrival = inbox_.empty() ? 0 : command_arrived_->last_arrival_ns();
  for (JointCommand& c : inbox_) {
    if (auto ok = validator_.admit(c, last_state_seq_); !ok) {
      ++counters_.commands_rejected;
      log_(LogLevel::warning, ok.error().message());
      continue;
    }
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

  auto live = command_reader_->liveliness();
  if (!live) return std::unexpected(live.error());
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
  auto m = matched();
  if (!m) return std::unexpected(m.error());
  matched_ = *m;
  return heartbeat_->update(now, status(), matched_);
}

Result<bool> PlantNode::wait_for_command(std::uint64_t state_seq,
                                         std::chrono::nanoseconds timeout) {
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

void PlantNode::torque(const RobotState& measured, Eigen::Ref<Eigen::VectorXd> tau) {
  assert(tau.size() == dims_.nu);
  on_watchdog(watchdog_.update(steady_now_ns()));
  if (watchdog_.safe_mode() || !command_) {
    safe_torque_(measured, tau);
    return;
  }
  command_torque(*command_, measured, x_scratch_, tau);
}

}  // namespace ffmpc::transport
