#include "ffmpc/transport/heartbeat.hpp"

namespace ffmpc::transport {

Result<HeartbeatLink> HeartbeatLink::create(const Participant& participant,
                                            const TransportSettings& settings, NodeRole self) {
  auto w = Writer<Heartbeat>::create(participant, heartbeat_topic_name(settings),
                                     heartbeat_qos(settings));
  if (!w) return std::unexpected(w.error());
  auto r = Reader<Heartbeat>::create(participant, heartbeat_topic_name(settings),
                                     heartbeat_qos(settings));
  if (!r) return std::unexpected(r.error());
  return HeartbeatLink(std::move(*w), std::move(*r), self, settings.heartbeat_period.count());
}

Status HeartbeatLink::update(std::int64_t now_ns, NodeStatus status, bool peer_matched) {
  const bool changed =
      !sent_any_ || status != last_sent_.status || peer_matched != last_sent_.peer_matched;
  if (!changed && now_ns - last_sent_.stamp_ns < period_ns_) return {};
  Heartbeat hb;
  hb.stamp_ns = now_ns;
  hb.seq = sent_any_ ? last_sent_.seq + 1 : 0;
  hb.role = self_;
  hb.status = status;
  hb.peer_matched = peer_matched;
  if (auto ok = writer_.write(hb); !ok) return ok;
  last_sent_ = hb;
  sent_any_ = true;
  return {};
}

Result<bool> HeartbeatLink::take_peer() {
  auto n = reader_.take(inbox_);
  if (!n) return std::unexpected(n.error());
  bool changed = false;
  for (const Heartbeat& hb : inbox_) {
    if (hb.role == self_) continue;
    if (hb.version != kProtocolVersion) {
      if (foreign_version_ != hb.version) new_foreign_ = true;
      foreign_version_ = hb.version;
      continue;
    }
    changed = changed || !peer_ || peer_->status != hb.status;
    peer_ = hb;
  }
  return changed;
}

}  // namespace ffmpc::transport
