#pragma once
// The plant side of the DDS loop: publishes RobotState, receives JointCommand, and decides the
// torque to apply: the newest command's tau_ff + K0 (x - x0*) while it is fresh, the safe torque
// (supplied by the caller: gravity compensation with joint damping) otherwise and while the
// command asks for a safe hold (plan_status). Logs rejected
// commands, watchdog transitions and the controller's appearance and loss (liveliness).
//
// Typical loop (realtime):            lockstep: publish with awaits_command = true, then
//   node.publish_state(s);              wait_for_command(seq, timeout) before stepping.
//   node.poll();
//   node.torque(s, tau); step(tau);
//
// Or, lockstep, stepping on Cyclone's receive thread (transport.plant_dispatch; the default in
// lockstep): node.serve(stepper, first_state, first_timeout) once, then node.wait_serving() and
// node.service() on the main thread until node.serve_ended(); the command reader's listener
// validates each command (as poll), and the one answering the awaited state gets its torque
// computed (as torque) and handed to stepper.step, which steps the simulation and fills the next
// state, published from there. Only a state left unanswered for its timeout is stepped on the
// main thread (inside service(), with the safe torque).

#include <Eigen/Core>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/heartbeat.hpp"
#include "ffmpc/transport/log.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/node_base.hpp"
#include "ffmpc/transport/peer_monitor.hpp"
#include "ffmpc/transport/qos.hpp"
#include "ffmpc/transport/validation.hpp"
#include "ffmpc/transport/watchdog.hpp"
#include "ffmpc/transport/writer_gate.hpp"

namespace ffmpc::transport {

// Safe torque for the measured state, written to tau (size nu).
using SafeTorque = std::function<void(const RobotState& measured, Eigen::Ref<Eigen::VectorXd> tau)>;

struct PlantCounters {
  std::uint64_t states_published = 0;
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t commands_ignored = 0;  // from a writer other than the followed controller's
  std::uint64_t safe_mode_entries = 0;
};

// What the stepper gets for one cycle.
struct PlantStep {
  std::uint64_t state_seq = 0;  // the state stepped: the one published last
  // The command that answered it (valid during the call), or nullptr when none came within its
  // timeout (the step runs on the main thread then, and the torque is the safe torque).
  const JointCommand* command = nullptr;
  bool safe_mode = false;  // the watchdog is in safe mode (so the torque is the safe torque)
  // The torque is the safe torque: safe mode, no command yet, or a safe-hold command.
  bool safe_torque = false;
  std::int64_t arrival_ns = 0;  // PlantNode::command_arrival_ns of `command`
};

// The plant's half of one lockstep cycle for PlantNode::serve.
class PlantStepper {
 public:
  virtual ~PlantStepper() = default;
  // Applies `tau` (the torque for the state published last: the command's, or the safe torque),
  // steps the simulation and fills `next` with the next state (stamp_ns is the stepper's; seq,
  // version and awaits_command the node's). Returns whether to publish it and wait for its
  // answer; false ends serving (the run is over), an error ends it too and is returned by the
  // main thread's next service(). Runs with the node's lock held: it must not call the node,
  // except the getters that do not lock (controller(), safe_mode(), command(), watchdog()).
  [[nodiscard]] virtual Result<bool> step(const PlantStep& step,
                                          Eigen::Ref<const Eigen::VectorXd> tau,
                                          RobotState& next) = 0;
  // Right after `next` went out as state `seq`: work that may overlap the controller's answer.
  [[nodiscard]] virtual Status published(std::uint64_t /*seq*/) { return {}; }
};

class PlantNode : public NodeBase {
 private:
  struct Key {
    explicit Key() = default;
  };

 public:
  PlantNode(Key, const TransportSettings& settings, const RobotDims& dims, SafeTorque safe_torque,
            LogSink log);
  [[nodiscard]] static Result<std::unique_ptr<PlantNode>> create(const TransportSettings& settings,
                                                                 const RobotDims& dims,
                                                                 SafeTorque safe_torque,
                                                                 LogSink log = core_log("plant"));
  ~PlantNode();

  // Blocks until a controller is matched both ways, as seen from here (a reader of our states, a
  // writer of commands) and as its heartbeat reports, or until `timeout`; returns whether it is.
  // Lockstep needs this before the first state: a state written before the controller's reader
  // has discovered our writer is never delivered (volatile durability).
  [[nodiscard]] Result<bool> wait_for_controller(std::chrono::nanoseconds timeout);

  // Stamps the protocol version and the next seq (0, 1, 2, ...) into `state` and publishes it.
  // stamp_ns and awaits_command are the caller's. Returns the seq.
  [[nodiscard]] Result<std::uint64_t> publish_state(RobotState& state);

  // Takes the commands that have arrived (rejected ones are logged and dropped), then updates
  // the watchdog, the controller's liveliness and the heartbeat. Never blocks.
  [[nodiscard]] Status poll();

  // Blocks until a valid command answering `state_seq` (or a later state) has arrived, or until
  // `timeout`; returns whether it arrived. Polls meanwhile. The first transport.wait_spin_us of
  // each wait poll the listener's counter on this thread (no sleep, no wake-up when the answer
  // comes within it), then the thread sleeps until the listener wakes it.
  [[nodiscard]] Result<bool> wait_for_command(std::uint64_t state_seq,
                                              std::chrono::nanoseconds timeout);

