// The transport with real processes: this test is one side, transport_peer (spawned with
// posix_spawn) the other. Round trips in both modes, rejection of malformed states, the plant's
// watchdog when the controller is killed, liveliness noticing a dead peer on either side, and a
// restarted controller followed once its predecessor's writer is lost.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/controller_node.hpp"
#include "ffmpc/transport/plant_node.hpp"
#include "ffmpc_test/child_process.hpp"
#include "peer_protocol.hpp"

namespace ffmpc::transport {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;

// Each test has its own domain and topic names, so parallel ctest runs never meet.
TransportSettings isolated(std::uint32_t domain, Mode mode) {
  TransportSettings s;
  s.domain = domain;
  s.mode = mode;
  s.topic_prefix = "ffmpc_proc_" + std::to_string(::getpid()) + "_";
  return s;
}

std::vector<std::string> peer_args(std::string role, const TransportSettings& s,
                                   std::vector<std::string> extra = {}) {
  std::vector<std::string> a{FFMPC_TRANSPORT_PEER,
                             std::move(role),
                             "--domain",
                             std::to_string(s.domain),
                             "--prefix",
                             s.topic_prefix,
                             "--mode",
                             std::string(to_string(s.mode)),
                             "--lease-ms",
                             std::to_string(s.liveliness_lease.count() / 1'000'000),
                             "--max-seconds",
                             "60"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Log lines of a node of this process.
struct CapturedLog {
  std::vector<std::string> lines;
  LogSink sink() {
    return [this](LogLevel, std::string_view line) {
      lines.emplace_back(line);
      fmt::print(stderr, "[test node] {}\n", line);
    };
  }
  [[nodiscard]] bool contains(std::string_view text) const {
    for (const auto& l : lines) {
      if (l.find(text) != std::string::npos) return true;
    }
    return false;
  }
};

void zero_damping(const RobotState& s, Eigen::Ref<Eigen::VectorXd> tau) {
  tau = -2.0 * s.v;
}

// Runs `step` until `done` holds or `limit` passes.
template <class Done, class Step>
bool eventually(Done done, Step step, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    step();
    if (done()) return true;
  }
  return false;
}

TEST(TransportProcesses, LockstepRoundTripAnswersEveryState) {
  const TransportSettings s = isolated(21, Mode::lockstep);
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant) << plant.error().to_string();
  const std::string out = test::temp_log_path("lockstep_controller");
  auto controller = ChildProcess::spawn(peer_args("controller", s), out);
  ASSERT_TRUE(controller);

  auto matched = (*plant)->wait_for_controller(20s);
  ASSERT_TRUE(matched && *matched) << test::read_file(out);
  const RobotDims d = test_dims();
  Eigen::VectorXd tau(d.nu);
  constexpr long kStates = 300;
  for (long k = 0; k < kStates; ++k) {
    RobotState state = test_state(d, k);
    state.awaits_command = true;
    auto seq = (*plant)->publish_state(state);
    ASSERT_TRUE(seq);
    ASSERT_EQ(*seq, static_cast<std::uint64_t>(k));
    auto got = (*plant)->wait_for_command(*seq, 2s);
    ASSERT_TRUE(got) << got.error().to_string();
    ASSERT_TRUE(*got) << "no command for state " << k << "; controller log:\n"
                      << test::read_file(out);
    const JointCommand& c = *(*plant)->command();
    ASSERT_EQ(c.state_seq, *seq);
    ASSERT_EQ(c.seq, static_cast<std::uint64_t>(k));
    ASSERT_EQ(c.tau_ff, -state.q);
    // Evaluated at the state it linearises about, the feedback term vanishes.
    (*plant)->torque(state, tau);
    ASSERT_EQ(tau, -state.q);
  }
  EXPECT_FALSE((*plant)->safe_mode());
  EXPECT_EQ((*plant)->counters().commands_accepted, static_cast<std::uint64_t>(kStates));
  EXPECT_EQ((*plant)->counters().commands_rejected, 0u);
  EXPECT_EQ(controller->stop(SIGTERM), 0);
  EXPECT_NE(test::read_file(out).find("controller: accepted 300 rejected 0 published 300"),
            std::string::npos)
      << test::read_file(out);
}

// The 2 kHz plant / 500 Hz controller pattern: only every 4th state waits for a command, and
// keep-all delivers every state to the controller (it averages the states since its last plan).
TEST(TransportProcesses, LockstepDeliversEveryStateBetweenPlans) {
  const TransportSettings s = isolated(26, Mode::lockstep);
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant);
  const std::string out = test::temp_log_path("lockstep_every_state");
  auto controller = ChildProcess::spawn(peer_args("controller", s), out);
  ASSERT_TRUE(controller);
  auto matched = (*plant)->wait_for_controller(20s);
  ASSERT_TRUE(matched && *matched) << test::read_file(out);
  // States 0..400: the last one waits too, so that every state has been taken when the
  // controller is stopped.
  for (long k = 0; k <= 400; ++k) {
    RobotState state = test_state(test_dims(), k);
    state.awaits_command = k % 4 == 0;
    auto seq = (*plant)->publish_state(state);
    ASSERT_TRUE(seq);
    if (!state.awaits_command) continue;
    auto got = (*plant)->wait_for_command(*seq, 2s);
    ASSERT_TRUE(got && *got) << "no command for state " << k;
    ASSERT_EQ((*plant)->command()->state_seq, *seq);
  }
  EXPECT_EQ((*plant)->counters().commands_accepted, 101u);
  EXPECT_EQ(controller->stop(SIGTERM), 0);
  EXPECT_NE(test::read_file(out).find("controller: accepted 401 rejected 0 published 101"),
            std::string::npos)
      << test::read_file(out);
}

