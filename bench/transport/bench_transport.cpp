// Round-trip latency state -> command between two processes over loopback, at 2 kHz: Cyclone DDS
// beside the platform's floor, in one run.
//
// This process is the plant; it re-executes itself as the controller (`--transport-peer ...`),
// which answers each state at once (no solve: the figure is the transport's own cost). On each
// 2 kHz tick the plant sends a state and blocks until the answer; the round trip is the time from
// just before the send to the return of the wait.
//
// * BM_RoundTrip2kHz/0, /1: DDS, lockstep and realtime QoS (a PlantNode and a ControllerNode),
//   with the shipped defaults of where each side runs (transport.controller_dispatch and
//   transport.plant_dispatch: in lockstep both answer on Cyclone's receive thread, as
//   BM_RoundTripPlantDispatch/1; in realtime both use their main threads, the plant waiting in
//   PlantNode::wait_for_command) and how long a waiting plant spins before it sleeps
//   (transport.wait_spin_us). `reader_*_us`: the same round trip
//   to the answer's arrival in the plant's reader (stamped by the listener on Cyclone's receive
//   thread), before the plant's main thread has seen it: what a realtime plant, which does not
//   wait, gets.
// * BM_RoundTripVariant/mode/dispatch/spin_us: the same with each choice set explicitly (the
//   plant on its main thread).
// * BM_RoundTripPlantDispatch/0, /1: lockstep with the plant on its main thread (0: publish, then
//   wait_for_command) or stepping on Cyclone's receive thread (1: PlantNode::serve; the 2 kHz
//   loop runs inside the command reader's listener, which sleeps to the next tick there). Run the
//   two alternately (--benchmark_filter=PlantDispatch/0, then /1, ...) to compare them.
// * BM_RoundTripPinned/0, /1: BM_RoundTrip2kHz/0, /1 with transport.cpus = [0] on both sides
//   (both processes on CPU 0; the plant then does not spin). The process's affinity is restored
//   after each pinned row.
// * BM_RoundTripSecurity/mode/secure: BM_RoundTrip2kHz/mode without (0) and with (1) DDS
//   Security on both sides (transport.security with the keys scripts/dds_security_keys makes in
//   a temporary folder: authenticated, access-controlled, data and metadata encrypted, as
//   docs/protocol.md "Security" governs). The two rows of a mode side by side in one run.
// * BM_Floor2kHz/0: raw UDP over 127.0.0.1 between the same two processes, the same payload sizes
//   (the CDR sizes of the two samples), blocking receive on both sides: the platform's floor.
//   BM_Floor2kHz/2: the same with both processes on CPU 0.
// * BM_Floor2kHz/1: the same UDP, but each process receives on a thread of its own and hands the
//   message to its main thread through a mutex and condition variable, as Cyclone does (its
//   receive thread delivers into the reader and wakes the waitset): the floor of DDS's thread
//   structure, four thread wake-ups per round trip instead of two.
// * BM_PlantPoll: one PlantNode::poll() with nothing to take (the bookkeeping the plant does
//   around every wait), in process, no peer.
//
// Counters: median, p99 and max round trip; with the plant on the receive thread also the two
// legs, `out_*` (state written -> command written: the controller's wake-up and answer) and
// `back_*` (command written -> its arrival in the plant's reader), from the command's stamp on
// the same steady clock; `late`: answers that took longer than one period
// (500 us); `lost`: no answer within 5 ms; `skipped_ticks`: ticks passed while a round trip
// overran. Bounded: kSamples states per mode (2 s at 2 kHz) after a bounded warm-up. Uses
// configs/cyclonedds/loopback.xml unless CYCLONEDDS_URI is already set; UDP binds 127.0.0.1 only.
//
//   build/bench/bench_transport
//   build/bench/bench_transport --benchmark_repetitions=3
//   --benchmark_enable_random_interleaving=true

#include <arpa/inet.h>
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <netinet/in.h>
#include <poll.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc/transport/affinity.hpp"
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
// XCDR1 sizes of the samples (4-byte encapsulation header included) for nq = nv = nu = 7, one
// contact point, and a command with a 7 x 14 gain and x0*: the UDP floor sends these.
constexpr std::size_t kStateBytes = 252;
constexpr std::size_t kCommandBytes = 1020;
constexpr double kPeerSeconds = 30.0;

