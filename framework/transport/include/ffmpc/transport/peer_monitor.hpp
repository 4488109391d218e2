#pragma once
// Peer presence from DDS liveliness: the reader of the peer's main topic counts matched writers
// that are alive. A peer appears when that count rises from zero and is lost when it falls back
// to zero (its process died and the lease expired, or it deleted its writer). Pure: the nodes
// feed it the counts Cyclone reports.

#include <cstdint>

#include "ffmpc/transport/channel.hpp"

namespace ffmpc::transport {

enum class PeerState { never_seen, alive, lost };
enum class PeerEvent { none, appeared, lost };

[[nodiscard]] std::string_view to_string(PeerState state);

class PeerMonitor {
 public:
  PeerEvent update(const LivelinessCounts& counts);
  [[nodiscard]] PeerState state() const { return state_; }

 private:
  PeerState state_ = PeerState::never_seen;
};

}  // namespace ffmpc::transport
