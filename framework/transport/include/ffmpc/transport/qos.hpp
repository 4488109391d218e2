#pragma once
// Transport settings (the [transport] table of a config) and the QoS profiles of the three topics.
//
// lockstep: state and command reliable, keep-all readers. Every sample counts: the controller
//           averages the states since its last plan and the plant waits for the command
//           answering each state it marked `awaits_command`. The writers keep the last few
//           samples instead of all (state_writer_qos, command_writer_qos: a keep-all writer
//           written from Cyclone's receive thread can deadlock).
// realtime: state best-effort, keep-last 1 (a late measurement is worth less than the next one);
//           command reliable, keep-last 1 (the newest plan must arrive, older ones are obsolete).
// Both: volatile durability; automatic liveliness with the configured lease, so that a peer
// whose process dies is reported within about one lease; a deadline on state and command when
// configured (missed deadlines are counted by Cyclone and read back by the nodes).
// Heartbeat: reliable, keep-last 1, transient-local so a late joiner sees the peer's status.
// Notice: reliable, keep-last 8, volatile.
// Every profile allows the XCDR1 data representation only: the nodes write it, and a reader
// that also accepted XCDR2 would hand Cyclone's XCDR2 normalizer samples it mishandles
// (channel.hpp, from_cdr). A writer offering XCDR2 alone does not match (incompatible QoS).

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/transport/dds.hpp"
#include "ffmpc/transport/security.hpp"