RobotDims dims() {
  return RobotDims{.nq = 7, .nv = 7, .nu = 7, .n_force = 3};
}

TransportSettings settings(Mode mode) {
  TransportSettings s;
  s.domain = kDomain;
  s.mode = mode;
  // A prefix of its own per run: the killed controller of the previous run stays matched (its
  // participant's lease has not expired), and must not answer or block this one.
  static int run = 0;
  s.topic_prefix = "ffmpc_bench_" + std::to_string(::getpid()) + "_" + std::to_string(run++) + "_";
  s.command_timeout = 20ms;
  return s;
}

LogSink quiet() {
  return [](LogLevel level, std::string_view line) {
    if (level >= LogLevel::warning) log_message(level, "[bench] {}", line);
  };
}

// ---- the controller processes -------------------------------------------------------------------

// DDS: answers every state (lockstep) or the newest (realtime) with a feed-forward torque and a
// Riccati gain of the size a 7-joint arm sends.
// With transport.controller_dispatch = receive_thread (ControllerNode::serve) it answers inside
// the state reader's listener and the main thread only does the bookkeeping every 20 ms.
int run_dds_controller(TransportSettings s, double max_seconds) {
  auto node = ControllerNode::create(s, dims(), quiet());
  if (!node) return 1;
  const auto end = Clock::now() + std::chrono::duration<double>(max_seconds);
  std::vector<RobotState> states;
  JointCommand c;
  c.feedback = FeedbackState::q_v;
  c.gain = RowMajorMatrixXd::Constant(7, 14, -1.0);
  if (dispatch_of(s) == Dispatch::receive_thread) {
    auto served = (*node)->serve(
        [](const RobotState& state, JointCommand& command) {
          command.state_seq = state.seq;
          command.tau_ff = -state.q;
          command.x_ref.resize(14);
          command.x_ref << state.q, state.v;
          return true;
        },
        c);
    if (!served) return 1;
    while (Clock::now() < end) {
      std::this_thread::sleep_for(20ms);
      if (!(*node)->service()) return 1;
    }
    return 0;
  }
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

// A UDP socket bound to 127.0.0.1 (port 0: any free one).
int udp_socket(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::uint16_t local_port(int fd) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  return ntohs(a.sin_port);
}

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

// Blocking receive with a timeout (poll, then recv); the byte count (the first 8 bytes in
// `head`), or -1 on timeout or error.
long receive(int fd, std::span<char> buffer, std::chrono::nanoseconds timeout, std::int64_t& head) {
  pollfd p{fd, POLLIN, 0};
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(timeout).count();
  if (::poll(&p, 1, static_cast<int>(ms)) <= 0) return -1;
  const long n = ::recv(fd, buffer.data(), buffer.size(), 0);
  if (n >= static_cast<long>(sizeof head)) std::memcpy(&head, buffer.data(), sizeof head);
  return n;
}

// A message handed from a receive thread to the main thread, as Cyclone's receive thread hands a
// sample to the reader and wakes the waitset.
class Handoff {
 public:
  explicit Handoff(int fd) : fd_(fd), thread_([this] { run(); }) {}
  Handoff(const Handoff&) = delete;
  Handoff& operator=(const Handoff&) = delete;
  ~Handoff() {
    stop_ = true;
    ::shutdown(fd_, SHUT_RDWR);  // unblocks recv
    thread_.join();
  }
  // The newest message's size (and its first 8 bytes in `head`), or -1 after `timeout` without
  // one.
  long wait(std::chrono::nanoseconds timeout, std::int64_t& head) {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [this] { return size_ >= 0; })) return -1;
    head = head_;
    return std::exchange(size_, -1);
  }

 private:
  void run() {
    std::array<char, 2048> buffer{};
    while (!stop_) {
      const long n = ::recv(fd_, buffer.data(), buffer.size(), 0);
      if (n <= 0) {
        if (stop_) return;
        continue;
      }
      {
        const std::lock_guard lock(mutex_);
        size_ = n;
        std::memcpy(&head_, buffer.data(), sizeof head_);
      }
      cv_.notify_one();
    }
  }

  int fd_;
  std::mutex mutex_;
  std::condition_variable cv_;
  long size_ = -1;
  std::int64_t head_ = 0;
  std::atomic<bool> stop_ = false;
  std::thread thread_;
};

