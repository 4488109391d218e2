#pragma once
// Ctrl-C for the commands that run a loop (`ffmpc run`, `ffmpc plant`): while an InterruptGuard
// lives, SIGINT and SIGTERM only set stop_flag(), which the loop polls (RunControl::stop), so that
// the run ends with a flushed log and a summary of what ran; the previous handlers come back when
// the guard ends.
#include <atomic>
#include <csignal>

namespace ffmpc::app {

[[nodiscard]] const std::atomic<bool>& stop_flag();

class InterruptGuard {
 public:
  InterruptGuard();  // clears the flag
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  ~InterruptGuard();

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

}  // namespace ffmpc::app
