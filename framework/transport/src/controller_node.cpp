#include "ffmpc/transport/controller_node.hpp"

#include <fmt/format.h>

#include <thread>
#include <utility>

#include "node_common.hpp"

namespace ffmpc::transport {

using detail::steady_now_ns;

ControllerNode::ControllerNode(Key, const TransportSettings& settings, const RobotDims& dims,
                               LogSink log)
    : NodeBase(settings, dims, std::move(log)), validator_(dims) {}

ControllerNode::~ControllerNode() {
  // The listener first (Cyclone waits for a running call): it uses the members below.
  state_arrived_.reset();
  if (heartbeat_) (void)heartbeat_->update(steady_now_ns(), NodeStatus::stopping, false);
}

Result<std::unique_ptr<ControllerNode>> ControllerNode::create(const TransportSettings& settings,
                                                               const RobotDims& dims, LogSink log) {
  auto node = std::make_unique<ControllerNode>(Key{}, settings, dims, std::move(log));
  if (auto ok = node->open(); !ok) return std::unexpected(ok.error());
  return node;
}

Status ControllerNode::open() {
  if (auto ok = detail::open_participant(settings_, log_, domain_, security_log_, participant_);
      !ok)
    return ok;
  auto sr =
      Reader<RobotState>::create(*participant_, state_topic_name(settings_), state_qos(settings_));
  if (!sr) return std::unexpected(sr.error());
  state_reader_.emplace(std::move(*sr));
  auto cw = Writer<JointCommand>::create(*participant_, command_topic_name(settings_),
                                         command_writer_qos(settings_));
  if (!cw) return std::unexpected(cw.error());
  command_writer_.emplace(std::move(*cw));
  auto hb = HeartbeatLink::create(*participant_, settings_, NodeRole::controller);
  if (!hb) return std::unexpected(hb.error());
  heartbeat_.emplace(std::move(*hb));
  auto nl = NoticeLink::create(*participant_, settings_, NodeRole::controller);
  if (!nl) return std::unexpected(nl.error());
  notices_.emplace(std::move(*nl));
  auto rc = ReadCondition::create(state_reader_->entity().handle());
  if (!rc) return std::unexpected(rc.error());
  states_waiting_.emplace(std::move(*rc));
  auto notifier =
      DataNotifier::attach(state_reader_->entity().handle(), [this] { on_states_arrived(); });
  if (!notifier) return std::unexpected(notifier.error());
  state_arrived_ = std::move(*notifier);
  endpoints_.push_back({state_reader_->entity().handle(), true, state_topic_name(settings_)});
  endpoints_.push_back({command_writer_->entity().handle(), false, command_topic_name(settings_)});
  detail::add_link_endpoints(endpoints_, *heartbeat_, *notices_, settings_);
  log_(LogLevel::info,
       fmt::format("controller node up: domain {}, {} mode, topics '{}' and '{}'{}",
                   settings_.domain, to_string(settings_.mode), state_topic_name(settings_),
                   command_topic_name(settings_), detail::setup_note(settings_)));
  return heartbeat_->update(steady_now_ns(), NodeStatus::running, false);
}

Result<bool> ControllerNode::matched() const {
  auto writers = state_reader_->matched_writers();
  if (!writers) return std::unexpected(writers.error());
  auto readers = command_writer_->matched_readers();
  if (!readers) return std::unexpected(readers.error());
  return *writers > 0 && *readers > 0;
}

Result<bool> ControllerNode::wait_for_plant(std::chrono::nanoseconds timeout) {
  const std::int64_t deadline = steady_now_ns() + timeout.count();
  for (;;) {
    {
      const std::lock_guard lock(mutex_);
      if (auto ok = update_peer(); !ok) return std::unexpected(ok.error());
      if (matched_) return true;
    }
    if (steady_now_ns() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

Result<bool> ControllerNode::wait_for_state(std::chrono::nanoseconds timeout) {
  if (serving_) {
    return fail(ErrorKind::runtime, "wait_for_state: the states are answered by serve()");
  }
  const std::int64_t deadline = steady_now_ns() + timeout.count();
  for (;;) {
    const std::uint32_t seen = state_arrived_->generation();
    const dds_return_t waiting = dds_triggered(states_waiting_->handle());
    if (auto ok = check(waiting, "cannot read a DDS read condition"); !ok) {
      return std::unexpected(ok.error());
    }
    if (waiting > 0) return true;
    const std::int64_t left = deadline - steady_now_ns();
    if (left <= 0) return false;
    // Sleep until a state arrives after the check above (at once if one already has).
    (void)state_arrived_->wait(seen, std::chrono::nanoseconds(left));
  }
}

Status ControllerNode::update_peer() {
  if (auto ok = detail::report_incompatible_qos(endpoints_, "controller", log_); !ok) return ok;
  auto live = state_reader_->liveliness();
  if (!live) return std::unexpected(live.error());
  detail::note_departed_writers(state_writers_, *state_arrived_);
  state_writers_.update(*live);
  switch (peer_.update(*live)) {
    case PeerEvent::appeared: log_(LogLevel::info, "plant is alive (liveliness)"); break;
    case PeerEvent::lost:
      // An expired lease leaves the writer matched but not alive; a writer deleted by its
      // process (a clean exit) is unmatched instead.
      log_(LogLevel::warning,
           live->not_alive > 0
               ? fmt::format("plant lost: its state writer's liveliness lease ({} ms) expired",
                             settings_.liveliness_lease.count() / 1'000'000)
               : std::string("plant lost: its state writer is gone"));
      break;
    case PeerEvent::none: break;
  }
  auto changed = heartbeat_->take_peer();
  if (!changed) return std::unexpected(changed.error());
  if (*changed) {
    const NodeStatus st = heartbeat_->peer()->status;
    log_(st == NodeStatus::safe_mode ? LogLevel::warning : LogLevel::info,
         fmt::format("plant reports status {}", to_string(st)));
  }
  if (heartbeat_->take_new_foreign_version()) {
    log_(LogLevel::error,
         detail::version_mismatch_text("plant", "controller", *heartbeat_->foreign_version()));
  }
  if (auto ok = detail::log_peer_notices(*notices_, peer_notices_, "plant", log_); !ok) return ok;
  auto m = matched();
  if (!m) return std::unexpected(m.error());
  matched_ = *m;
  return heartbeat_->update(steady_now_ns(), NodeStatus::running, matched_);
}

Result<std::size_t> ControllerNode::take_states(std::vector<RobotState>& accepted) {
  if (serving_) {
    return fail(ErrorKind::runtime, "take_states: the states are answered by serve()");
  }
  const std::lock_guard lock(mutex_);
  // Peer bookkeeping first: our heartbeat must say "matched" as soon as we are, because a
  // lockstep plant waits for it before its first state.
  if (auto ok = update_peer(); !ok) return std::unexpected(ok.error());
  return take_accepted(accepted);
}

Result<std::size_t> ControllerNode::take_accepted(std::vector<RobotState>& accepted) {
  detail::note_departed_writers(state_writers_, *state_arrived_);
  auto n = state_reader_->take(inbox_, &inbox_meta_);
  if (!n) return std::unexpected(n.error());
  const bool check_age = settings_.mode == Mode::realtime && settings_.max_state_age.count() > 0;
  const std::int64_t now_wall = check_age ? detail::realtime_now_ns() : 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < inbox_.size(); ++i) {
    RobotState& s = inbox_[i];
    const std::uint64_t writer = inbox_meta_[i].writer;
    if (!detail::pass_writer_gate(state_writers_, validator_, writer, s.seq, "state", log_)) {
      ++counters_.states_ignored;
      continue;
    }
    Verdict ok;
    const std::int64_t age = now_wall - inbox_meta_[i].source_timestamp_ns;
    if (check_age && age > settings_.max_state_age.count()) {
      ok = std::unexpected(
          Rejection{RejectReason::stale, "stamp_ns",
                    fmt::format("state seq {} rejected: stale, {:.2f} ms old (limit {:.2f} ms)",
                                s.seq, static_cast<double>(age) / 1e6,
                                static_cast<double>(settings_.max_state_age.count()) / 1e6)});
    } else {
      ok = validator_.admit(s);
    }
    if (!ok) {
      ++counters_.states_rejected;
      log_(LogLevel::warning, ok.error().text);
      detail::tell_peer(*notices_, s.seq, ok.error(), log_);
      continue;
    }
    detail::follow_writer(state_writers_, writer, "plant's state", log_);
    ++counters_.states_accepted;
    if (accepted.size() <= count) accepted.emplace_back();
    std::swap(accepted[count], s);
    ++count;
  }
  accepted.resize(count);
  return count;
}

Status ControllerNode::publish_command(JointCommand& command) {
  if (serving_) {
    return fail(ErrorKind::runtime, "publish_command: the states are answered by serve()");
  }
  const std::lock_guard lock(mutex_);
  return publish_locked(command);
}

Status ControllerNode::publish_locked(JointCommand& command) {
  command.version = kProtocolVersion;
  command.seq = command_seq_;
  command.stamp_ns = steady_now_ns();
  if (auto ok = check_outgoing(command, dims_); !ok) {
    ++counters_.commands_refused;
    log_(LogLevel::warning, ok.error().message());
    return ok;
  }
  if (auto ok = command_writer_->write(command); !ok) {
    return std::unexpected(std::move(ok.error()).note("while publishing a joint command"));
  }
  ++command_seq_;
  ++counters_.commands_published;
  return {};
}

Status ControllerNode::serve(StateHandler handler, JointCommand command) {
  const std::lock_guard lock(mutex_);
  if (!handler) {
    serving_ = false;
    handler_ = {};
    return {};
  }
  handler_ = std::move(handler);
  served_command_ = std::move(command);
  serving_ = true;
  // What came before the listener could answer it.
  answer_waiting_states();
  if (serve_error_) return std::unexpected(*std::exchange(serve_error_, std::nullopt));
  return {};
}

void ControllerNode::on_states_arrived() {
  if (!serving_.load()) return;
  const std::lock_guard lock(mutex_);
  if (!serving_.load()) return;  // stopped while this call waited for the lock
  answer_waiting_states();
}

void ControllerNode::answer_waiting_states() {
  const auto failed = [this](Error e) {
    log_(LogLevel::error, e.message());
    if (!serve_error_) serve_error_ = std::move(e);
  };
  auto n = take_accepted(served_states_);
  if (!n) return failed(n.error());
  for (const RobotState& s : served_states_) {
    if (!handler_(s, served_command_)) continue;
    // A refused command is logged and counted by publish_locked; only a failed write is an error.
    const std::uint64_t refused = counters_.commands_refused;
    if (auto ok = publish_locked(served_command_); !ok && counters_.commands_refused == refused) {
      failed(ok.error());
    }
  }
}

Status ControllerNode::service() {
  const std::lock_guard lock(mutex_);
  if (auto ok = update_peer(); !ok) return ok;
  if (serve_error_) return std::unexpected(*std::exchange(serve_error_, std::nullopt));
  return {};
}

}  // namespace ffmpc::transport