// UDP: the plant's port is argv; the peer says hello from its own socket, then answers each state
// with a command-sized datagram that starts with the state's stamp.
int run_udp_controller(std::uint16_t plant_port, bool handoff, double max_seconds) {
  const int fd = udp_socket(0);
  if (fd < 0) return 1;
  const sockaddr_in plant = loopback(plant_port);
  std::array<char, kCommandBytes> command{};
  std::array<char, 2048> buffer{};
  const auto send = [&] {
    return ::sendto(fd, command.data(), command.size(), 0,
                    reinterpret_cast<const sockaddr*>(&plant),
                    sizeof plant) == static_cast<long>(command.size());
  };
  const auto end = Clock::now() + std::chrono::duration<double>(max_seconds);
  std::optional<Handoff> mailbox;
  if (handoff) mailbox.emplace(fd);
  if (!send()) return 1;  // hello
  while (Clock::now() < end) {
    std::int64_t stamp = 0;
    const long n = mailbox ? mailbox->wait(20ms, stamp) : receive(fd, buffer, 20ms, stamp);
    if (n < 0) continue;
    if (n == 1) break;  // the plant says goodbye
    std::memcpy(command.data(), &stamp, sizeof stamp);
    if (!send()) return 1;
  }
  mailbox.reset();
  ::close(fd);
  return 0;
}

// ---- the plant side -----------------------------------------------------------------------------

class Peer {
 public:
  explicit Peer(std::vector<std::string> args) {
    args.insert(args.begin(), {"/proc/self/exe", "--transport-peer"});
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
  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = 0;
};

// Voluntary context switches (the times a thread blocked, so the times it was woken) of each
// thread of a process, summed by thread name, from /proc.
std::map<std::string, long> blocked_counts(pid_t pid) {
  std::map<std::string, long> out;
  std::error_code ec;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& task : std::filesystem::directory_iterator(tasks, ec)) {
    std::string name;
    std::ifstream(task.path() / "comm") >> name;
    std::ifstream status(task.path() / "status");
    for (std::string line; std::getline(status, line);) {
      if (line.starts_with("voluntary_ctxt_switches:")) {
        out[name] += std::stol(line.substr(line.find(':') + 1));
      }
    }
  }
  return out;
}

