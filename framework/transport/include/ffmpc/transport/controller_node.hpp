#pragma once
// The controller side of the DDS loop: receives RobotState, refuses what it cannot trust (wrong
// version, wrong sizes, non-finite values, seq not increasing, stale in realtime), publishes
// JointCommand and never a non-finite one. Logs each rejection, and the plant's appearance,
// loss (liveliness) and reported status (heartbeat).
//
// Typical loop:
//   node.wait_for_state(timeout);
//   node.take_states(states);        // lockstep: all since the last plan; realtime: plan from
//   plan(states) -> command;         // states.back()
//   command.state_seq = states.back().seq;
//   node.publish_command(command);
//
// Or, answering on Cyclone's receive thread (transport.controller_dispatch; the default in
// lockstep): node.serve(handler) once, then node.service() every few ms on the main thread for
// the peer bookkeeping (liveliness, heartbeats); the handler runs inside the state reader's
// data-available listener for each accepted state, in order, and its command is published from
// there, so the main thread is not woken per state.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/heartbeat.hpp"
#include "ffmpc/transport/log.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/node_base.hpp"
#include "ffmpc/transport/peer_monitor.hpp"
#include "ffmpc/transport/qos.hpp"
#include "ffmpc/transport/validation.hpp"
#include "ffmpc/transport/writer_gate.hpp"

namespace ffmpc::transport {

struct ControllerCounters {
  std::uint64_t states_accepted = 0;
  std::uint64_t states_rejected = 0;
  std::uint64_t states_ignored = 0;  // from a writer other than the followed plant's
  std::uint64_t commands_published = 0;
  std::uint64_t commands_refused = 0;  // non-finite or wrong-sized, never published
};

// Answers one accepted state on Cyclone's receive thread: fills `command` (the node's own, kept
// between calls: set what changes, state_seq included) and returns whether to publish it.
using StateHandler = std::function<bool(const RobotState& state, JointCommand& command)>;

class ControllerNode : public NodeBase {
 private:
  struct Key {
    explicit Key() = default;
  };

 public:
  ControllerNode(Key, const TransportSettings& settings, const RobotDims& dims, LogSink log);
  [[nodiscard]] static Result<std::unique_ptr<ControllerNode>> create(
      const TransportSettings& settings, const RobotDims& dims,
      LogSink log = core_log("controller"));
  ~ControllerNode();

  // Blocks until a plant is matched both ways (a writer of states, a reader of our commands) or
  // `timeout` passes; returns whether it is.
  [[nodiscard]] Result<bool> wait_for_plant(std::chrono::nanoseconds timeout);

  // Blocks until a state sample (valid or not) is waiting or `timeout` passes; returns whether
  // one is waiting.
  [[nodiscard]] Result<bool> wait_for_state(std::chrono::nanoseconds timeout);

  // Takes the states that have arrived; the accepted ones, oldest first, end up in `accepted`
  // (resized; its elements are reused); rejected ones are logged and dropped. Also updates the
  // plant's liveliness, its heartbeat status and our own heartbeat. Returns accepted.size().
  [[nodiscard]] Result<std::size_t> take_states(std::vector<RobotState>& accepted);

  // Stamps version, the next seq and stamp_ns (steady clock) and publishes. A command with a
  // non-finite value or wrong sizes is refused with an error and not published.
  [[nodiscard]] Status publish_command(JointCommand& command);

  // From now on answers every accepted state on Cyclone's receive thread: the state reader's
  // listener takes the states, checks them (as take_states), calls `handler` for each accepted
  // one, oldest first, and publishes its command when it returns true (as publish_command). The
  // states waiting already are answered here, on the calling thread. `command` is the initial
  // command the handler fills. While serving, wait_for_state/take_states/publish_command are
  // errors and the main thread calls service() for the bookkeeping; a failure on the receive
  // thread is logged and returned by the next service(). The handler must be quick (it holds
  // Cyclone's receive thread: no other sample of this participant is processed meanwhile) and
  // must not call this node. serve({}) stops (waits for a running handler to return).
  [[nodiscard]] Status serve(StateHandler handler, JointCommand command = {});
  // serving(), settings() and foreign_version() (the plant's): see NodeBase.

  // The peer bookkeeping of take_states without taking states (liveliness, the plant's
  // heartbeat, our heartbeat and match status), and, while serving, the first failure of the
  // receive thread's handling since the last call. Never blocks for long.
  [[nodiscard]] Status service();

  [[nodiscard]] PeerState plant() const { return peer_.state(); }
  // The plant's newest heartbeat (its status: starting, running, safe_mode, stopping).
  [[nodiscard]] const std::optional<Heartbeat>& plant_heartbeat() const {
    return heartbeat_->peer();
  }
  // The node's own command writer, which writes as is (no stamp, no check): what a faulty
  // controller sends, for tests; the plant follows this writer like the node's own commands.
  [[nodiscard]] const Writer<JointCommand>& command_writer() const { return *command_writer_; }
  // A snapshot (the receive thread updates them while serving).
  [[nodiscard]] ControllerCounters counters() const {
    const std::lock_guard lock(mutex_);
    return counters_;
  }

 private:
  [[nodiscard]] Status open();
  [[nodiscard]] Status update_peer();
  [[nodiscard]] Result<bool> matched() const;
  // take_states without the peer bookkeeping; mutex_ held.
  [[nodiscard]] Result<std::size_t> take_accepted(std::vector<RobotState>& accepted);
  [[nodiscard]] Status publish_locked(JointCommand& command);
  // The listener's hook while serving (receive thread), and the answering itself (mutex_ held).
  void on_states_arrived();
  void answer_waiting_states();

  std::optional<Reader<RobotState>> state_reader_;
  std::optional<Writer<JointCommand>> command_writer_;
  // Whether states are waiting, and the wake-up when one arrives (after the reader: removed
  // first).
  std::optional<ReadCondition> states_waiting_;
  std::unique_ptr<DataNotifier> state_arrived_;

  StateValidator validator_;
  std::vector<RobotState> inbox_;
  std::vector<SampleMeta> inbox_meta_;
  WriterGate state_writers_;  // the plant's state writer, by its publication handle
  std::uint64_t command_seq_ = 0;
  ControllerCounters counters_;

  // Serving on the receive thread: mutex_ (NodeBase's) guards the reader, the validator, the
  // command writer and the counters against the main thread's calls.
  StateHandler handler_;
  JointCommand served_command_;
  std::vector<RobotState> served_states_;
};

}  // namespace ffmpc::transport