namespace ffmpc::transport {

enum class Mode { lockstep, realtime };

[[nodiscard]] std::string_view to_string(Mode mode);
// "lockstep" or "realtime"; anything else is an error naming the accepted values.
[[nodiscard]] Result<Mode> parse_mode(std::string_view text);

using std::chrono::nanoseconds;

// Where a controller answers the states (transport.controller_dispatch): on Cyclone's receive
// thread, inside the reader's data-available listener (no wake-up of the controller's main
// thread; every state answered in order), or on the main thread after a wake-up. `automatic`:
// the receive thread in lockstep, the main thread in realtime (a solve in the listener would hold
// the receive thread while newer states queue behind it; docs/dds.md, "How the nodes wait").
enum class Dispatch { automatic, receive_thread, main_thread };

[[nodiscard]] std::string_view to_string(Dispatch dispatch);
// "auto", "receive_thread" or "main_thread"; anything else is an error naming `key` (the config
// key the text came from).
[[nodiscard]] Result<Dispatch> parse_dispatch(
    std::string_view text, std::string_view key = "transport.controller_dispatch");

struct TransportSettings {
  std::uint32_t domain = 0;
  Mode mode = Mode::lockstep;
  // Topic names are topic_prefix + "robot_state" / "joint_command" / "heartbeat".
  std::string topic_prefix = "ffmpc_";
  // Cyclone configuration (XML text or file:// URI); empty: CYCLONEDDS_URI decides.
  std::string cyclone_config;
  // Plant watchdog: no fresh command for this long means the safe torque.
  nanoseconds command_timeout = std::chrono::milliseconds(50);
  // Liveliness lease of the state and command writers (automatic liveliness).
  nanoseconds liveliness_lease = std::chrono::milliseconds(500);
  // Offered/requested deadline of state and command; zero: none.
  nanoseconds state_deadline{0};
  nanoseconds command_deadline{0};
  // Controller side, realtime only: a state older than this (writer's source timestamp against
  // the reader's clock; across hosts this needs synchronised clocks) is stale; zero: no check.
  nanoseconds max_state_age{0};
  // Period of the Heartbeat each node publishes.
  nanoseconds heartbeat_period = std::chrono::milliseconds(200);
  // Controller side: where states are answered (see Dispatch; resolve with dispatch_of).
  Dispatch controller_dispatch = Dispatch::automatic;
  // Plant side, lockstep: where the plant steps on the answer (transport.plant_dispatch; resolve
  // with plant_dispatch_of). receive_thread: PlantNode::serve, the command reader's listener
  // applies the command, steps the simulation and publishes the next state, so the plant's
  // main thread is not woken per cycle; main_thread: wait_for_command on the main thread.
  // `automatic`: the receive thread in lockstep, the main thread in realtime (a realtime plant
  // steps on its own clock; receive_thread is an error there).
  Dispatch plant_dispatch = Dispatch::automatic;
  // Plant side: how long PlantNode::wait_for_command polls for the answer before it sleeps (a
  // core busy for at most this long per wait; saves the plant's wake-up when the answer comes
  // within it). 0 to 1000 us. Not used (0) when the plant's process may run on one CPU only
  // (transport.cpus = [n], or taskset): the spin would keep the answer's receive thread off it.
  nanoseconds wait_spin = kDefaultWaitSpin;
  static constexpr nanoseconds kDefaultWaitSpin = std::chrono::microseconds(100);
  static constexpr nanoseconds kMaxWaitSpin = std::chrono::microseconds(1000);
  // The CPUs the node's whole process runs on (transport.cpus, affinity.hpp); empty: the
  // process's affinity is left alone. On one host, the same single CPU for the plant and the
  // controller takes the cross-core wake-up out of each lockstep round trip.
  std::vector<int> cpus;
  // DDS Security (transport.security, security.hpp): this node's identity, permissions and the
  // domain's governance; unset: no security.
  std::optional<SecurityFiles> security;
};

// The controller's dispatch in effect: `automatic` resolved by the mode.
[[nodiscard]] Dispatch dispatch_of(const TransportSettings& settings);
// The plant's dispatch in effect: `automatic` resolved by the mode.
[[nodiscard]] Dispatch plant_dispatch_of(const TransportSettings& settings);

// Reads the [transport] table: domain, mode, timeout_ms, cyclone_config (a file, relative to the
// config's directory; becomes a file:// URI), liveliness_ms, state_deadline_ms,
// command_deadline_ms, max_state_age_ms, heartbeat_ms, topic_prefix, controller_dispatch,
// plant_dispatch, wait_spin_us, cpus, and the table security (read_security_files). Every key is
// optional (the
// defaults above); errors carry the file position and key path.
[[nodiscard]] Result<TransportSettings> read_transport_settings(const ConfigView& table);
// The declaration of [transport]'s keys.
[[nodiscard]] KeyList transport_keys();

// Checks the values that make no sense (non-positive timeout or lease, negative deadlines, the
// plant on the receive thread in realtime, a negative CPU).
[[nodiscard]] Status validate(const TransportSettings& settings);

[[nodiscard]] std::string state_topic_name(const TransportSettings& settings);
[[nodiscard]] std::string command_topic_name(const TransportSettings& settings);
[[nodiscard]] std::string heartbeat_topic_name(const TransportSettings& settings);
[[nodiscard]] std::string notice_topic_name(const TransportSettings& settings);

// QoS for both the writer and the reader of a topic (DDS matches them when equal).
[[nodiscard]] Qos state_qos(const TransportSettings& settings);
[[nodiscard]] Qos command_qos(const TransportSettings& settings);
// The controller's command writer: command_qos, except that in lockstep it keeps the last
// kLockstepCommandWriterDepth commands instead of all (history is not matched between writer and
// reader: the plant's reader stays keep-all). A keep-all writer blocks in dds_write while its
// unacknowledged data exceeds Cyclone's high-water mark (30 kB at first), until acknowledgements
// arrive; they are processed by the receive thread, so a controller answering on the receive
// thread (Dispatch::receive_thread) would wait for itself until max_blocking_time (1 s) and drop
// the command (seen in bench_transport: "DDS write failed: Timeout"). A keep-last writer holds at
// most that many commands (a few kB), never blocks, and can still resend each of them; in
// lockstep one command is in flight at a time.
[[nodiscard]] Qos command_writer_qos(const TransportSettings& settings);
inline constexpr int kLockstepCommandWriterDepth = 8;
// The plant's state writer: state_qos, except that in lockstep it keeps the last
// kLockstepStateWriterDepth states instead of all, for the same reason: a plant stepping on the
// receive thread (transport.plant_dispatch) publishes the next state from there, and a keep-all
// writer would throttle waiting for acknowledgements only that thread processes. The
// controller's reader stays keep-all. Nothing the loop counts can be lost: a reliable keep-last
// writer drops a state from its history only once that many newer states were written, and the
// reader has every state it was sent unless the network lost it and it had to be resent; a
// lockstep plant writes the next state only after the answer to the one before (so that one has
// arrived), or one command timeout later in safe mode, and the 2 kHz / 500 Hz pattern of
// bench_transport and the tests has 4 states in flight at most. The history (8 states of about
// 250 bytes) also stays below Cyclone's 30 kB high-water mark, so this writer never blocks.
[[nodiscard]] Qos state_writer_qos(const TransportSettings& settings);
inline constexpr int kLockstepStateWriterDepth = 8;
[[nodiscard]] Qos heartbeat_qos(const TransportSettings& settings);
// Notice: reliable, keep-last kNoticeDepth, volatile (a notice is about what happens now), with
// the data writers' liveliness.
[[nodiscard]] Qos notice_qos(const TransportSettings& settings);
inline constexpr int kNoticeDepth = 8;

// The name of a QoS policy as DDS reports it in an incompatible-QoS status ("liveliness").
[[nodiscard]] std::string_view qos_policy_name(dds_qos_policy_id_t policy);
// What `qos` sets for `policy`, for a log line ("automatic, lease 500 ms"); empty for a policy
// the nodes leave at Cyclone's default.
[[nodiscard]] std::string describe_policy(const dds_qos_t* qos, dds_qos_policy_id_t policy);

// A reader or writer of a node, whose incompatible-QoS status the node reports.
struct Endpoint {
  dds_entity_t handle = 0;
  bool reader = false;
  std::string topic;
};
// The error line for the peers `endpoint` found incompatible since the last call (DDS discovered
// them and refused to match: nothing will flow between them), naming the topic, the policy DDS
// reports and what this endpoint sets for it; nullopt when there were none. `self` names the
// node ("controller", "plant").
[[nodiscard]] Result<std::optional<std::string>> take_incompatible_qos(const Endpoint& endpoint,
                                                                       std::string_view self);

}  // namespace ffmpc::transport