// Wake-ups per round trip between two snapshots, in total and (with FFMPC_BENCH_WAKEUPS=1 in the
// environment) per thread name on stderr.
double wakeups(const std::map<std::string, long>& before, const std::map<std::string, long>& after,
               double round_trips, const std::string& who) {
  long total = 0;
  for (const auto& [name, n] : after) {
    const auto it = before.find(name);
    const long d = n - (it == before.end() ? 0 : it->second);
    total += d;
    if (std::getenv("FFMPC_BENCH_WAKEUPS") != nullptr && d > 0) {
      std::fprintf(stderr, "  %s thread %-14s %.2f wake-ups per round trip\n", who.c_str(),
                   name.c_str(), static_cast<double>(d) / round_trips);
    }
  }
  return static_cast<double>(total) / round_trips;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

// One round trip: sends a state and waits up to `timeout` for its answer; whether it came.
// `arrival` is set to when the answer was in the plant's reader (stamped on the receive thread)
// where the transport tells it, else left as it is.
using RoundTrip = std::function<bool(std::int64_t stamp_ns, std::chrono::nanoseconds timeout,
                                     std::optional<Clock::time_point>& arrival)>;

// What one run measured.
struct Samples {
  std::vector<double> rtt_us;
  std::vector<double> reader_us;  // to the answer's arrival in the plant's reader
  // The two legs of a lockstep round trip, where the command's stamp (the controller's steady
  // clock just before its write; one clock on one host) is known: state write -> command write
  // (the controller's wake-up and answer) and command write -> arrival in the plant's reader.
  std::vector<double> out_us, back_us;
  long late = 0;     // answered, but after more than one period
  long lost = 0;     // no answer within kLost (a best-effort state can be dropped)
  long skipped = 0;  // ticks skipped because the previous round trip overran
};

void report(benchmark::State& state, const Samples& m,
            const std::map<std::string, long>& plant_before,
            const std::map<std::string, long>& plant_after,
            const std::map<std::string, long>& peer_before,
            const std::map<std::string, long>& peer_after, const std::string& label) {
  if (m.rtt_us.empty()) {
    state.SkipWithError("no answer came back");
    return;
  }
  state.counters["rtt_median_us"] = percentile(m.rtt_us, 0.5);
  state.counters["rtt_p99_us"] = percentile(m.rtt_us, 0.99);
  state.counters["rtt_max_us"] = *std::max_element(m.rtt_us.begin(), m.rtt_us.end());
  if (!m.reader_us.empty()) {
    state.counters["reader_median_us"] = percentile(m.reader_us, 0.5);
    state.counters["reader_p99_us"] = percentile(m.reader_us, 0.99);
  }
  if (!m.out_us.empty()) {
    state.counters["out_median_us"] = percentile(m.out_us, 0.5);
    state.counters["out_p99_us"] = percentile(m.out_us, 0.99);
    state.counters["back_median_us"] = percentile(m.back_us, 0.5);
    state.counters["back_p99_us"] = percentile(m.back_us, 0.99);
  }
  state.counters["samples"] = static_cast<double>(m.rtt_us.size());
  state.counters["late"] = static_cast<double>(m.late);
  state.counters["lost"] = static_cast<double>(m.lost);
  state.counters["skipped_ticks"] = static_cast<double>(m.skipped);
  if (std::getenv("FFMPC_BENCH_WAKEUPS") != nullptr) std::fprintf(stderr, "%s:\n", label.c_str());
  state.counters["wakeups_plant"] = wakeups(plant_before, plant_after, kSamples, "plant");
  state.counters["wakeups_peer"] = wakeups(peer_before, peer_after, kSamples, "controller");
  state.SetLabel(label);
}

// The 2 kHz pattern, the same for every transport: a bounded warm-up, then kSamples ticks.
void measure(benchmark::State& state, const RoundTrip& round_trip, const std::string& label,
             pid_t peer) {
  std::map<std::string, long> plant_before, peer_before, plant_after, peer_after;
  std::vector<double> rtt_us;
  std::vector<double> reader_us;  // to the answer's arrival in the plant's reader
  rtt_us.reserve(kSamples);
  reader_us.reserve(kSamples);
  long late = 0;     // answered, but after more than one period
  long lost = 0;     // no answer within kLost (a best-effort state can be dropped)
  long skipped = 0;  // ticks skipped because the previous round trip overran
  for (auto _ : state) {
    // Warm-up (not recorded): bounded, until 200 answers came back.
    for (int i = 0, ok = 0; i < 2000 && ok < 200; ++i) {
      std::optional<Clock::time_point> ignored;
      if (round_trip(-1 - i, kPeriod, ignored)) ++ok;
      std::this_thread::sleep_for(kPeriod);
    }
    plant_before = blocked_counts(::getpid());
    peer_before = blocked_counts(peer);
    const auto start = Clock::now();
    long tick = 0;
    for (long k = 0; k < kSamples; ++k) {
      // The next 2 kHz tick not yet past: a round trip longer than a period skips ticks.
      const auto now = Clock::now();
      const long due = (now - start) / kPeriod + 1;
      if (due > tick + 1) skipped += due - tick - 1;
      tick = std::max(tick + 1, due);
      std::this_thread::sleep_until(start + tick * kPeriod);
      std::optional<Clock::time_point> arrival;
      const auto t0 = Clock::now();
      const bool got = round_trip((tick * kPeriod).count() * 1000, kLost, arrival);
      const auto t1 = Clock::now();
      if (!got) {
        ++lost;
        continue;
      }
      rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      if (arrival) {
        reader_us.push_back(std::chrono::duration<double, std::micro>(*arrival - t0).count());
      }
      if (t1 - t0 > kPeriod) ++late;
    }
    plant_after = blocked_counts(::getpid());
    peer_after = blocked_counts(peer);
  }
  report(state, {rtt_us, reader_us, {}, {}, late, lost, skipped}, plant_before, plant_after,
         peer_before, peer_after, label);
}

// A plant node (its safe torque zero) and a controller process answering with the same
// dispatch, matched; when that fails, the benchmark is skipped with the reason and `plant` is
// null.
struct PlantAndPeer {
  std::unique_ptr<PlantNode> plant;
  std::optional<Peer> peer;

  PlantAndPeer(benchmark::State& state, const TransportSettings& s) {
    auto made = PlantNode::create(
        s, dims(), [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); },
        quiet());
    if (!made) {
      state.SkipWithError(made.error().to_string().c_str());
      return;
    }
    peer.emplace(
        std::vector<std::string>{"dds", std::string(to_string(s.mode)), s.topic_prefix,
                                 std::string(to_string(s.controller_dispatch)),
                                 s.cpus.empty() ? "-" : fmt::format("{}", fmt::join(s.cpus, ",")),
                                 s.security ? s.security->governance.parent_path().string() : "-"});
    if (!peer->running()) {
      state.SkipWithError("cannot spawn the controller process");
      return;
    }
    auto matched = (*made)->wait_for_controller(20s);
    if (!matched || !*matched) {
      state.SkipWithError("the controller process did not match within 20 s");
      return;
    }
    plant = std::move(*made);
  }
  explicit operator bool() const { return plant != nullptr; }
};

