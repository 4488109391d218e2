#include <fmt/format.h>

#include <string_view>

#include "ffmpc/transport/affinity.hpp"
#include "ffmpc/transport/qos.hpp"

namespace ffmpc::transport {

namespace {

// The longest duration a [transport] key takes: one day, far below the int64 nanoseconds a
// duration is held in (a larger value would overflow the conversion).
constexpr double kMaxDurationMs = 86'400'000.0;

double ms(nanoseconds d) {
  return static_cast<double>(d.count()) / 1e6;
}

Bounds duration_bounds(Bounds b) {
  b.max = kMaxDurationMs;
  return b;
}

struct TransportKeys {
  TransportSettings defaults;
  std::int64_t domain = defaults.domain;
  std::string mode{to_string(defaults.mode)};
  std::optional<std::filesystem::path> cyclone_config;
  std::string topic_prefix = defaults.topic_prefix;
  std::string controller_dispatch{to_string(defaults.controller_dispatch)};
  std::string plant_dispatch{to_string(defaults.plant_dispatch)};
  double wait_spin_us = static_cast<double>(defaults.wait_spin.count()) / 1e3;
  std::vector<std::int64_t> cpus;
  std::optional<SecurityFiles> security;
  double timeout_ms = ms(defaults.command_timeout), liveliness_ms = ms(defaults.liveliness_lease);
  double state_deadline_ms = ms(defaults.state_deadline),
         command_deadline_ms = ms(defaults.command_deadline);
  double max_state_age_ms = ms(defaults.max_state_age),
         heartbeat_ms = ms(defaults.heartbeat_period);
  static void declare(Declaration<TransportKeys>& d) {
    const std::vector<std::string> dispatches{"auto", "receive_thread", "main_thread"};
    d.key("domain", &TransportKeys::domain).bounds(in(0, 230)).doc("the DDS domain");
    d.key("mode", &TransportKeys::mode)
        .choices({"lockstep", "realtime"})
        .doc("lockstep: the plant waits for each command; realtime: it does not");
    d.key("cyclone_config", &TransportKeys::cyclone_config)
        .doc("a Cyclone DDS XML config (configs/cyclonedds/); absent: CYCLONEDDS_URI");
    d.key("topic_prefix", &TransportKeys::topic_prefix).doc("the topics' names start with it");
    d.key("controller_dispatch", &TransportKeys::controller_dispatch)
        .choices(dispatches)
        .doc("where the controller handles a state (docs/dds.md)");
    d.key("plant_dispatch", &TransportKeys::plant_dispatch)
        .choices(dispatches)
        .doc("where the plant handles a command (docs/dds.md)");
    d.key("wait_spin_us", &TransportKeys::wait_spin_us)
        .bounds(in(0.0, static_cast<double>(TransportSettings::kMaxWaitSpin.count()) / 1e3))
        .unit("us")
        .doc("a wait spins this long before it sleeps");
    d.key("cpus", &TransportKeys::cpus)
        .bounds(non_negative())
        .doc("the CPUs the node's process runs on; empty: any");
    d.key("security", &TransportKeys::security)
        .doc("DDS Security on, with these files (docs/dds.md); absent: off");
    d.key("timeout_ms", &TransportKeys::timeout_ms)
        .bounds(duration_bounds(positive()))
        .unit("ms")
        .doc("the plant's watchdog: no command for this long, the safe torque");
    d.key("liveliness_ms", &TransportKeys::liveliness_ms)
        .bounds(duration_bounds(positive()))
        .unit("ms")
        .doc("the writers' liveliness lease");
    d.key("state_deadline_ms", &TransportKeys::state_deadline_ms)
        .bounds(duration_bounds(non_negative()))
        .unit("ms")
        .doc("the states' DDS deadline; 0: none");
    d.key("command_deadline_ms", &TransportKeys::command_deadline_ms)
        .bounds(duration_bounds(non_negative()))
        .unit("ms")
        .doc("the commands' DDS deadline; 0: none");
    d.key("max_state_age_ms", &TransportKeys::max_state_age_ms)
        .bounds(duration_bounds(non_negative()))
        .unit("ms")
        .doc("the controller refuses a state older than this; 0: no limit");
    d.key("heartbeat_ms", &TransportKeys::heartbeat_ms)
        .bounds(duration_bounds(positive()))
        .unit("ms")
        .doc("the heartbeats' period");
    d.check([](const ConfigView& t, TransportKeys& k) -> Status {
      if (k.topic_prefix.empty())
        return std::unexpected(t.error("topic_prefix", "must not be empty"));
      return {};
    });
  }
};

nanoseconds from_ms(double value) {
  return nanoseconds(static_cast<std::int64_t>(value * 1e6));
}

}  // namespace

KeyList transport_keys() {
  return keys<TransportKeys>();
}

Result<TransportSettings> read_transport_settings(const ConfigView& t) {
  const TransportKeys k = FFMPC_TRY(parse<TransportKeys>(t));
  TransportSettings s;
  s.domain = static_cast<std::uint32_t>(k.domain);
  s.mode = *parse_mode(k.mode);
  if (k.cyclone_config) {
    s.cyclone_config =
        "file://" + std::filesystem::absolute(*k.cyclone_config).lexically_normal().string();
  }
  s.topic_prefix = k.topic_prefix;
  s.controller_dispatch = *parse_dispatch(k.controller_dispatch);
  s.plant_dispatch = *parse_dispatch(k.plant_dispatch, "transport.plant_dispatch");
  s.wait_spin = nanoseconds(static_cast<std::int64_t>(k.wait_spin_us * 1e3));
  const int machine = machine_cpus();
  for (const std::int64_t c : k.cpus) {
    if (machine > 0 && c >= machine) {
      return std::unexpected(t.error(
          "cpus", fmt::format("lists CPU {}, but this machine has CPUs 0-{}", c, machine - 1)));
    }
    s.cpus.push_back(static_cast<int>(c));
  }
  if (k.security) s.security = FFMPC_TRY(read_security_files(FFMPC_TRY(t.table("security"))));
  s.command_timeout = from_ms(k.timeout_ms);
  s.liveliness_lease = from_ms(k.liveliness_ms);
  s.state_deadline = from_ms(k.state_deadline_ms);
  s.command_deadline = from_ms(k.command_deadline_ms);
  s.max_state_age = from_ms(k.max_state_age_ms);
  s.heartbeat_period = from_ms(k.heartbeat_ms);
  return s;
}

}  // namespace ffmpc::transport
