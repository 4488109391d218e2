#pragma once
// Each node's Heartbeat: its status and whether it matches the other side both ways, published
// at the heartbeat period and at once on a change; and the other side's newest Heartbeat.

#include <cstdint>
#include <optional>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/qos.hpp"

namespace ffmpc::transport {

class HeartbeatLink {
 public:
  [[nodiscard]] static Result<HeartbeatLink> create(const Participant& participant,
                                                    const TransportSettings& settings,
                                                    NodeRole self);

  // Publishes when the period has passed since the last one or when status or peer_matched
  // changed.
  [[nodiscard]] Status update(std::int64_t now_ns, NodeStatus status, bool peer_matched);
  // Takes the heartbeats that arrived; returns whether the peer's status changed (or is new).
  // Heartbeats of our own role or of another protocol version are ignored.
  [[nodiscard]] Result<bool> take_peer();
  [[nodiscard]] const std::optional<Heartbeat>& peer() const { return peer_; }

 private:
  HeartbeatLink(Writer<Heartbeat> writer, Reader<Heartbeat> reader, NodeRole self,
                std::int64_t period_ns)
      : writer_(std::move(writer)),
        reader_(std::move(reader)),
        self_(self),
        period_ns_(period_ns) {}

  Writer<Heartbeat> writer_;
  Reader<Heartbeat> reader_;
  NodeRole self_;
  std::int64_t period_ns_;
  Heartbeat last_sent_;
  bool sent_any_ = false;
  std::optional<Heartbeat> peer_;
  std::vector<Heartbeat> inbox_;
};

}  // namespace ffmpc::transport
