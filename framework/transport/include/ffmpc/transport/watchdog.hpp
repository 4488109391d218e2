#pragma once
// The plant's command watchdog, a pure state machine on an explicit clock (nanoseconds of a
// monotonic clock) so that tests drive it without sleeping.
//
// A command is fresh while now - (arrival of the newest valid command) <= timeout. Without a
// fresh command the plant applies its safe torque (gravity compensation with joint damping).
// The watchdog starts in safe mode: before the first command there is nothing else to apply.

#include <chrono>
#include <cstdint>
#include <optional>

namespace ffmpc::transport {

enum class WatchdogEvent { none, entered_safe_mode, left_safe_mode };

class CommandWatchdog {
 public:
  explicit CommandWatchdog(std::chrono::nanoseconds timeout) : timeout_ns_(timeout.count()) {}

  // A valid command arrived at `now_ns`: leaves safe mode at once.
  WatchdogEvent command_arrived(std::int64_t now_ns);
  // Re-evaluates freshness at `now_ns`: enters safe mode when the newest command has expired.
  WatchdogEvent update(std::int64_t now_ns);

  [[nodiscard]] bool safe_mode() const { return safe_mode_; }
  // How long the plant had been without a command when it last entered safe mode.
  [[nodiscard]] std::optional<std::int64_t> last_silence_ns() const { return last_silence_ns_; }
  [[nodiscard]] std::optional<std::int64_t> last_arrival_ns() const { return last_arrival_ns_; }
  [[nodiscard]] std::int64_t timeout_ns() const { return timeout_ns_; }

 private:
  std::int64_t timeout_ns_;
  std::optional<std::int64_t> last_arrival_ns_;
  std::optional<std::int64_t> last_silence_ns_;
  bool safe_mode_ = true;
};

}  // namespace ffmpc::transport