// ", both on CPU 0" for the label of a pinned row, ", DDS Security" for a secure one.
std::string label_suffix(const TransportSettings& s) {
  return (s.cpus.empty() ? std::string() : fmt::format(", both on CPU {}", cpu_list(s.cpus))) +
         (s.security ? ", DDS Security" : "");
}

// The state both DDS rows publish (7 joints, no force).
RobotState sample_state() {
  RobotState x;
  x.q = Eigen::VectorXd::LinSpaced(7, 0.1, 0.7);
  x.v = Eigen::VectorXd::Zero(7);
  x.tau = Eigen::VectorXd::Zero(7);
  x.contact_force = Eigen::VectorXd::Zero(3);
  return x;
}

// DDS with the plant on its main thread: publish, then wait_for_command.
void dds_main_thread_round_trips(benchmark::State& state, const TransportSettings& s) {
  const PlantAndPeer link(state, s);
  if (!link) return;
  PlantNode* plant = link.plant.get();
  const Peer& peer = *link.peer;
  RobotState x = sample_state();
  x.awaits_command = true;
  std::string error;
  const std::string label = fmt::format(
      "dds {}, controller on the {}, plant on its main thread, spin {} us{}", to_string(s.mode),
      dispatch_of(s) == Dispatch::receive_thread ? "receive thread" : "main thread",
      plant->settings().wait_spin.count() / 1000, label_suffix(s));
  measure(
      state,
      [&](std::int64_t stamp_ns, std::chrono::nanoseconds timeout,
          std::optional<Clock::time_point>& arrival) {
        x.stamp_ns = stamp_ns;
        auto seq = plant->publish_state(x);
        if (!seq) {
          error = seq.error().to_string();
          return false;
        }
        const bool got = plant->wait_for_command(*seq, timeout).value_or(false);
        if (got) {
          arrival = Clock::time_point(std::chrono::nanoseconds(plant->command_arrival_ns()));
        }
        return got;
      },
      label, peer.pid());
  if (!error.empty()) state.SkipWithError(error.c_str());
}