TEST(TransportProcesses, RealtimeCommandsAnswerRecentStates) {
  const TransportSettings s = isolated(22, Mode::realtime);
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant);
  const std::string out = test::temp_log_path("realtime_controller");
  auto controller = ChildProcess::spawn(peer_args("controller", s), out);
  ASSERT_TRUE(controller);

  const RobotDims d = test_dims();
  std::map<std::uint64_t, Eigen::VectorXd> sent_q;
  std::uint64_t last_checked = std::numeric_limits<std::uint64_t>::max();
  long checked = 0;
  Eigen::VectorXd tau(d.nu);
  // 1 kHz for at most 20 s (discovery included), until 500 commands have been checked.
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < 20'000 && checked < 500; ++k) {
    RobotState state = test_state(d, k);
    auto seq = (*plant)->publish_state(state);
    ASSERT_TRUE(seq);
    sent_q[*seq] = state.q;
    ASSERT_TRUE((*plant)->poll());
    if (const auto& c = (*plant)->command(); c && c->seq != last_checked) {
      ASSERT_TRUE(sent_q.contains(c->state_seq));
      ASSERT_EQ(c->tau_ff, -sent_q[c->state_seq]);
      last_checked = c->seq;
      ++checked;
    }
    (*plant)->torque(state, tau);
    std::this_thread::sleep_until(start + (k + 1) * 1ms);
  }
  EXPECT_EQ(checked, 500);
  EXPECT_EQ((*plant)->counters().commands_rejected, 0u);
  EXPECT_EQ(controller->stop(SIGTERM), 0);
}

