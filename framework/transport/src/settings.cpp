#include <fmt/format.h>

#include <array>
#include <string_view>

#include "ffmpc/transport/affinity.hpp"
#include "ffmpc/transport/qos.hpp"

namespace ffmpc::transport {

namespace {

// The longest duration a [transport] key takes: one day, far below the int64 nanoseconds a
// duration is held in (a larger value would overflow the conversion).
constexpr double kMaxDurationMs = 86'400'000.0;

// A duration key in milliseconds (integers or floats) with a default, at most kMaxDurationMs.
Result<nanoseconds> read_ms(const ConfigView& t, std::string_view key, nanoseconds fallback,
                            Bounds bounds) {
  bounds.max = kMaxDurationMs;
  auto ms = t.get_double(key, static_cast<double>(fallback.count()) / 1e6, bounds);
  if (!ms) return std::unexpected(ms.error());
  return nanoseconds(static_cast<std::int64_t>(*ms * 1e6));
}

}  // namespace

Result<TransportSettings> read_transport_settings(const ConfigView& t) {
  TransportSettings s;
  auto domain = t.get_int("domain", s.domain, in(0, 230));
  if (!domain) return std::unexpected(domain.error());
  s.domain = static_cast<std::uint32_t>(*domain);
  constexpr std::array<std::string_view, 2> modes{"lockstep", "realtime"};
  auto mode = t.get_choice("mode", modes, std::string(to_string(s.mode)));
  if (!mode) return std::unexpected(mode.error());
  s.mode = *parse_mode(*mode);
  if (t.has("cyclone_config")) {
    auto path = t.get_existing_path("cyclone_config");
    if (!path) return std::unexpected(path.error());
    s.cyclone_config = "file://" + std::filesystem::absolute(*path).lexically_normal().string();
  }
  auto prefix = t.get_string("topic_prefix", s.topic_prefix);
  if (!prefix) return std::unexpected(prefix.error());
  if (prefix->empty()) return std::unexpected(t.error("topic_prefix", "must not be empty"));
  s.topic_prefix = *prefix;
  constexpr std::array<std::string_view, 3> dispatches{"auto", "receive_thread", "main_thread"};
  auto dispatch = t.get_choice("controller_dispatch", dispatches,
                               std::string(to_string(s.controller_dispatch)));
  if (!dispatch) return std::unexpected(dispatch.error());
  s.controller_dispatch = *parse_dispatch(*dispatch);
  auto plant_dispatch =
      t.get_choice("plant_dispatch", dispatches, std::string(to_string(s.plant_dispatch)));
  if (!plant_dispatch) return std::unexpected(plant_dispatch.error());
  s.plant_dispatch = *parse_dispatch(*plant_dispatch, "transport.plant_dispatch");
  auto spin =
      t.get_double("wait_spin_us", static_cast<double>(s.wait_spin.count()) / 1e3,
                   in(0.0, static_cast<double>(TransportSettings::kMaxWaitSpin.count()) / 1e3));
  if (!spin) return std::unexpected(spin.error());
  s.wait_spin = nanoseconds(static_cast<std::int64_t>(*spin * 1e3));
  auto cpus = t.get_ints("cpus", {}, non_negative());
  if (!cpus) return std::unexpected(cpus.error());
  const int machine = machine_cpus();
  for (const std::int64_t c : *cpus) {
    if (machine > 0 && c >= machine) {
      return std::unexpected(t.error(
          "cpus", fmt::format("lists CPU {}, but this machine has CPUs 0-{}", c, machine - 1)));
    }
    s.cpus.push_back(static_cast<int>(c));
  }
  auto security = t.optional_table("security");
  if (!security) return std::unexpected(security.error());
  if (*security) {
    auto files = read_security_files(**security);
    if (!files) return std::unexpected(files.error());
    s.security = std::move(*files);
  }
  struct Duration {
    std::string_view key;
    nanoseconds* value;
    Bounds bounds;
  };
  for (const Duration& d : {Duration{"timeout_ms", &s.command_timeout, positive()},
                            Duration{"liveliness_ms", &s.liveliness_lease, positive()},
                            Duration{"state_deadline_ms", &s.state_deadline, non_negative()},
                            Duration{"command_deadline_ms", &s.command_deadline, non_negative()},
                            Duration{"max_state_age_ms", &s.max_state_age, non_negative()},
                            Duration{"heartbeat_ms", &s.heartbeat_period, positive()}}) {
    auto v = read_ms(t, d.key, *d.value, d.bounds);
    if (!v) return std::unexpected(v.error());
    *d.value = *v;
  }
  return s;
}

}  // namespace ffmpc::transport