// The plant stepping on Cyclone's receive thread (PlantNode::serve, transport.plant_dispatch =
// receive_thread): the same 2 kHz pattern as measure(), run by the stepper inside the command
// reader's listener. The round trip is from just before the state goes out (the end of the
// previous step: the node publishes right after it) to the start of the step that answers it;
// the stepper then sleeps to the next tick on the receive thread, as a plant stepping at 2 kHz
// would, and hands back the next state. A state unanswered within kLost (the node's timeout
// here) is stepped by the main thread's service() and counted lost.
class TickStepper final : public PlantStepper {
 public:
  TickStepper(RobotState x, pid_t peer) : x_(std::move(x)), peer_(peer) {
    m_.rtt_us.reserve(kSamples);
    m_.reader_us.reserve(kSamples);
    m_.out_us.reserve(kSamples);
    m_.back_us.reserve(kSamples);
  }
  Result<bool> step(const PlantStep& step, Eigen::Ref<const Eigen::VectorXd> /*tau*/,
                    RobotState& next) override {
    const auto t1 = Clock::now();
    const bool got = step.command != nullptr && step.command->state_seq == step.state_seq;
    if (warming_) {
      ok_ += got ? 1 : 0;
      if (++warm_ >= 2000 || ok_ >= 200) {
        warming_ = false;
        plant_before = blocked_counts(::getpid());
        peer_before = blocked_counts(peer_);
        start_ = Clock::now();
      } else {
        std::this_thread::sleep_for(kPeriod);
      }
    } else {
      if (!got) {
        ++m_.lost;
      } else {
        m_.rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0_).count());
        const auto arrival = Clock::time_point(std::chrono::nanoseconds(step.arrival_ns));
        m_.reader_us.push_back(std::chrono::duration<double, std::micro>(arrival - t0_).count());
        const auto written = Clock::time_point(std::chrono::nanoseconds(step.command->stamp_ns));
        m_.out_us.push_back(std::chrono::duration<double, std::micro>(written - t0_).count());
        m_.back_us.push_back(std::chrono::duration<double, std::micro>(arrival - written).count());
        if (t1 - t0_ > kPeriod) ++m_.late;
      }
      if (++k_ >= kSamples) {
        plant_after = blocked_counts(::getpid());
        peer_after = blocked_counts(peer_);
        return false;
      }
    }
    if (!warming_) {
      // The next 2 kHz tick not yet past: a round trip longer than a period skips ticks.
      const long due = (Clock::now() - start_) / kPeriod + 1;
      if (due > tick_ + 1 && k_ > 0) m_.skipped += due - tick_ - 1;
      tick_ = std::max(tick_ + 1, due);
      std::this_thread::sleep_until(start_ + tick_ * kPeriod);
    }
    next = x_;
    next.stamp_ns = warming_ ? -1 - warm_ : (tick_ * kPeriod).count() * 1000;
    t0_ = Clock::now();
    return true;
  }
  [[nodiscard]] const Samples& samples() const { return m_; }
  std::map<std::string, long> plant_before, peer_before, plant_after, peer_after;

 private:
  RobotState x_;
  pid_t peer_;
  Samples m_;
  bool warming_ = true;
  long warm_ = 0, ok_ = 0, k_ = 0, tick_ = 0;
  Clock::time_point start_{}, t0_{};
};

// DDS lockstep with the plant stepping on the receive thread (PlantNode::serve).
void dds_served_round_trips(benchmark::State& state, TransportSettings s) {
  s.command_timeout = kLost;
  const PlantAndPeer link(state, s);
  if (!link) return;
  PlantNode* plant = link.plant.get();
  const Peer& peer = *link.peer;
  RobotState x = sample_state();
  std::optional<TickStepper> stepper;
  std::string error;
  for (auto _ : state) {
    stepper.emplace(x, peer.pid());
    RobotState first = x;
    first.stamp_ns = -1;
    Status ok = plant->serve(*stepper, first, 5s);
    const auto end = Clock::now() + 60s;
    while (ok && !plant->serve_ended() && Clock::now() < end) {
      plant->wait_serving(10ms);
      ok = plant->service();
    }
    plant->stop_serving();
    if (!ok) error = ok.error().to_string();
  }
  if (!error.empty()) {
    state.SkipWithError(error.c_str());
    return;
  }
  report(state, stepper->samples(), stepper->plant_before, stepper->plant_after,
         stepper->peer_before, stepper->peer_after,
         fmt::format("dds lockstep, controller on the {}, plant on the receive thread{}",
                     dispatch_of(s) == Dispatch::receive_thread ? "receive thread" : "main thread",
                     label_suffix(s)));
}

// DDS with the given settings, the plant where transport.plant_dispatch says; the controller
// process answers with the same controller dispatch.
void dds_round_trips(benchmark::State& state, const TransportSettings& s) {
  if (s.mode == Mode::lockstep && plant_dispatch_of(s) == Dispatch::receive_thread) {
    dds_served_round_trips(state, s);
  } else {
    dds_main_thread_round_trips(state, s);
  }
}

// Lockstep with the plant on its main thread (0) or on the receive thread (1), the other
// settings as shipped; run the two alternately to compare them.
void BM_RoundTripPlantDispatch(benchmark::State& state) {
  TransportSettings s = settings(Mode::lockstep);
  s.plant_dispatch = state.range(0) == 0 ? Dispatch::main_thread : Dispatch::receive_thread;
  dds_round_trips(state, s);
}