TEST(TransportProcesses, MalformedStatesAreRejectedWithALogLineAndNoCommand) {
  const TransportSettings s = isolated(23, Mode::lockstep);
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  // A raw writer: the plant node would stamp version and seq itself.
  auto writer = Writer<RobotState>::create(*p, state_topic_name(s), state_qos(s));
  auto reader = Reader<JointCommand>::create(*p, command_topic_name(s), command_qos(s));
  ASSERT_TRUE(writer && reader);
  const std::string out = test::temp_log_path("rejecting_controller");
  auto controller = ChildProcess::spawn(peer_args("controller", s), out);
  ASSERT_TRUE(controller);
  ASSERT_TRUE(eventually(
      [&] {
        return reader->matched_writers().value_or(0) == 1 &&
               writer->matched_readers().value_or(0) == 1;
      },
      [] { std::this_thread::sleep_for(1ms); }, 20s));

  const RobotDims d = test_dims();
  auto state = [&](std::uint64_t seq) {
    RobotState st = test_state(d, static_cast<long>(seq));
    st.seq = seq;
    st.awaits_command = true;
    return st;
  };
  std::vector<JointCommand> got, all;
  auto take_all = [&] {
    ASSERT_TRUE(reader->take(got));
    all.insert(all.end(), got.begin(), got.end());
  };
  // Matched as this process sees it is not matched as the peer sees it (discovery is not
  // symmetric, and with volatile durability a sample written before the other side has matched
  // is lost). So valid states go out, one per 50 ms, until one is answered: from then on both
  // directions are matched on both sides.
  std::uint64_t seq = 0;
  for (; seq < 200 && all.empty(); ++seq) {
    ASSERT_TRUE(writer->write(state(seq)));
    const auto until = std::chrono::steady_clock::now() + 50ms;
    while (all.empty() && std::chrono::steady_clock::now() < until) {
      take_all();
      std::this_thread::sleep_for(1ms);
    }
  }
  ASSERT_FALSE(all.empty()) << "no answer to 200 states in 10 s";
  // Answers to probes still in flight.
  const std::uint64_t base = seq;
  ASSERT_TRUE(eventually([&] { return !all.empty() && all.back().state_seq == base - 1; },
                         [&] {
                           take_all();
                           std::this_thread::sleep_for(1ms);
                         },
                         10s));
  all.clear();

  std::vector<RobotState> sent;
  sent.push_back(state(base));
  sent.push_back(state(base + 1));
  sent.back().version = kProtocolVersion + 1;
  sent.push_back(state(base + 2));
  sent.back().q.resize(6);
  sent.push_back(state(base + 3));
  sent.back().v[4] = std::numeric_limits<double>::quiet_NaN();
  sent.push_back(state(base + 5));
  sent.push_back(state(base + 4));  // backwards
  sent.push_back(state(base + 6));
  for (const RobotState& st : sent) ASSERT_TRUE(writer->write(st));

  // Reliable, keep-all, one writer each way: commands come in the order of the states they
  // answer, so receiving exactly base, base + 5, base + 6 proves that none answered a rejected
  // state.
  ASSERT_TRUE(eventually([&] { return all.size() >= 3; },
                         [&] {
                           take_all();
                           std::this_thread::sleep_for(1ms);
                         },
                         10s));
  std::this_thread::sleep_for(20ms);
  take_all();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].state_seq, base);
  EXPECT_EQ(all[1].state_seq, base + 5);
  EXPECT_EQ(all[2].state_seq, base + 6);
  EXPECT_EQ(controller->stop(SIGTERM), 0);
  const std::string text = test::read_file(out);
  auto expect_line = [&](const std::string& line) {
    EXPECT_NE(text.find(line), std::string::npos) << line << "\n" << text;
  };
  auto seq_text = [&](std::uint64_t k) { return "state seq " + std::to_string(base + k); };
  expect_line(seq_text(1) + " rejected: protocol version " + std::to_string(kProtocolVersion + 1) +
              ", expected " + std::to_string(kProtocolVersion));
  expect_line(seq_text(2) + " rejected: q has 6 entries, the model has nq = 7");
  expect_line(seq_text(3) + " rejected: v has a non-finite value");
  expect_line(seq_text(4) + " rejected: seq does not increase (last accepted " +
              std::to_string(base + 5) + ")");
  // Every accepted state was answered (probes the peer never received count in neither).
  const auto summary = text.find("controller: accepted ");
  ASSERT_NE(summary, std::string::npos) << text;
  unsigned accepted = 0, rejected = 0, published = 0;
  ASSERT_EQ(std::sscanf(text.c_str() + summary, "controller: accepted %u rejected %u published %u",
                        &accepted, &rejected, &published),
            3)
      << text;
  EXPECT_EQ(rejected, 4u);
  EXPECT_EQ(accepted, published);
  EXPECT_GE(accepted, 4u);
}

