#include "ffmpc/transport/peer_monitor.hpp"

namespace ffmpc::transport {

std::string_view to_string(PeerState state) {
  switch (state) {
    case PeerState::never_seen: return "never seen";
    case PeerState::alive: return "alive";
    case PeerState::lost: return "lost";
  }
  return "?";
}

PeerEvent PeerMonitor::update(const LivelinessCounts& counts) {
  if (counts.alive > 0 && state_ != PeerState::alive) {
    state_ = PeerState::alive;
    return PeerEvent::appeared;
  }
  if (counts.alive == 0 && state_ == PeerState::alive) {
    state_ = PeerState::lost;
    return PeerEvent::lost;
  }
  return PeerEvent::none;
}

}  // namespace ffmpc::transport
