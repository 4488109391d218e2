#pragma once
// Each node's Notice link: tells the peer which of its messages this node rejected and why
// (docs/protocol.md, "Notice"), at most one notice per kNoticeInterval (the rejections in
// between are counted in the next notice's `suppressed`), and takes the peer's notices.

#include <chrono>
#include <cstdint>
#include <utility>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/qos.hpp"
#include "ffmpc/transport/validation.hpp"

namespace ffmpc::transport {

// A driver with a systematic error (a wrong size) is rejected at the plant rate; ten notices a
// second tell it as much as two thousand.
inline constexpr std::chrono::milliseconds kNoticeInterval{100};

class NoticeLink {
 public:
  [[nodiscard]] static Result<NoticeLink> create(const Participant& participant,
                                                 const TransportSettings& settings, NodeRole self);

  // Tells the peer that its message `rejected_seq` was rejected for `rejection`, unless the
  // previous notice went out less than kNoticeInterval before `now_ns` (steady clock); returns
  // whether it went out.
  [[nodiscard]] Result<bool> send(std::int64_t now_ns, std::uint64_t rejected_seq,
                                  const Rejection& rejection);
  // The peer's notices that arrived since the last call, oldest first; this node's own (its
  // reader receives them too) and those of another protocol version are dropped.
  [[nodiscard]] Result<std::size_t> take_peer(std::vector<Notice>& out);

  [[nodiscard]] std::uint64_t sent() const { return sent_; }
  [[nodiscard]] const Writer<Notice>& writer() const { return writer_; }
  [[nodiscard]] const Reader<Notice>& reader() const { return reader_; }

 private:
  NoticeLink(Writer<Notice> writer, Reader<Notice> reader, NodeRole self)
      : writer_(std::move(writer)), reader_(std::move(reader)), self_(self) {}

  Writer<Notice> writer_;
  Reader<Notice> reader_;
  NodeRole self_;
  std::uint64_t sent_ = 0;
  std::uint32_t suppressed_ = 0;
  std::int64_t last_sent_ns_ = 0;
  Notice outgoing_;
  std::vector<Notice> inbox_;
};

}  // namespace ffmpc::transport