// The plant's loop at 1 kHz: publish, poll, torque.
struct PlantLoop {
  explicit PlantLoop(PlantNode& n) : node(n) {}
  PlantNode& node;
  RobotDims dims = test_dims();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(test_dims().nu);
  long k = 0;
  // Longest time between two polls: the watchdog can only fire at a poll.
  std::chrono::steady_clock::duration max_gap{0};
  std::optional<std::chrono::steady_clock::time_point> last_poll;
  void step() {
    const auto now = std::chrono::steady_clock::now();
    if (last_poll) max_gap = std::max(max_gap, now - *last_poll);
    last_poll = now;
    RobotState state = test_state(dims, k++);
    ASSERT_TRUE(node.publish_state(state));
    ASSERT_TRUE(node.poll());
    node.torque(state, tau);
    std::this_thread::sleep_for(1ms);
  }
};

TEST(TransportProcesses, KilledControllerPutsThePlantInSafeModeAndResumes) {
  TransportSettings s = isolated(24, Mode::realtime);
  s.command_timeout = 50ms;
  s.liveliness_lease = 300ms;
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant);
  PlantLoop loop(**plant);
  std::uint64_t entries_before_kill = 0;
  const std::string out = test::temp_log_path("killed_controller");
  {
    auto controller = ChildProcess::spawn(peer_args("controller", s), out);
    ASSERT_TRUE(controller);
    ASSERT_TRUE(eventually([&] { return !(*plant)->safe_mode(); }, [&] { loop.step(); }, 20s));
    ASSERT_TRUE(eventually([&] { return (*plant)->controller() == PeerState::alive; },
                           [&] { loop.step(); }));
    // Commands flow (a loaded machine may stall the controller past a timeout now and then, so
    // kill it right after a step that was not in safe mode).
    for (int i = 0; i < 100; ++i) loop.step();
    ASSERT_TRUE(eventually([&] { return !(*plant)->safe_mode(); }, [&] { loop.step(); }));
    entries_before_kill = (*plant)->counters().safe_mode_entries;
    EXPECT_EQ(controller->stop(SIGKILL), -SIGKILL);
  }
  loop.max_gap = {};
  ASSERT_TRUE(eventually([&] { return (*plant)->safe_mode(); }, [&] { loop.step(); }, 5s));
  EXPECT_EQ((*plant)->counters().safe_mode_entries, entries_before_kill + 1);
  EXPECT_TRUE(log.contains("watchdog: no fresh command for")) << "no watchdog log line";
  // Within one timeout: the watchdog fires at the first poll past the timeout, so the silence it
  // saw exceeds the timeout by at most the longest gap between two polls (the exact rule is
  // tested on a fake clock in test_transport).
  const std::int64_t silence = *(*plant)->watchdog().last_silence_ns();
  const auto gap = std::chrono::duration_cast<std::chrono::nanoseconds>(loop.max_gap).count();
  EXPECT_GT(silence, s.command_timeout.count());
  EXPECT_LE(silence, s.command_timeout.count() + gap)
      << silence / 1e6 << " ms, longest poll gap " << gap / 1e6 << " ms";
  std::cerr << "safe mode after " << silence / 1e6 << " ms without a command (timeout "
            << s.command_timeout.count() / 1e6 << " ms, longest poll gap " << gap / 1e6 << " ms)\n";
  // Safe mode applies the safe torque.
  RobotState state = test_state(test_dims(), 3);
  Eigen::VectorXd tau(test_dims().nu);
  (*plant)->torque(state, tau);
  EXPECT_EQ(tau, -2.0 * state.v);

  // Liveliness notices the dead process once its lease expires.
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return (*plant)->controller() == PeerState::lost; },
                         [&] { loop.step(); }, 10s));
  std::cerr << "controller lost after "
            << std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - killed)
                   .count()
            << " ms (lease 300 ms)\n";
  EXPECT_TRUE(log.contains("controller lost: its command writer's liveliness lease (300 ms)"));

  // A new controller: commands resume and the plant leaves safe mode.
  auto again = ChildProcess::spawn(peer_args("controller", s), out);
  ASSERT_TRUE(again);
  ASSERT_TRUE(eventually([&] { return !(*plant)->safe_mode(); }, [&] { loop.step(); }, 20s));
  EXPECT_TRUE(log.contains("watchdog: commands resumed"));
  ASSERT_TRUE(
      eventually([&] { return (*plant)->controller() == PeerState::alive; }, [&] { loop.step(); }));
  EXPECT_EQ(again->stop(SIGTERM), 0);
}

