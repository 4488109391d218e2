// Round-trip latency state -> command between two processes over loopback DDS, at 2 kHz.
//
// This process is the plant (a PlantNode); it re-executes itself as the controller
// (`--transport-peer ...`, a ControllerNode that answers each state at once, so the figure is
// the transport's own cost, without a solve). On each 2 kHz tick the plant publishes a state and
// waits for the command answering it; the round trip is the time from just before the write to
// the return of wait_for_command. Counters: median, p99 and max round trip; `late`: answers that
// took longer than one period (500 us); `lost`: no answer within 5 ms; `skipped_ticks`: ticks
// passed while a round trip overran.
//
// Bounded: kSamples states per mode (2 s at 2 kHz) after a bounded warm-up. Uses
// configs/cyclonedds/loopback.xml unless CYCLONEDDS_URI is already set.
//
//   build/bench/bench_transport

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc/transport/controller_node.hpp"
#include "ffmpc/transport/plant_node.hpp"

extern char** environ;

namespace ffmpc::transport {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr long kSamples = 4000;
constexpr auto kPeriod = 500us;  // 2 kHz
constexpr auto kLost = 5ms;      // a command not back by then is counted lost
constexpr std::uint32_t kDomain = 60;

RobotDims dims() {
  return RobotDims{.nq = 7, .nv = 7, .nu = 7, .n_force = 3};
}

TransportSettings settings(Mode mode) {
  TransportSettings s;
  s.domain = kDomain;
  s.mode = mode;
  s.topic_prefix = "ffmpc_bench_" + std::to_string(::getpid()) + "_";
  s.command_timeout = 20ms;
  return s;
}

LogSink quiet() {
  return [](LogLevel level, std::string_view line) {
    if (level >= LogLevel::warning) log_message(level, "[bench] {}", line);
  };
}

// The controller side: answers every state (lockstep) or the newest (realtime) with a
// feed-forward torque and a Riccati gain of the size a 7-joint arm sends.
int run_controller(TransportSettings s, double max_seconds) {
  auto node = ControllerNode::create(s, dims(), quiet());
  if (!node) return 1;
  const auto end = Clock::now() + std::chrono::duration<double>(max_seconds);
  std::vector<RobotState> states;
  JointCommand c;
  c.feedback = FeedbackState::q_v;
  c.gain = RowMajorMatrixXd::Constant(7, 14, -1.0);
  while (Clock::now() < end) {
    if (!(*node)->wait_for_state(20ms)) return 1;
    if (!(*node)->take_states(states)) return 1;
    if (states.empty()) continue;
    const RobotState& newest = states.back();
    c.state_seq = newest.seq;
    c.tau_ff = -newest.q;
    c.x_ref.resize(14);
    c.x_ref << newest.q, newest.v;
    if (!(*node)->publish_command(c)) return 1;
  }
  return 0;
}

class Peer {
 public:
  explicit Peer(const TransportSettings& s) {
    std::vector<std::string> args{"/proc/self/exe", "--transport-peer",
                                  std::string(to_string(s.mode)), s.topic_prefix};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = 0;
    posix_spawn_file_actions_destroy(&actions);
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;
  ~Peer() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  [[nodiscard]] bool running() const { return pid_ > 0; }

 private:
  pid_t pid_ = 0;
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

void BM_RoundTrip2kHz(benchmark::State& state) {
  const Mode mode = state.range(0) == 0 ? Mode::lockstep : Mode::realtime;
  const TransportSettings s = settings(mode);
  auto plant = PlantNode::create(
      s, dims(), [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); },
      quiet());
  if (!plant) {
    state.SkipWithError(plant.error().to_string().c_str());
    return;
  }
  Peer peer(s);
  if (!peer.running()) {
    state.SkipWithError("cannot spawn the controller process");
    return;
  }
  auto matched = (*plant)->wait_for_controller(20s);
  if (!matched || !*matched) {
    state.SkipWithError("the controller process did not match within 20 s");
    return;
  }
  RobotState x;
  x.q = Eigen::VectorXd::LinSpaced(7, 0.1, 0.7);
  x.v = Eigen::VectorXd::Zero(7);
  x.tau = Eigen::VectorXd::Zero(7);
  x.contact_force = Eigen::VectorXd::Zero(3);
  std::vector<double> rtt_us;
  rtt_us.reserve(kSamples);
  long late = 0;     // answered, but after more than one period
  long lost = 0;     // no answer within kLost (a best-effort state can be dropped)
  long skipped = 0;  // ticks skipped because the previous round trip overran
  for (auto _ : state) {
    // Warm-up (not recorded): bounded, until 200 commands came back.
    for (int i = 0, ok = 0; i < 2000 && ok < 200; ++i) {
      x.awaits_command = true;
      auto seq = (*plant)->publish_state(x);
      if (seq && (*plant)->wait_for_command(*seq, kPeriod).value_or(false)) ++ok;
      std::this_thread::sleep_for(kPeriod);
    }
    const auto start = Clock::now();
    long tick = 0;
    for (long k = 0; k < kSamples; ++k) {
      // The next 2 kHz tick not yet past: a round trip longer than a period skips ticks.
      const auto now = Clock::now();
      const long due = (now - start) / kPeriod + 1;
      if (due > tick + 1) skipped += due - tick - 1;
      tick = std::max(tick + 1, due);
      std::this_thread::sleep_until(start + tick * kPeriod);
      x.stamp_ns = (tick * kPeriod).count() * 1000;
      x.awaits_command = true;
      const auto t0 = Clock::now();
      auto seq = (*plant)->publish_state(x);
      if (!seq) {
        state.SkipWithError(seq.error().to_string().c_str());
        return;
      }
      auto got = (*plant)->wait_for_command(*seq, kLost);
      const auto t1 = Clock::now();
      if (!got || !*got) {
        ++lost;
        continue;
      }
      const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
      rtt_us.push_back(us);
      if (t1 - t0 > kPeriod) ++late;
    }
  }
  if (rtt_us.empty()) {
    state.SkipWithError("no command came back");
    return;
  }
  state.counters["rtt_median_us"] = percentile(rtt_us, 0.5);
  state.counters["rtt_p99_us"] = percentile(rtt_us, 0.99);
  state.counters["rtt_max_us"] = *std::max_element(rtt_us.begin(), rtt_us.end());
  state.counters["samples"] = static_cast<double>(rtt_us.size());
  state.counters["late"] = static_cast<double>(late);
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["skipped_ticks"] = static_cast<double>(skipped);
  state.SetLabel(std::string(to_string(mode)));
}

BENCHMARK(BM_RoundTrip2kHz)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ffmpc::transport

int main(int argc, char** argv) {
  // Network discipline: loopback only, unless the caller chose a Cyclone config on purpose.
  setenv("CYCLONEDDS_URI", "file://" FFMPC_SOURCE_DIR "/configs/cyclonedds/loopback.xml", 0);
  if (argc == 4 && std::string(argv[1]) == "--transport-peer") {
    auto mode = ffmpc::transport::parse_mode(argv[2]);
    if (!mode) return 2;
    auto s = ffmpc::transport::settings(*mode);
    s.topic_prefix = argv[3];
    return ffmpc::transport::run_controller(s, 30.0);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
