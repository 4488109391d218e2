#pragma once
// The one writer of the peer's topic a node follows (per-writer sequence state, docs/protocol.md,
// "Safety"). The first writer with an accepted sample is followed; a sample of another writer is
// ignored (the node logs it once per writer) while the followed writer lives. Once the followed
// writer is gone (its liveliness lost, or deleted), the next writer with an accepted sample is
// followed with its own sequence numbers: a restarted peer is accepted, an injected sample of a
// second writer locks nobody out. Pure: the nodes feed it each sample's writer (its publication
// handle), each writer whose liveliness was lost (DataNotifier::take_departed_writers) and the
// reader's liveliness counts.
#include <cstdint>
#include <optional>
#include <set>

#include "ffmpc/transport/channel.hpp"

namespace ffmpc::transport {

class WriterGate {
 public:
  enum class Verdict {
    followed,       // the followed writer: check the sample as usual
    new_writer,     // none followed, or the followed one is gone: check it with a fresh seq state
    ignored,        // another writer while the followed one lives (first sample of that writer)
    ignored_again,  // the same, already reported
  };
  [[nodiscard]] Verdict check(std::uint64_t writer);
  // `writer`'s sample was accepted: it is followed from now on.
  void follow(std::uint64_t writer);
  // `writer` lost its liveliness or was deleted: gone, when it is the followed one.
  void departed(std::uint64_t writer);
  // The reader's liveliness counts: the followed writer is gone when no writer is alive.
  void update(const LivelinessCounts& counts);
  [[nodiscard]] std::optional<std::uint64_t> followed() const { return followed_; }
  [[nodiscard]] bool followed_gone() const { return gone_; }
  [[nodiscard]] std::uint64_t ignored_samples() const { return ignored_; }

 private:
  std::optional<std::uint64_t> followed_;
  bool gone_ = false;
  std::set<std::uint64_t> reported_;
  std::uint64_t ignored_ = 0;
};

}  // namespace ffmpc::transport