// Restores the process's CPU affinity when a pinned row ends (the node pinned the whole process,
// and the next rows must run as shipped).
class RestoreAffinity {
 public:
  RestoreAffinity() : cpus_(thread_affinity().value_or(std::vector<int>{})) {}
  RestoreAffinity(const RestoreAffinity&) = delete;
  RestoreAffinity& operator=(const RestoreAffinity&) = delete;
  ~RestoreAffinity() { (void)pin_process(cpus_); }

 private:
  std::vector<int> cpus_;
};

// The defaults with transport.cpus = [0] on both sides: plant and controller on one core.
void BM_RoundTripPinned(benchmark::State& state) {
  const RestoreAffinity restore;
  TransportSettings s = settings(state.range(0) == 0 ? Mode::lockstep : Mode::realtime);
  s.cpus = {0};
  dds_round_trips(state, s);
}

// The defaults of TransportSettings (controller_dispatch auto, wait_spin_us as shipped).
void BM_RoundTrip2kHz(benchmark::State& state) {
  dds_round_trips(state, settings(state.range(0) == 0 ? Mode::lockstep : Mode::realtime));
}

// The keys of scripts/dds_security_keys in a temporary folder, made at the first secure row and
// removed at exit; empty (with the script's output in `why`) when they cannot be made.
struct BenchKeys {
  std::filesystem::path dir;
  std::string why;
  BenchKeys() {
    const auto made =
        std::filesystem::temp_directory_path() / ("ffmpc_bench_keys_" + std::to_string(::getpid()));
    const std::string log = made.string() + ".txt";
    const std::string command = "bash " FFMPC_SOURCE_DIR "/scripts/dds_security_keys " +
                                made.string() + " >" + log + " 2>&1";
    if (std::system(command.c_str()) != 0) {
      std::ifstream in(log);
      why = "scripts/dds_security_keys failed: " +
            std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    } else {
      dir = made;
    }
    std::filesystem::remove(log);
  }
  BenchKeys(const BenchKeys&) = delete;
  BenchKeys& operator=(const BenchKeys&) = delete;
  ~BenchKeys() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

const BenchKeys& bench_keys() {
  static const BenchKeys keys;
  return keys;
}

// Mode (0 lockstep, 1 realtime) without (0) or with (1) DDS Security, the rest as shipped.
void BM_RoundTripSecurity(benchmark::State& state) {
  TransportSettings s = settings(state.range(0) == 0 ? Mode::lockstep : Mode::realtime);
  if (state.range(1) == 1) {
    if (bench_keys().dir.empty()) {
      state.SkipWithError(bench_keys().why.c_str());
      return;
    }
    s.security = security_files_in(bench_keys().dir, "plant");
  }
  dds_round_trips(state, s);
}

// Variants: mode (0 lockstep, 1 realtime), controller dispatch (0 main thread, 1 receive
// thread), plant spin in us.
void BM_RoundTripVariant(benchmark::State& state) {
  TransportSettings s = settings(state.range(0) == 0 ? Mode::lockstep : Mode::realtime);
  s.controller_dispatch = state.range(1) == 0 ? Dispatch::main_thread : Dispatch::receive_thread;
  s.wait_spin = std::chrono::microseconds(state.range(2));
  s.plant_dispatch = Dispatch::main_thread;  // the spin is the main thread's
  dds_round_trips(state, s);
}

void BM_Floor2kHz(benchmark::State& state) {
  const bool handoff = state.range(0) == 1;
  // 2: raw UDP with both processes on CPU 0 (the floor of BM_RoundTripPinned).
  const RestoreAffinity restore;
  if (state.range(0) == 2) {
    const std::array<int, 1> cpu0{0};
    if (auto ok = pin_process(cpu0); !ok) {
      state.SkipWithError(ok.error().to_string().c_str());
      return;
    }
  }
  const int fd = udp_socket(0);
  if (fd < 0) {
    state.SkipWithError("cannot bind a UDP socket to 127.0.0.1");
    return;
  }
  std::optional<Peer> peer;
  peer.emplace(
      std::vector<std::string>{"udp", std::to_string(local_port(fd)), handoff ? "1" : "0"});
  std::array<char, 2048> buffer{};
  // The hello tells the peer's address.
  sockaddr_in controller{};
  socklen_t len = sizeof controller;
  pollfd p{fd, POLLIN, 0};
  if (!peer->running() || ::poll(&p, 1, 20000) <= 0 ||
      ::recvfrom(fd, buffer.data(), buffer.size(), 0, reinterpret_cast<sockaddr*>(&controller),
                 &len) <= 0) {
    ::close(fd);
    state.SkipWithError("the UDP controller process did not say hello within 20 s");
    return;
  }
  std::array<char, kStateBytes> message{};
  const auto send = [&](std::size_t n) {
    return ::sendto(fd, message.data(), n, 0, reinterpret_cast<const sockaddr*>(&controller),
                    sizeof controller) == static_cast<long>(n);
  };
  {
    std::optional<Handoff> mailbox;
    if (handoff) mailbox.emplace(fd);
    measure(
        state,
        [&](std::int64_t stamp_ns, std::chrono::nanoseconds timeout,
            std::optional<Clock::time_point>& /*arrival*/) {
          std::memcpy(message.data(), &stamp_ns, sizeof stamp_ns);
          if (!send(message.size())) return false;
          // An answer that comes after its timeout is counted lost and dropped here, later.
          const auto deadline = Clock::now() + timeout;
          for (;;) {
            const auto left = deadline - Clock::now();
            if (left <= 0ns) return false;
            std::int64_t stamp = -1;
            const long n = mailbox ? mailbox->wait(left, stamp) : receive(fd, buffer, left, stamp);
            if (n < 0) return false;
            if (n == static_cast<long>(kCommandBytes) && stamp == stamp_ns) return true;
          }
        },
        handoff               ? "udp, receive thread + condvar handoff"
        : state.range(0) == 2 ? "udp, blocking recv, both on CPU 0"
                              : "udp, blocking recv",
        peer->pid());
    send(1);  // goodbye
  }
  peer.reset();
  ::close(fd);
}

void BM_PlantPoll(benchmark::State& state) {
  auto plant = PlantNode::create(
      settings(Mode::realtime), dims(),
      [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); }, quiet());
  if (!plant) {
    state.SkipWithError(plant.error().to_string().c_str());
    return;
  }
  for (auto _ : state) {
    auto ok = (*plant)->poll();
    benchmark::DoNotOptimize(ok);
  }
}