// --- A lockstep plant stepping on Cyclone's receive thread (PlantNode::serve)
// ----------------------

// Records each step: the thread, the state, the command's fields, the torque and, for a step
// without an answer, how long after that state went out it ran. Ends after `count` states, or
// (as ffmpc plant in lockstep) once the controller is lost.
struct ServedSteps final : PlantStepper {
  ServedSteps(PlantNode& n, long c) : node(n), count(c) {}
  PlantNode& node;
  long count;
  std::atomic<long> steps{0};
  std::vector<std::thread::id> threads;
  std::vector<std::uint64_t> stepped;
  std::vector<const char*> problems;  // of the answered commands
  std::vector<bool> answered, safe;
  std::vector<Eigen::VectorXd> taus;
  std::vector<RobotState> states;
  std::vector<std::int64_t> late_ns;  // unanswered steps: step time - state's publish time
  std::int64_t published_ns = 0;
  bool stop_when_lost = false;

  static std::int64_t now() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  Result<bool> step(const PlantStep& step, Eigen::Ref<const Eigen::VectorXd> tau,
                    RobotState& next) override {
    threads.push_back(std::this_thread::get_id());
    stepped.push_back(step.state_seq);
    answered.push_back(step.command != nullptr);
    safe.push_back(step.safe_mode);
    taus.emplace_back(tau);
    states.push_back(next);  // still the state stepped
    if (step.command == nullptr) {
      late_ns.push_back(now() - published_ns);
    } else {
      const JointCommand& c = *step.command;
      if (c.version != kProtocolVersion) problems.push_back("version");
      if (c.tau_ff.size() != 7) problems.push_back("tau_ff size");
      if (!c.gain.allFinite()) problems.push_back("non-finite gain");
      if (c.state_seq != step.state_seq) problems.push_back("state_seq");
    }
    const long k = ++steps;
    if (k >= count || (stop_when_lost && node.controller() == PeerState::lost)) return false;
    next = test_state(test_dims(), k);
    return true;
  }
  Status published(std::uint64_t) override {
    published_ns = now();
    return {};
  }
};

// Serves until the stepper ends it or `limit` passes; whether it ended by itself.
bool serve_to_end(PlantNode& plant, ServedSteps& steps, std::chrono::seconds limit,
                  const std::function<void()>& each = {}) {
  EXPECT_TRUE(plant.serve(steps, test_state(test_dims(), 0), 20s));
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!plant.serve_ended() && std::chrono::steady_clock::now() < end) {
    plant.wait_serving(10ms);
    EXPECT_TRUE(plant.service());
    if (each) each();
  }
  const bool ended = plant.serve_ended();
  plant.stop_serving();
  return ended;
}

// Each answer from the controller process is stepped on Cyclone's receive thread (not this one),
// in order, with the command's torque; the main-thread calls are refused meanwhile.
TEST(TransportProcesses, ServingPlantStepsEachAnswerOnTheReceiveThread) {
  const TransportSettings s = isolated(27, Mode::lockstep);
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant) << plant.error().to_string();
  const std::string out = test::temp_log_path("serving_plant_controller");
  auto controller = ChildProcess::spawn(peer_args("controller", s), out);
  ASSERT_TRUE(controller);
  ASSERT_TRUE((*plant)->wait_for_controller(20s).value_or(false)) << test::read_file(out);
  constexpr long kStates = 300;
  ServedSteps steps(**plant, kStates);
  bool checked_refusals = false;
  ASSERT_TRUE(serve_to_end(**plant, steps, 60s, [&] {
    if (checked_refusals) return;
    checked_refusals = true;
    RobotState st = test_state(test_dims(), 0);
    EXPECT_FALSE((*plant)->publish_state(st));
    EXPECT_FALSE((*plant)->poll());
    EXPECT_FALSE((*plant)->wait_for_command(0, 1ms));
  })) << test::read_file(out);
  ASSERT_EQ(steps.stepped.size(), static_cast<std::size_t>(kStates));
  const auto main = std::this_thread::get_id();
  for (std::size_t k = 0; k < steps.stepped.size(); ++k) {
    EXPECT_EQ(steps.stepped[k], k);
    EXPECT_TRUE(steps.answered[k]) << "state " << k;
    EXPECT_NE(steps.threads[k], main) << "state " << k << " was stepped on the main thread";
    EXPECT_EQ(steps.taus[k], -steps.states[k].q) << "state " << k;
  }
  EXPECT_TRUE(steps.problems.empty());
  EXPECT_EQ((*plant)->counters().commands_accepted, static_cast<std::uint64_t>(kStates));
  EXPECT_EQ(controller->stop(SIGTERM), 0);
  EXPECT_NE(test::read_file(out).find("controller: accepted 300 rejected 0 published 300"),
            std::string::npos)
      << test::read_file(out);
}

