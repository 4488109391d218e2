#pragma once
// Pieces shared by the plant and controller nodes (private to the library).

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "ffmpc/transport/affinity.hpp"
#include "ffmpc/transport/dds.hpp"
#include "ffmpc/transport/heartbeat.hpp"
#include "ffmpc/transport/log.hpp"
#include "ffmpc/transport/messages.hpp"
#include "ffmpc/transport/notice.hpp"
#include "ffmpc/transport/qos.hpp"
#include "ffmpc/transport/writer_gate.hpp"

namespace ffmpc::transport::detail {

// The gate's verdict on a `what` sample (seq `seq`) of `writer`: false drops it, logging the first
// sample of a second writer; a new writer starts with a fresh seq state of `validator`.
template <class Validator>
bool pass_writer_gate(WriterGate& gate, Validator& validator, std::uint64_t writer,
                      std::uint64_t seq, std::string_view what, const LogSink& log) {
  switch (gate.check(writer)) {
    case WriterGate::Verdict::followed: return true;
    case WriterGate::Verdict::new_writer:
      if (gate.followed()) validator.forget_seq();
      return true;
    case WriterGate::Verdict::ignored:
      log(LogLevel::warning,
          fmt::format("{} seq {} from a second writer ({:#x}) ignored: this node follows writer "
                      "{:#x} while it lives; that writer's further samples are ignored silently",
                      what, seq, writer, *gate.followed()));
      return false;
    case WriterGate::Verdict::ignored_again: return false;
  }
  return false;
}

// Hands the gate the writers `notifier`'s reader saw depart since the last call: before samples
// are checked (a restarted peer's first sample is not ignored for a loss not yet noted) and with
// the liveliness counts.
inline void note_departed_writers(WriterGate& gate, DataNotifier& notifier) {
  for (const std::uint64_t w : notifier.take_departed_writers()) gate.departed(w);
}

// After `writer`'s sample was accepted: follow it, saying so when it is a new one.
inline void follow_writer(WriterGate& gate, std::uint64_t writer, std::string_view what,
                          const LogSink& log) {
  if (gate.followed() != writer) {
    log(LogLevel::info, fmt::format("following the {} writer {:#x}", what, writer));
  }
  gate.follow(writer);
}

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

// The one line both sides log (and the plant's wait_for_controller fails with) when the peer's
// heartbeat carries another protocol version.
inline std::string version_mismatch_text(std::string_view peer, std::string_view self,
                                         std::uint32_t peer_version) {
  return fmt::format(
      "protocol version mismatch: the {} speaks version {}, this {} version {} "
      "(interfaces/ffmpc.idl); build both sides from the same ffmpc.idl. Its messages are "
      "dropped",
      peer, peer_version, self, kProtocolVersion);
}

// Logs, as errors, the peers each of `endpoints` found incompatible since the last call: DDS
// never matches them, and without this line a side would only time out.
[[nodiscard]] inline Status report_incompatible_qos(const std::vector<Endpoint>& endpoints,
                                                    std::string_view self, const LogSink& log) {
  for (const Endpoint& e : endpoints) {
    auto line = take_incompatible_qos(e, self);
    if (!line) return std::unexpected(line.error());
    if (*line) log(LogLevel::error, **line);
  }
  return {};
}

// The endpoints of a node's heartbeat and notice links, for report_incompatible_qos.
inline void add_link_endpoints(std::vector<Endpoint>& endpoints, const HeartbeatLink& heartbeat,
                               const NoticeLink& notices, const TransportSettings& settings) {
  endpoints.push_back({heartbeat.reader().entity().handle(), true, heartbeat_topic_name(settings)});
  endpoints.push_back(
      {heartbeat.writer().entity().handle(), false, heartbeat_topic_name(settings)});
  endpoints.push_back({notices.reader().entity().handle(), true, notice_topic_name(settings)});
  endpoints.push_back({notices.writer().entity().handle(), false, notice_topic_name(settings)});
}

// Tells the peer about a rejection of its message `seq` (NoticeLink rate-limits); a failed
// write is logged, never the end of the run.
inline void tell_peer(NoticeLink& link, std::uint64_t seq, const Rejection& rejection,
                      const LogSink& log) {
  if (auto sent = link.send(steady_now_ns(), seq, rejection); !sent) {
    log(LogLevel::warning, fmt::format("cannot send a Notice: {}", sent.error().message()));
  }
}

// Logs the notices the peer (`peer`: "plant", "controller") sent about our messages.
[[nodiscard]] inline Status log_peer_notices(NoticeLink& link, std::vector<Notice>& scratch,
                                             std::string_view peer, const LogSink& log) {
  auto n = link.take_peer(scratch);
  if (!n) return std::unexpected(n.error());
  for (const Notice& notice : scratch) {
    log(LogLevel::warning,
        notice.suppressed == 0
            ? fmt::format("{} notice: {}", peer, notice.text)
            : fmt::format("{} notice: {} (and {} more rejections since its previous notice)", peer,
                          notice.text, notice.suppressed));
  }
  return {};
}

// ", pinned to CPU 0 (transport.cpus)" and ", DDS Security on (...)" for a node's start-up
// line, or nothing.
[[nodiscard]] inline std::string setup_note(const TransportSettings& settings) {
  std::string note;
  if (!settings.cpus.empty()) {
    note = fmt::format(", pinned to CPU {} (transport.cpus)", cpu_list(settings.cpus));
  }
  if (settings.security) note += ", " + describe(*settings.security);
  return note;
}

// The domain (only with an explicit Cyclone config) and the participant of a node; with
// transport.security, the tap that hands Cyclone's security messages to `log` (security.hpp).
[[nodiscard]] inline Status open_participant(const TransportSettings& settings, const LogSink& log,
                                             std::shared_ptr<const Domain>& domain,
                                             std::unique_ptr<CycloneLogTap>& security_log,
                                             std::optional<Participant>& participant) {
  if (auto ok = validate(settings); !ok) return ok;
  // Before the domain exists, so that Cyclone's threads start pinned (pin_process moves the
  // threads already running as well).
  if (auto ok = pin_process(settings.cpus); !ok) return ok;
  if (!settings.cyclone_config.empty()) {
    auto d = shared_domain(settings.domain, settings.cyclone_config);
    if (!d) return std::unexpected(d.error());
    domain = std::move(*d);
  }
  std::optional<Qos> qos;
  if (settings.security) {
    auto q = security_qos(*settings.security);
    if (!q) return std::unexpected(q.error());
    qos.emplace(std::move(*q));
    security_log = CycloneLogTap::open(log);
  }
  auto p = Participant::create(settings.domain, qos ? &*qos : nullptr);
  if (!p && security_log) {
    // Cyclone's own reason (a file that does not verify, a subject name that does not match).
    return std::unexpected(p.error().note(
        fmt::format("with DDS Security (transport.security): {}", security_log->last_error())));
  }
  if (!p) return std::unexpected(p.error());
  participant.emplace(std::move(*p));
  return {};
}

}  // namespace ffmpc::transport::detail