BENCHMARK(BM_Floor2kHz)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RoundTrip2kHz)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RoundTripPinned)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RoundTripSecurity)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
// The hand-offs one at a time: the old configuration (main thread, no spin), the controller on
// the receive thread, the plant spinning, both; realtime alike.
BENCHMARK(BM_RoundTripVariant)
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 100, 300}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
// The plant's dispatch in lockstep: 0 its main thread (as BM_RoundTrip2kHz/0 before
// transport.plant_dispatch), 1 the receive thread (the default now).
BENCHMARK(BM_RoundTripPlantDispatch)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlantPoll)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ffmpc::transport

int main(int argc, char** argv) {
  // Network discipline: loopback only, unless the caller chose a Cyclone config on purpose.
  setenv("CYCLONEDDS_URI", "file://" FFMPC_SOURCE_DIR "/configs/cyclonedds/loopback.xml", 0);
  using namespace ffmpc::transport;
  if (argc >= 2 && std::string(argv[1]) == "--transport-peer") {
    if (argc == 8 && std::string(argv[2]) == "dds") {
      auto mode = parse_mode(argv[3]);
      auto dispatch = parse_dispatch(argv[5]);
      if (!mode || !dispatch) return 2;
      auto s = settings(*mode);
      s.topic_prefix = argv[4];
      s.controller_dispatch = *dispatch;
      // transport.cpus as "0,1" ("-": none).
      std::istringstream cpus(std::string(argv[6]) == "-" ? "" : argv[6]);
      for (std::string c; std::getline(cpus, c, ',');) s.cpus.push_back(std::stoi(c));
      // The keys folder of the plant's DDS Security ("-": none); this side is the controller.
      if (std::string(argv[7]) != "-") s.security = security_files_in(argv[7], "controller");
      return run_dds_controller(s, kPeerSeconds);
    }
    if (argc == 5 && std::string(argv[2]) == "udp") {
      return run_udp_controller(static_cast<std::uint16_t>(std::stoi(argv[3])),
                                std::string(argv[4]) == "1", kPeerSeconds);
    }
    return 2;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