// Malformed commands to a serving plant (another version, a tau of the wrong length, a
// non-finite gain, an answer to a state not yet published: four before each good answer) are
// rejected in the listener with a log line and step nothing; only the good answers step.
TEST(TransportProcesses, ServingPlantRejectsMalformedCommandsAndStepsOnlyValidOnes) {
  const TransportSettings s = isolated(28, Mode::lockstep);
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant) << plant.error().to_string();
  const std::string out = test::temp_log_path("malformed_commands_controller");
  auto controller = ChildProcess::spawn(
      peer_args("controller", s, {"--dispatch", "main_thread", "--malformed", "1"}), out);
  ASSERT_TRUE(controller);
  ASSERT_TRUE((*plant)->wait_for_controller(20s).value_or(false)) << test::read_file(out);
  constexpr long kStates = 50;
  ServedSteps steps(**plant, kStates);
  ASSERT_TRUE(serve_to_end(**plant, steps, 60s)) << test::read_file(out);
  ASSERT_EQ(steps.stepped.size(), static_cast<std::size_t>(kStates));
  for (std::size_t k = 0; k < steps.stepped.size(); ++k) {
    EXPECT_TRUE(steps.answered[k]) << "state " << k;
    EXPECT_EQ(steps.taus[k], -steps.states[k].q) << "state " << k;
  }
  EXPECT_TRUE(steps.problems.empty()) << steps.problems.front();
  const PlantCounters c = (*plant)->counters();
  EXPECT_EQ(c.commands_accepted, static_cast<std::uint64_t>(kStates));
  // The peer sends them through its node's own writer, the one the plant follows: every one is
  // checked and rejected, none ignored.
  EXPECT_EQ(c.commands_rejected, static_cast<std::uint64_t>(4 * kStates));
  EXPECT_EQ(c.commands_ignored, 0u);
  EXPECT_TRUE(log.contains("rejected: protocol version " + std::to_string(kProtocolVersion + 1) +
                           ", expected " + std::to_string(kProtocolVersion)));
  EXPECT_TRUE(log.contains("rejected: tau_ff has 3 entries"));
  EXPECT_TRUE(log.contains("rejected: gain has a non-finite value"));
  EXPECT_TRUE(log.contains("which this plant has not published yet"));
  EXPECT_EQ(controller->stop(SIGTERM), 0);
}

