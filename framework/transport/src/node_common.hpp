#pragma once
// Pieces shared by the plant and controller nodes (private to the library).

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

#include "ffmpc/transport/dds.hpp"
#include "ffmpc/transport/qos.hpp"

namespace ffmpc::transport::detail {

inline std::int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline std::int64_t realtime_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The domain (only with an explicit Cyclone config) and the participant of a node.
[[nodiscard]] inline Status open_participant(const TransportSettings& settings,
                                             std::shared_ptr<const Domain>& domain,
                                             std::optional<Participant>& participant) {
  if (auto ok = validate(settings); !ok) return ok;
  if (!settings.cyclone_config.empty()) {
    auto d = shared_domain(settings.domain, settings.cyclone_config);
    if (!d) return std::unexpected(d.error());
    domain = std::move(*d);
  }
  auto p = Participant::create(settings.domain);
  if (!p) return std::unexpected(p.error());
  participant.emplace(std::move(*p));
  return {};
}

}  // namespace ffmpc::transport::detail