  // The torque to apply now for `measured` (sizes as the dims): evaluates the watchdog first;
  // the safe torque in safe mode, before the first command and for a safe-hold command (then it
  // returns true: the plant should apply it as its own safe torque, not as a command).
  // Not while serving.
  bool torque(const RobotState& measured, Eigen::Ref<Eigen::VectorXd> tau);

  // Lockstep only. Publishes `first` (awaiting its answer) and from then on steps on Cyclone's
  // receive thread: the command reader's listener takes the commands and checks them (as
  // poll), and when an accepted one answers the awaited state, computes the torque (as torque,
  // watchdog first) and calls stepper.step, then publishes the state it filled and calls
  // stepper.published; the main thread is not woken. A state without a valid answer within its
  // timeout (`first_timeout` for the first, which waits for the controller's offline solve,
  // transport.timeout_ms for the others) is stepped by the main thread's service() with the safe
  // torque, under the same lock. While serving, publish_state, poll and wait_for_command are
  // errors. The stepper must outlive serving (stop_serving, or the node's destruction).
  [[nodiscard]] Status serve(PlantStepper& stepper, RobotState first,
                             std::chrono::nanoseconds first_timeout);
  // Stops serving (waits for a running step to return); the main-thread calls work again.
  void stop_serving();
  // serving(), settings() and foreign_version() (the controller's): see NodeBase.
  // Serving has ended by itself: a step returned false or failed (service() returns the failure).
  [[nodiscard]] bool serve_ended() const;
  // The main thread's part while serving: poll's bookkeeping without taking commands (the
  // watchdog, the controller's liveliness and heartbeat, our heartbeat and match status), the
  // safe-torque step of a state unanswered for its timeout, and the first failure of a step
  // since the last call. Never blocks for long.
  [[nodiscard]] Status service();
  // Sleeps until service() has something to do: the awaited state's timeout, the end of
  // serving, or `limit`, whichever comes first.
  void wait_serving(std::chrono::nanoseconds limit);

  [[nodiscard]] bool safe_mode() const { return watchdog_.safe_mode(); }
  [[nodiscard]] const CommandWatchdog& watchdog() const { return watchdog_; }
  [[nodiscard]] PeerState controller() const { return peer_.state(); }
  // The controller's newest heartbeat, if one arrived.
  [[nodiscard]] const std::optional<Heartbeat>& controller_heartbeat() const {
    return heartbeat_->peer();
  }
  // When the newest accepted command arrived in the reader: the steady-clock time (ns since its
  // epoch) stamped by the data-available listener on Cyclone's receive thread, before this
  // thread was woken or took it (0 before the first). A sample whose listener call has not run
  // yet when poll() takes it gets the previous call's stamp: exact when one command is awaited at
  // a time (lockstep, the benchmark), possibly early by one arrival otherwise.
  [[nodiscard]] std::int64_t command_arrival_ns() const { return command_arrival_ns_; }
  // The newest valid command, if any arrived.
  [[nodiscard]] const std::optional<JointCommand>& command() const { return command_; }
  // A snapshot (the receive thread updates them while serving).
  [[nodiscard]] PlantCounters counters() const {
    const std::lock_guard lock(mutex_);
    return counters_;
  }

 private:
  [[nodiscard]] Status open();
  [[nodiscard]] Result<bool> matched() const;
  [[nodiscard]] NodeStatus status() const;
  void on_watchdog(WatchdogEvent event);
  // poll's two halves: the commands, and the peer bookkeeping with the heartbeat.
  [[nodiscard]] Status take_commands(std::int64_t now);
  [[nodiscard]] Status update_peer(std::int64_t now);
  [[nodiscard]] Result<std::uint64_t> publish_locked(RobotState& state);
  // Serving (mutex_ held): the listener's hook, one step of the awaited state, and the end of
  // serving with an optional failure.
  void on_commands_arrived();
  void step_awaited(bool answered);
  // Publishes served_state_; an answer delivered inside the write (a serving controller in this
  // process) is left to step_deferred, which steps it after the write, in a loop, not nested.
  [[nodiscard]] Result<std::uint64_t> publish_served();
  void step_deferred();
  void end_serving(std::optional<Error> failure);

  SafeTorque safe_torque_;
  std::optional<Writer<RobotState>> state_writer_;
  std::optional<Reader<JointCommand>> command_reader_;
  // Wakes wait_for_command when a command arrives (declared after the reader: removed first).
  std::unique_ptr<DataNotifier> command_arrived_;

  CommandValidator validator_;
  CommandWatchdog watchdog_;
  std::optional<JointCommand> command_;
  std::vector<JointCommand> inbox_;
  std::vector<SampleMeta> inbox_meta_;
  WriterGate command_writers_;  // the controller's command writer, by its publication handle
  Eigen::VectorXd x_scratch_;
  std::optional<std::uint64_t> last_state_seq_;
  std::int64_t command_arrival_ns_ = 0;
  PlantCounters counters_;

  // Serving on the receive thread: mutex_ (NodeBase's) guards the reader, the validator, the
  // watchdog, the command, the state writer and the counters against the main thread's calls
  // (uncontended on the hot path: the main thread takes it every few ms). served_ wakes
  // wait_serving at the end.
  std::condition_variable served_;
  PlantStepper* stepper_ = nullptr;
  RobotState served_state_;  // the state published last, awaiting its answer
  Eigen::VectorXd served_tau_;
  bool awaiting_ = false;
  std::int64_t awaited_since_ns_ = 0;
  std::int64_t awaited_timeout_ns_ = 0;
  bool serve_ended_ = false;
  bool deferred_ = false;
};

}  // namespace ffmpc::transport
