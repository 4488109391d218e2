#include "ffmpc/transport/notice.hpp"

namespace ffmpc::transport {

Result<NoticeLink> NoticeLink::create(const Participant& participant,
                                      const TransportSettings& settings, NodeRole self) {
  auto w = Writer<Notice>::create(participant, notice_topic_name(settings), notice_qos(settings));
  if (!w) return std::unexpected(w.error());
  auto r = Reader<Notice>::create(participant, notice_topic_name(settings), notice_qos(settings));
  if (!r) return std::unexpected(r.error());
  return NoticeLink(std::move(*w), std::move(*r), self);
}

Result<bool> NoticeLink::send(std::int64_t now_ns, std::uint64_t rejected_seq,
                              const Rejection& rejection) {
  const std::int64_t interval = std::chrono::nanoseconds(kNoticeInterval).count();
  if (sent_ > 0 && now_ns - last_sent_ns_ < interval) {
    ++suppressed_;
    return false;
  }
  outgoing_.stamp_ns = now_ns;
  outgoing_.seq = sent_;
  outgoing_.role = self_;
  outgoing_.rejected_seq = rejected_seq;
  outgoing_.reason = rejection.reason;
  outgoing_.field = rejection.field;
  outgoing_.text = rejection.text;
  outgoing_.suppressed = suppressed_;
  if (auto ok = writer_.write(outgoing_); !ok) return std::unexpected(ok.error());
  ++sent_;
  suppressed_ = 0;
  last_sent_ns_ = now_ns;
  return true;
}

Result<std::size_t> NoticeLink::take_peer(std::vector<Notice>& out) {
  auto n = reader_.take(inbox_);
  if (!n) return std::unexpected(n.error());
  out.clear();
  for (Notice& notice : inbox_) {
    if (notice.role == self_ || notice.version != kProtocolVersion) continue;
    out.push_back(std::move(notice));
  }
  return out.size();
}

}  // namespace ffmpc::transport