// The controller process killed while the plant serves: the state left unanswered is stepped on
// this thread (service()) with the safe torque within one timeout of its publication, the
// watchdog logs it, and liveliness then reports the controller lost, which ends this run.
TEST(TransportProcesses, KilledControllerPutsAServingPlantInSafeModeWithinOneTimeout) {
  TransportSettings s = isolated(29, Mode::lockstep);
  s.command_timeout = 50ms;
  s.liveliness_lease = 300ms;
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant) << plant.error().to_string();
  const std::string out = test::temp_log_path("killed_serving_controller");
  auto controller = ChildProcess::spawn(peer_args("controller", s), out);
  ASSERT_TRUE(controller);
  ASSERT_TRUE((*plant)->wait_for_controller(20s).value_or(false)) << test::read_file(out);
  ServedSteps steps(**plant, 1'000'000);
  steps.stop_when_lost = true;
  std::optional<int> killed_rc;
  long steps_at_kill = 0;
  ASSERT_TRUE(serve_to_end(**plant, steps, 30s, [&] {
    if (!killed_rc && steps.steps.load() >= 500) {
      steps_at_kill = steps.steps.load();
      killed_rc = controller->stop(SIGKILL);
    }
  })) << "the run did not end when the controller was lost";
  EXPECT_EQ(killed_rc, std::optional<int>(-SIGKILL));
  ASSERT_FALSE(steps.late_ns.empty()) << "no state was stepped without an answer";
  const auto main = std::this_thread::get_id();
  std::size_t first_unanswered = steps.answered.size();
  for (std::size_t k = 0; k < steps.answered.size(); ++k) {
    if (steps.answered[k]) continue;
    if (first_unanswered == steps.answered.size()) first_unanswered = k;
    EXPECT_EQ(steps.threads[k], main) << "an unanswered state is stepped by service()";
    EXPECT_TRUE(steps.safe[k]);
    EXPECT_EQ(steps.taus[k], -2.0 * steps.states[k].v) << "the safe torque";
  }
  EXPECT_GE(static_cast<long>(first_unanswered), steps_at_kill - 1);
  // Stepped no earlier than one timeout after the state went out, and the watchdog saw a silence
  // of one timeout plus that step's own lateness at most (one cycle before it, the last answer).
  const std::int64_t timeout = s.command_timeout.count();
  const std::int64_t late = steps.late_ns.front();
  EXPECT_GE(late, timeout - 1'000'000);  // published() runs just after the node stamps the state
  const std::int64_t silence = *(*plant)->watchdog().last_silence_ns();
  EXPECT_GE(silence, timeout);
  EXPECT_LE(silence, late + 5'000'000)
      << silence / 1e6 << " ms, stepped " << late / 1e6 << " ms after the state went out";
  std::cerr << "serving plant: safe mode after " << silence / 1e6
            << " ms without a command, the unanswered state stepped " << late / 1e6
            << " ms after it went out (timeout " << timeout / 1e6 << " ms)\n";
  EXPECT_TRUE(log.contains("watchdog: no fresh command for")) << "no watchdog log line";
  EXPECT_TRUE(log.contains("controller lost: its command writer's liveliness lease (300 ms)"));
  EXPECT_EQ((*plant)->controller(), PeerState::lost);
  EXPECT_GE((*plant)->counters().safe_mode_entries, 1u);
}

