#pragma once
// Deadline bookkeeping of a plant loop that runs on its own clock (realtime mode), a pure state
// machine on an explicit clock (nanoseconds of a monotonic clock) so that tests drive it without
// sleeping. The controller plans once per control period of `period_cycles` plant cycles
// (2 kHz / 500 Hz = 4 cycles, 2 ms); three kinds of miss are counted:
//   late command    a new command answers a state published more than one control period
//                   before it arrived (its round trip, solve included, exceeded the period);
//   missed period   a whole control period passed without a new command, beyond the one period
//                   a command may take (commands every period: none missed; a gap of two
//                   periods: one missed);
//   overrun         the plant's own cycle ended after the start of its next cycle (the plant,
//                   not the link, missed its period).
// Round-trip latencies (state published -> command answering it arrived) are kept for their
// median, p99 and maximum. Allocation happens only in the constructor (a fixed ring of publish
// times and a reserved latency list), except when more commands arrive than were reserved.
#include <cstdint>
#include <vector>

namespace ffmpc::transport {

struct DeadlineCounts {
  std::uint64_t cycles = 0;          // plant cycles seen (cycle_done calls)
  std::uint64_t commands = 0;        // new commands seen
  std::uint64_t late_commands = 0;   // round trip > one control period
  std::uint64_t missed_periods = 0;  // control periods without a new command (see above)
  std::uint64_t overruns = 0;        // plant cycles that ended after the next one's start
  double period_ms = 0.0;            // the control period
  double latency_median_ms = 0.0;    // round trip state -> command, over the commands seen
  double latency_p99_ms = 0.0;
  double latency_max_ms = 0.0;
};

class DeadlineMonitor {
 public:
  // period_cycles >= 1 plant cycles of cycle_ns each per control period; reserve: expected
  // number of commands (the latency list's capacity).
  DeadlineMonitor(int period_cycles, std::int64_t cycle_ns, std::size_t reserve = 0);

  // The plant published state `seq` at now_ns (seq counts up by one from 0).
  void state_published(std::uint64_t seq, std::int64_t now_ns);
  // A new command answering state `state_seq` arrived at now_ns. Returns its round trip in ns
  // (-1 when the state is older than the remembered window, which counts as late).
  std::int64_t command_arrived(std::uint64_t state_seq, std::int64_t now_ns);
  // Whether the command of the last command_arrived call was late.
  [[nodiscard]] bool last_was_late() const { return last_late_; }
  // One plant cycle ended; returns true when this cycle completed a missed period.
  bool cycle_done();
  // The plant's cycle ended after its next cycle's start.
  void overrun() { ++counts_.overruns; }

  [[nodiscard]] DeadlineCounts counts() const;
  [[nodiscard]] std::int64_t period_ns() const { return period_ns_; }

 private:
  int period_cycles_;
  std::int64_t period_ns_;
  std::vector<std::int64_t> published_ns_;  // ring: publish time of seq % size
  std::vector<std::uint64_t> published_seq_;
  std::vector<std::int64_t> latencies_ns_;
  std::int64_t since_command_ = -1;  // cycles since the newest new command; -1: none yet
  bool last_late_ = false;
  DeadlineCounts counts_;
};

}  // namespace ffmpc::transport
