#pragma once
// The plant side of the DDS loop: publishes RobotState, receives JointCommand, and decides the
// torque to apply: the newest command's tau_ff + K0 (x - x0*) while it is fresh, the safe torque
// (supplied by the caller: gravity compensation with joint damping) otherwise. Logs rejected
// commands, watchdog transitions and the controller's appearance and loss (liveliness).
//
// Typical loop (realtime):            lockstep: publish with awaits_command = true, then
//   node.publish_state(s);              wait_for_command(seq, timeout) before stepping.
//   node.poll();
//   node.torque(s, tau); step(tau);

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/heartbeat.hpp"
#include "ffmpc/transport/log.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/peer_monitor.hpp"
#include "ffmpc/transport/qos.hpp"
#include "ffmpc/transport/validation.hpp"
#include "ffmpc/transport/watchdog.hpp"

namespace ffmpc::transport {

// Safe torque for the measured state, written to tau (size nu).
using SafeTorque = std::function<void(const RobotState& measured, Eigen::Ref<Eigen::VectorXd> tau)>;

struct PlantCounters {
  std::uint64_t states_published = 0;
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t safe_mode_entries = 0;
};

class PlantNode {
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
  PlantNode(const PlantNode&) = delete;
  PlantNode& operator=(const PlantNode&) = delete;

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

  // The torque to apply now for `measured` (sizes as the dims): evaluates the watchdog first.
  void torque(const RobotState& measured, Eigen::Ref<Eigen::VectorXd> tau);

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
  [[nodiscard]] const PlantCounters& counters() const { return counters_; }
  [[nodiscard]] const TransportSettings& settings() const { return settings_; }
  // The protocol version of the controller's heartbeat when it is not ours (logged once as an
  // error: the two sides were built from different interfaces/ffmpc.idl), else nullopt.
  [[nodiscard]] const std::optional<std::uint32_t>& foreign_version() const {
    return heartbeat_->foreign_version();
  }

 private:
  [[nodiscard]] Status open();
  [[nodiscard]] Result<bool> matched() const;
  [[nodiscard]] NodeStatus status() const;
  void on_watchdog(WatchdogEvent event);

  TransportSettings settings_;
  RobotDims dims_;
  SafeTorque safe_torque_;
  LogSink log_;
  // Declaration order is destruction order in reverse: the domain outlives everything in it.
  // Shared with the other nodes of this process on the same domain (see shared_domain).
  std::shared_ptr<const Domain> domain_;
  std::optional<Participant> participant_;
  std::optional<Writer<RobotState>> state_writer_;
  std::optional<Reader<JointCommand>> command_reader_;
  std::optional<HeartbeatLink> heartbeat_;
  // Wakes wait_for_command when a command arrives (declared after the reader: removed first).
  std::unique_ptr<DataNotifier> command_arrived_;

  CommandValidator validator_;
  CommandWatchdog watchdog_;
  PeerMonitor peer_;
  std::optional<JointCommand> command_;
  std::vector<JointCommand> inbox_;
  Eigen::VectorXd x_scratch_;
  std::optional<std::uint64_t> last_state_seq_;
  std::int64_t command_arrival_ns_ = 0;
  bool matched_ = false;
  PlantCounters counters_;
};

}  // namespace ffmpc::transport
