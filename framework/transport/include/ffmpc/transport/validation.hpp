#pragma once
// Checks of received messages against the protocol and the robot model. Each rejection says why
// (a RejectReason and the field) and carries the log line the node prints, e.g.
//   "state seq 12 rejected: q has 6 entries, the model has nq = 7";
// the node also tells the peer in a Notice (notice.hpp).

#include <cstdint>
#include <expected>
#include <optional>
#include <string>

#include "ffmpc/core/error.hpp"
#include "ffmpc/transport/messages.hpp"

namespace ffmpc::transport {

struct Rejection {
  RejectReason reason = RejectReason::value;
  std::string field;  // the offending field ("q"); empty when it is the message as a whole
  std::string text;   // the log line
  [[nodiscard]] const std::string& message() const { return text; }
  [[nodiscard]] const std::string& to_string() const { return text; }
};

// Accepted, or the rejection.
using Verdict = std::expected<void, Rejection>;

[[nodiscard]] bool all_finite(const RobotState& state);
[[nodiscard]] bool all_finite(const JointCommand& command);

// Sizes and finiteness of a command about to be published (the controller never publishes a
// non-finite command).
[[nodiscard]] Status check_outgoing(const JointCommand& command, const RobotDims& dims);

// Controller side: version, sizes, finite values, seq strictly increasing.
class StateValidator {
 public:
  explicit StateValidator(const RobotDims& dims) : dims_(dims) {}
  // Checks `state` and, when it passes, records its seq as the last accepted one.
  [[nodiscard]] Verdict admit(const RobotState& state);
  [[nodiscard]] std::optional<std::uint64_t> last_seq() const { return last_seq_; }
  // A new writer (a restarted plant) counts its seq from scratch.
  void forget_seq() { last_seq_.reset(); }

 private:
  RobotDims dims_;
  std::optional<std::uint64_t> last_seq_;
};

// Plant side: version, sizes (gain and x_ref consistent with the feedback state), finite values,
// seq strictly increasing, and state_seq not ahead of the last state the plant published.
class CommandValidator {
 public:
  explicit CommandValidator(const RobotDims& dims) : dims_(dims) {}
  [[nodiscard]] Verdict admit(const JointCommand& command,
                              std::optional<std::uint64_t> last_published_state_seq);
  [[nodiscard]] std::optional<std::uint64_t> last_seq() const { return last_seq_; }
  // A new writer (a restarted controller) counts its seq from scratch.
  void forget_seq() { last_seq_.reset(); }

 private:
  RobotDims dims_;
  std::optional<std::uint64_t> last_seq_;
};

}  // namespace ffmpc::transport
