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
std::string notice_topic_name(const TransportSettings& s) {
  return s.topic_prefix + "notice";
}

namespace {

void set_xcdr1_only(const Qos& qos) {
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos.get(), 1, xcdr1);
}

void set_common(const Qos& qos, const TransportSettings& s) {
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, to_dds_duration(s.liveliness_lease));
  set_xcdr1_only(qos);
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
  set_xcdr1_only(qos);
  return qos;
}

Qos notice_qos(const TransportSettings& s) {
  Qos qos;
  set_common(qos, s);
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, kNoticeDepth);
  return qos;
}

std::string_view qos_policy_name(dds_qos_policy_id_t policy) {
  switch (policy) {
    case DDS_DURABILITY_QOS_POLICY_ID: return "durability";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "presentation";
    case DDS_DEADLINE_QOS_POLICY_ID: return "deadline";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "latency_budget";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "ownership";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "liveliness";
    case DDS_PARTITION_QOS_POLICY_ID: return "partition";
    case DDS_RELIABILITY_QOS_POLICY_ID: return "reliability";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "destination_order";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID: return "type_consistency";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "data_representation";
    default: return "unknown policy";
  }
}

namespace {

std::string duration_text(dds_duration_t d) {
  if (d == DDS_INFINITY) return "infinite";
  return fmt::format("{} ms", static_cast<double>(d) / 1e6);
}

}  // namespace

std::string describe_policy(const dds_qos_t* qos, dds_qos_policy_id_t policy) {
  switch (policy) {
    case DDS_DURABILITY_QOS_POLICY_ID: {
      dds_durability_kind_t kind{};
      if (!dds_qget_durability(qos, &kind)) return {};
      return kind == DDS_DURABILITY_VOLATILE ? "volatile" : "transient-local or stronger";
    }
    case DDS_DEADLINE_QOS_POLICY_ID: {
      dds_duration_t d{};
      if (!dds_qget_deadline(qos, &d)) return {};
      return duration_text(d);
    }
    case DDS_LIVELINESS_QOS_POLICY_ID: {
      dds_liveliness_kind_t kind{};
      dds_duration_t lease{};
      if (!dds_qget_liveliness(qos, &kind, &lease)) return {};
      return fmt::format("{}, lease {}", kind == DDS_LIVELINESS_AUTOMATIC ? "automatic" : "manual",
                         duration_text(lease));
    }
    case DDS_RELIABILITY_QOS_POLICY_ID: {
      dds_reliability_kind_t kind{};
      dds_duration_t blocking{};
      if (!dds_qget_reliability(qos, &kind, &blocking)) return {};
      return kind == DDS_RELIABILITY_RELIABLE ? "reliable" : "best-effort";
    }
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "XCDR1 only";
    default: return {};
  }
}

Result<std::optional<std::string>> take_incompatible_qos(const Endpoint& e, std::string_view self) {
  std::uint32_t count = 0;
  dds_qos_policy_id_t policy = DDS_INVALID_QOS_POLICY_ID;
  if (e.reader) {
    dds_requested_incompatible_qos_status_t st;
    if (auto ok = check(dds_get_requested_incompatible_qos_status(e.handle, &st),
                        "cannot read a DDS reader's incompatible-QoS status");
        !ok) {
      return std::unexpected(ok.error());
    }
    count = static_cast<std::uint32_t>(st.total_count_change);
    policy = static_cast<dds_qos_policy_id_t>(st.last_policy_id);
  } else {
    dds_offered_incompatible_qos_status_t st;
    if (auto ok = check(dds_get_offered_incompatible_qos_status(e.handle, &st),
                        "cannot read a DDS writer's incompatible-QoS status");
        !ok) {
      return std::unexpected(ok.error());
    }
    count = static_cast<std::uint32_t>(st.total_count_change);
    policy = static_cast<dds_qos_policy_id_t>(st.last_policy_id);
  }
  if (count == 0) return std::optional<std::string>{};
  Qos own;
  std::string ours;
  if (dds_get_qos(e.handle, own.get()) >= 0) ours = describe_policy(own.get(), policy);
  const std::string_view peer = e.reader ? "writer" : "reader";
  const std::string_view side = e.reader ? "requests" : "offers";
  return std::optional<std::string>(fmt::format(
      "incompatible QoS on topic '{}': {} {} of this topic discovered, but its {} QoS policy does "
      "not fit this {}'s {}, which {} {}; DDS does not match them, so nothing flows between them "
      "(docs/protocol.md, \"QoS\")",
      e.topic, count, count == 1 ? peer : std::string(peer) + "s", qos_policy_name(policy), self,
      e.reader ? "reader" : "writer", side, ours.empty() ? "Cyclone's default" : ours));
}

}  // namespace ffmpc::transport
