#include "ffmpc/transport/watchdog.hpp"

namespace ffmpc::transport {

WatchdogEvent CommandWatchdog::command_arrived(std::int64_t now_ns) {
  last_arrival_ns_ = now_ns;
  if (!safe_mode_) return WatchdogEvent::none;
  safe_mode_ = false;
  return WatchdogEvent::left_safe_mode;
}

WatchdogEvent CommandWatchdog::update(std::int64_t now_ns) {
  if (safe_mode_ || !last_arrival_ns_) return WatchdogEvent::none;
  const std::int64_t silence = now_ns - *last_arrival_ns_;
  if (silence <= timeout_ns_) return WatchdogEvent::none;
  safe_mode_ = true;
  last_silence_ns_ = silence;
  return WatchdogEvent::entered_safe_mode;
}

}  // namespace ffmpc::transport
