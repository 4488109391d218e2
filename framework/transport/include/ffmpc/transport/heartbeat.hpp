#pragma once
// Each node's Heartbeat: its status and whether it matches the other side both ways, published
// at the heartbeat period and at once on a change; and the other side's newest Heartbeat.

#include <cstdint>
#include <optional>
#include <utility>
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
  // Heartbeats of our own role are ignored; so are those of another protocol version, whose
  // version is remembered (foreign_version) so that the node reports the mismatch once.
  [[nodiscard]] Result<bool> take_peer();
  [[nodiscard]] const std::optional<Heartbeat>& peer() const { return peer_; }
  // The protocol version of the newest peer heartbeat that was not ours (a side built from
  // another interfaces/ffmpc.idl), if any arrived.
  [[nodiscard]] const std::optional<std::uint32_t>& foreign_version() const {
    return foreign_version_;
  }
  [[nodiscard]] const Writer<Heartbeat>& writer() const { return writer_; }
  [[nodiscard]] const Reader<Heartbeat>& reader() const { return reader_; }
  // True once, the first time take_peer() saw a foreign version.
  [[nodiscard]] bool take_new_foreign_version() { return std::exchange(new_foreign_, false); }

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
  std::optional<std::uint32_t> foreign_version_;
  bool new_foreign_ = false;
  std::vector<Heartbeat> inbox_;
};

}  // namespace ffmpc::transport