// A controller killed (SIGKILL) and started again: once the old command writer's liveliness lease
// expired the plant follows the new writer, whose seq starts again at 0, and is driven by it
// again (the per-writer sequence state, docs/protocol.md "One writer per topic"). With one
// sequence state for all writers the new controller's commands would be rejected ("seq does not
// increase"). `second_writer`: a silent command writer of this process stays alive throughout, so
// no moment has no writer alive: the old writer's loss must be seen for that writer itself, and
// the new controller starts at once, its commands ignored until then.
void restart_controller(std::uint32_t domain, bool second_writer) {
  TransportSettings s = isolated(domain, Mode::lockstep);
  s.liveliness_lease = 300ms;
  CapturedLog log;
  auto plant = PlantNode::create(s, test_dims(), zero_damping, log.sink());
  ASSERT_TRUE(plant) << plant.error().to_string();
  std::optional<Participant> silent_participant;
  std::optional<Writer<JointCommand>> silent;
  if (second_writer) {
    auto p = Participant::create(s.domain);
    ASSERT_TRUE(p);
    silent_participant.emplace(std::move(*p));
    auto w = Writer<JointCommand>::create(*silent_participant, command_topic_name(s),
                                          command_writer_qos(s));
    ASSERT_TRUE(w);
    silent.emplace(std::move(*w));
  }
  const RobotDims d = test_dims();
  Eigen::VectorXd tau(d.nu);
  long k = 0;
  // Publishes the next state and waits up to `wait` for its answer: whether it came.
  const auto step = [&](std::chrono::milliseconds wait) {
    RobotState state = test_state(d, k++);
    state.awaits_command = true;
    auto seq = (*plant)->publish_state(state);
    EXPECT_TRUE(seq);
    if (!seq) return false;
    auto got = (*plant)->wait_for_command(*seq, wait);
    EXPECT_TRUE(got) << got.error().to_string();
    (*plant)->torque(state, tau);
    return got && *got && (*plant)->command()->state_seq == *seq;
  };
  constexpr int kAnswered = 100;
  std::uint64_t accepted_before_restart = 0;
  for (int life = 0; life < 2; ++life) {
    const std::string out = test::temp_log_path("restarted_controller_" + std::to_string(domain) +
                                                "_" + std::to_string(life));
    auto controller = ChildProcess::spawn(peer_args("controller", s), out);
    ASSERT_TRUE(controller);
    ASSERT_TRUE(eventually([&] { return step(50ms); }, [] {}, 20s))
        << "life " << life << ": no state answered; controller log:\n"
        << test::read_file(out);
    for (int i = 0; i < kAnswered; ++i) {
      ASSERT_TRUE(step(2s)) << "life " << life << ", state " << k - 1 << "; controller log:\n"
                            << test::read_file(out);
    }
    const PlantCounters c = (*plant)->counters();
    if (life == 1) {
      // The new writer's seq counted from 0 again: each of its commands accepted or ignored.
      EXPECT_EQ((*plant)->command()->seq + 1,
                c.commands_accepted + c.commands_ignored - accepted_before_restart);
      EXPECT_EQ(controller->stop(SIGTERM), 0);
      break;
    }
    EXPECT_EQ(c.commands_ignored, 0u);
    accepted_before_restart = c.commands_accepted;
    EXPECT_EQ((*plant)->command()->seq + 1, accepted_before_restart);
    EXPECT_EQ(controller->stop(SIGKILL), -SIGKILL);
    if (!second_writer) {
      ASSERT_TRUE(eventually([&] { return (*plant)->controller() == PeerState::lost; },
                             [&] { (void)step(10ms); }, 10s));
      EXPECT_EQ((*plant)->counters().commands_ignored, 0u);
    }
  }
  EXPECT_EQ((*plant)->counters().commands_rejected, 0u);
  std::size_t followed = 0;
  for (const auto& line : log.lines) {
    if (line.find("following the controller's command writer") != std::string::npos) ++followed;
  }
  EXPECT_EQ(followed, 2u) << "the first controller's writer, then the restarted one's";
}

TEST(TransportProcesses, RestartedControllerIsFollowedOnceTheOldWriterIsLost) {
  restart_controller(33, false);
}

TEST(TransportProcesses, RestartedControllerIsFollowedWhileASecondWriterLives) {
  restart_controller(35, true);
}

TEST(TransportProcesses, ControllerNoticesAKilledPlant) {
  TransportSettings s = isolated(25, Mode::realtime);
  s.liveliness_lease = 300ms;
  CapturedLog log;
  auto controller = ControllerNode::create(s, test_dims(), log.sink());
  ASSERT_TRUE(controller);
  const std::string out = test::temp_log_path("killed_plant");
  auto plant =
      ChildProcess::spawn(peer_args("plant", s, {"--count", "60000", "--rate-hz", "1000"}), out);
  ASSERT_TRUE(plant);
  std::vector<RobotState> states;
  auto step = [&] {
    ASSERT_TRUE((*controller)->wait_for_state(5ms));
    ASSERT_TRUE((*controller)->take_states(states));
  };
  ASSERT_TRUE(eventually([&] { return (*controller)->plant() == PeerState::alive; }, step, 20s));
  ASSERT_TRUE(eventually([&] { return (*controller)->plant_heartbeat().has_value(); }, step));
  ASSERT_TRUE(eventually([&] { return (*controller)->counters().states_accepted > 0; }, step));
  EXPECT_EQ(plant->stop(SIGKILL), -SIGKILL);
  ASSERT_TRUE(eventually([&] { return (*controller)->plant() == PeerState::lost; }, step, 10s));
  EXPECT_TRUE(log.contains("plant lost: its state writer's liveliness lease (300 ms) expired"));
  EXPECT_EQ((*controller)->counters().states_rejected, 0u);
}

}  // namespace
}  // namespace ffmpc::transport
