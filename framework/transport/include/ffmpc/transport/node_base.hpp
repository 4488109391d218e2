#pragma once
// What the plant node and the controller node share: their settings and robot sizes, the log,
// the domain and participant they open, the heartbeat link with the peer and its liveliness, and
// the lock and state of serving on Cyclone's receive thread. Each node's own code uses the
// members directly; the getters both offer are public here.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/heartbeat.hpp"
#include "ffmpc/transport/log.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/notice.hpp"
#include "ffmpc/transport/peer_monitor.hpp"
#include "ffmpc/transport/qos.hpp"

namespace ffmpc::transport {

class NodeBase {
 public:
  NodeBase(const NodeBase&) = delete;
  NodeBase& operator=(const NodeBase&) = delete;

  [[nodiscard]] bool serving() const { return serving_.load(); }
  [[nodiscard]] const TransportSettings& settings() const { return settings_; }
  // The protocol version of the peer's heartbeat when it is not ours (logged once as an error:
  // the two sides were built from different interfaces/ffmpc.idl), else nullopt.
  [[nodiscard]] const std::optional<std::uint32_t>& foreign_version() const {
    return heartbeat_->foreign_version();
  }

 protected:
  NodeBase(const TransportSettings& settings, const RobotDims& dims, LogSink log)
      : settings_(settings), dims_(dims), log_(std::move(log)) {}
  // Never deleted through a NodeBase: a node is owned as itself.
  ~NodeBase() = default;

  TransportSettings settings_;
  RobotDims dims_;
  LogSink log_;
  // Declaration order is destruction order in reverse: the domain and the participant outlive
  // the readers and writers of the node (members of the derived class, destroyed first).
  // Shared with the other nodes of this process on the same domain (see shared_domain).
  std::shared_ptr<const Domain> domain_;
  // With transport.security: Cyclone's security messages in log_ (security.hpp); outlives the
  // participant, whose teardown may still report.
  std::unique_ptr<CycloneLogTap> security_log_;
  std::optional<Participant> participant_;
  std::optional<HeartbeatLink> heartbeat_;
  // The rejections this node tells the peer, and the peer's.
  std::optional<NoticeLink> notices_;
  std::vector<Notice> peer_notices_;
  PeerMonitor peer_;
  bool matched_ = false;
  // The node's readers and writers, whose incompatible-QoS statuses update_peer reports.
  std::vector<Endpoint> endpoints_;

  // Serving on the receive thread: mutex_ guards what the node's calls and its listener share
  // (each node says what), serve_error_ the first failure of the receive thread since the last
  // service().
  mutable std::mutex mutex_;
  std::atomic<bool> serving_{false};
  std::optional<Error> serve_error_;
};

}  // namespace ffmpc::transport
