#include "ffmpc/transport/deadline.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ffmpc::transport {
namespace {

// A ring of 4096 publish times covers 2 s at 2 kHz: a command answering an older state is late
// by any measure.
constexpr std::size_t kRing = 4096;

double quantile_ms(std::vector<std::int64_t> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  const auto index = std::min(k, v.size() - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(index), v.end());
  return static_cast<double>(v[index]) / 1e6;
}

}  // namespace

DeadlineMonitor::DeadlineMonitor(int period_cycles, std::int64_t cycle_ns, std::size_t reserve)
    : period_cycles_(std::max(1, period_cycles)),
      period_ns_(static_cast<std::int64_t>(std::max(1, period_cycles)) * cycle_ns),
      published_ns_(kRing, 0),
      published_seq_(kRing, ~std::uint64_t{0}) {
  latencies_ns_.reserve(reserve);
  counts_.period_ms = static_cast<double>(period_ns_) / 1e6;
}

void DeadlineMonitor::state_published(std::uint64_t seq, std::int64_t now_ns) {
  published_ns_[seq % kRing] = now_ns;
  published_seq_[seq % kRing] = seq;
}

std::int64_t DeadlineMonitor::command_arrived(std::uint64_t state_seq, std::int64_t now_ns) {
  ++counts_.commands;
  since_command_ = 0;
  std::int64_t latency = -1;
  if (published_seq_[state_seq % kRing] == state_seq) {
    latency = now_ns - published_ns_[state_seq % kRing];
    latencies_ns_.push_back(latency);
  }
  last_late_ = latency < 0 || latency > period_ns_;
  if (last_late_) ++counts_.late_commands;
  return latency;
}

bool DeadlineMonitor::cycle_done() {
  ++counts_.cycles;
  if (since_command_ < 0) return false;  // before the first command: the offline solve
  ++since_command_;
  // A command may take one period; each further full period without one is a miss.
  if (since_command_ > period_cycles_ && since_command_ % period_cycles_ == 0) {
    ++counts_.missed_periods;
    return true;
  }
  return false;
}

DeadlineCounts DeadlineMonitor::counts() const {
  DeadlineCounts c = counts_;
  c.latency_median_ms = quantile_ms(latencies_ns_, 0.5);
  c.latency_p99_ms = quantile_ms(latencies_ns_, 0.99);
  if (!latencies_ns_.empty()) {
    c.latency_max_ms = static_cast<double>(*std::ranges::max_element(latencies_ns_)) / 1e6;
  }
  return c;
}

}  // namespace ffmpc::transport
