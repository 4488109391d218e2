#include "ffmpc/transport/qos.hpp"

#include <fmt/format.h>

namespace ffmpc::transport {

std::string_view to_string(Mode mode) {
  switch (mode) {
    case Mode::lockstep: return "lockstep";
    case Mode::realtime: return "realtime";
  }
  return "?";
}

Result<Mode> parse_mode(std::string_view text) {
  if (text == "lockstep") return Mode::lockstep;
  if (text == "realtime") return Mode::realtime;
  return fail(ErrorKind::config,
              fmt::format("unknown transport mode '{}'; expected 'lockstep' or 'realtime'{}", text,
                          did_you_mean(text, {"lockstep", "realtime"})));
}

std::string_view to_string(Dispatch dispatch) {
  switch (dispatch) {
    case Dispatch::automatic: return "auto";
    case Dispatch::receive_thread: return "receive_thread";
    case Dispatch::main_thread: return "main_thread";
  }
  return "?";
}

Result<Dispatch> parse_dispatch(std::string_view text, std::string_view key) {
  if (text == "auto") return Dispatch::automatic;
  if (text == "receive_thread") return Dispatch::receive_thread;
  if (text == "main_thread") return Dispatch::main_thread;
  return fail(
      ErrorKind::config,
      fmt::format("{}: unknown value '{}'; expected 'auto', 'receive_thread' or "
                  "'main_thread'{}",
                  key, text, did_you_mean(text, {"auto", "receive_thread", "main_thread"})));
}

Dispatch dispatch_of(const TransportSettings& s) {
  if (s.controller_dispatch != Dispatch::automatic) return s.controller_dispatch;
  return s.mode == Mode::lockstep ? Dispatch::receive_thread : Dispatch::main_thread;
}

Dispatch plant_dispatch_of(const TransportSettings& s) {
  if (s.plant_dispatch != Dispatch::automatic) return s.plant_dispatch;
  return s.mode == Mode::lockstep ? Dispatch::receive_thread : Dispatch::main_thread;
}

Status validate(const TransportSettings& s) {
  auto bad = [](std::string_view key, std::string_view why) {
    return fail(ErrorKind::config, fmt::format("transport.{} {}", key, why));
  };
  if (s.domain > 230) return bad("domain", "must be in 0..230 (Cyclone's port mapping)");
  if (s.command_timeout.count() <= 0) return bad("timeout_ms", "must be positive");
  if (s.liveliness_lease.count() <= 0) return bad("liveliness_ms", "must be positive");
  if (s.state_deadline.count() < 0) return bad("state_deadline_ms", "must not be negative");
  if (s.command_deadline.count() < 0) return bad("command_deadline_ms", "must not be negative");
  if (s.max_state_age.count() < 0) return bad("max_state_age_ms", "must not be negative");
  if (s.heartbeat_period.count() <= 0) return bad("heartbeat_ms", "must be positive");
  if (s.topic_prefix.empty()) return bad("topic_prefix", "must not be empty");
  if (s.wait_spin.count() < 0 || s.wait_spin > TransportSettings::kMaxWaitSpin) {
    return bad("wait_spin_us", "must be in 0..1000 (microseconds)");
  }
  for (const int c : s.cpus) {
    if (c < 0) return bad("cpus", fmt::format("lists CPU {}: CPU numbers start at 0", c));
  }
  if (s.mode == Mode::realtime && s.plant_dispatch == Dispatch::receive_thread) {
    return bad("plant_dispatch",
               "= 'receive_thread' needs transport.mode = 'lockstep' (a realtime plant steps on "
               "its own clock); use 'auto' or 'main_thread'");
  }
  return {};
}

std::string state_topic_name(const TransportSettings& s) {
  return s.topic_prefix + "robot_state";
}
std::string command_topic_name(const TransportSettings& s) {
  return s.topic_prefix + "joint_command";
}
std::string heartbeat_topic_name(const TransportSettings& s) {
  return s.topic_prefix + "heartbeat";
}

namespace {

void set_common(const Qos& qos, const TransportSettings& s) {
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, to_dds_duration(s.liveliness_lease));
}

}  // namespace

Qos state_qos(const TransportSettings& s) {
  Qos qos;
  set_common(qos, s);
  if (s.mode == Mode::lockstep) {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
  }
  dds_qset_deadline(qos.get(), to_dds_duration(s.state_deadline));
  return qos;
}

Qos command_qos(const TransportSettings& s) {
  Qos qos;
  set_common(qos, s);
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  if (s.mode == Mode::lockstep) {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
  }
  dds_qset_deadline(qos.get(), to_dds_duration(s.command_deadline));
  return qos;
}

Qos command_writer_qos(const TransportSettings& s) {
  Qos qos = command_qos(s);
  if (s.mode == Mode::lockstep) {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, kLockstepCommandWriterDepth);
  }
  return qos;
}

Qos state_writer_qos(const TransportSettings& s) {
  Qos qos = state_qos(s);
  if (s.mode == Mode::lockstep) {
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, kLockstepStateWriterDepth);
  }
  return qos;
}

Qos heartbeat_qos(const TransportSettings& s) {
  Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, to_dds_duration(s.liveliness_lease));
  return qos;
}

}  // namespace ffmpc::transport
