// A small peer process for the transport tests: `transport_peer controller ...` answers states
// with commands, `transport_peer plant ...` publishes states and waits for their commands. Both
// are bounded in time (--max-seconds) and count, log through the nodes' default sink (stderr)
// and print a one-line summary on stdout.
//
//   transport_peer controller --domain D --prefix P --mode lockstep|realtime [--max-seconds S]
//                             [--dispatch auto|receive_thread|main_thread] [--malformed 1]
//   transport_peer plant --domain D --prefix P --mode M --count N [--rate-hz R] [--max-seconds S]
//                        [--plant-dispatch auto|receive_thread|main_thread]
//   either: [--security DIR --identity NAME] (DDS Security with NAME's files of a folder made by
//           scripts/dds_security_keys)
//
// `--malformed 1` (lockstep, main-thread dispatch): before each answer, the node's own command
// writer sends four malformed commands for the same state, unstamped (another protocol version, a
// tau of the wrong length, a non-finite gain, an answer to a state not yet published), which the
// plant must reject: they come from the writer it follows, so none is ignored as a second
// writer's. A lockstep plant waits 2 s for each answer; on the receive thread (the default in
// lockstep, PlantNode::serve) a state unanswered for 2 s is stepped with the safe torque.
//
// The controller's command for a state s is tau_ff = -q, with the feedback gain K0 = [-I, -I] on
// x = (q, v) about x0* = (q, v): the tests check these values on the other side.

#include <fmt/format.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/controller_node.hpp"
#include "ffmpc/transport/plant_node.hpp"
#include "peer_protocol.hpp"

namespace ffmpc::transport {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

struct Args {
  std::string role;
  TransportSettings settings;
  long count = 100;
  double rate_hz = 1000.0;
  double max_seconds = 30.0;
  bool malformed = false;
};

int usage(std::string_view why) {
  fmt::print(stderr, "transport_peer: {}\n", why);
  return 2;
}

std::optional<Args> parse(int argc, char** argv) {
  if (argc < 2) return std::nullopt;
  Args a;
  a.role = argv[1];
  std::string security_dir, identity;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string_view key = argv[i];
    const std::string value = argv[i + 1];
    if (key == "--domain") {
      a.settings.domain = static_cast<std::uint32_t>(std::stoul(value));
    } else if (key == "--prefix") {
      a.settings.topic_prefix = value;
    } else if (key == "--mode") {
      auto m = parse_mode(value);
      if (!m) return std::nullopt;
      a.settings.mode = *m;
    } else if (key == "--count") {
      a.count = std::stol(value);
    } else if (key == "--rate-hz") {
      a.rate_hz = std::stod(value);
    } else if (key == "--max-seconds") {
      a.max_seconds = std::stod(value);
    } else if (key == "--dispatch") {
      auto d = parse_dispatch(value);
      if (!d) return std::nullopt;
      a.settings.controller_dispatch = *d;
    } else if (key == "--plant-dispatch") {
      auto d = parse_dispatch(value, "--plant-dispatch");
      if (!d) return std::nullopt;
      a.settings.plant_dispatch = *d;
    } else if (key == "--malformed") {
      a.malformed = value == "1";
    } else if (key == "--security") {
      security_dir = value;
    } else if (key == "--identity") {
      identity = value;
    } else if (key == "--lease-ms") {
      a.settings.liveliness_lease = std::chrono::milliseconds(std::stol(value));
    } else {
      return std::nullopt;
    }
  }
  if (security_dir.empty() != identity.empty()) return std::nullopt;
  if (!security_dir.empty()) a.settings.security = security_files_in(security_dir, identity);
  return a;
}

int run_controller(const Args& a) {
  auto node = ControllerNode::create(a.settings, test_dims());
  if (!node) return usage(node.error().to_string());
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.max_seconds);
  std::vector<RobotState> states;
  JointCommand command;
  // The malformed commands bypass the node's stamping and checks, not its writer.
  std::uint64_t raw_seq = 1'000'000;
  const auto send_malformed = [&](const RobotState& s) {
    JointCommand bad;
    for (int kind = 0; kind < 4; ++kind) {
      answer_state(s, bad);
      bad.version = kProtocolVersion;
      bad.seq = raw_seq++;
      if (kind == 0) bad.version = kProtocolVersion + 1;
      if (kind == 1) bad.tau_ff.resize(3);
      if (kind == 2) bad.gain(2, 5) = std::numeric_limits<double>::quiet_NaN();
      if (kind == 3) bad.state_seq = s.seq + 1000;
      if (!(*node)->command_writer().write(bad)) return false;
    }
    return true;
  };
  if (!a.malformed && dispatch_of(a.settings) == Dispatch::receive_thread) {
    // Answered on Cyclone's receive thread (ControllerNode::serve); this thread keeps the books.
    const bool lockstep = a.settings.mode == Mode::lockstep;
    auto served = (*node)->serve([lockstep](const RobotState& s, JointCommand& c) {
      if (lockstep && !s.awaits_command) return false;
      answer_state(s, c);
      return true;
    });
    if (!served) return usage(served.error().to_string());
    while (!g_stop && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (auto ok = (*node)->service(); !ok) return usage(ok.error().to_string());
    }
    if (auto ok = (*node)->serve({}); !ok) return usage(ok.error().to_string());
  }
  while (!g_stop && std::chrono::steady_clock::now() < end) {
    auto waiting = (*node)->wait_for_state(std::chrono::milliseconds(20));
    if (!waiting) return usage(waiting.error().to_string());
    auto n = (*node)->take_states(states);
    if (!n) return usage(n.error().to_string());
    // Lockstep answers every state that waits for a command; realtime plans from the newest.
    for (std::size_t i = 0; i < states.size(); ++i) {
      const bool answer =
          a.settings.mode == Mode::lockstep ? states[i].awaits_command : i + 1 == states.size();
      if (!answer) continue;
      if (a.malformed && !send_malformed(states[i])) return usage("cannot write a raw command");
      answer_state(states[i], command);
      if (auto ok = (*node)->publish_command(command); !ok) {
        return usage(ok.error().to_string());
      }
    }
  }
  const auto& c = (*node)->counters();
  fmt::print("controller: accepted {} rejected {} published {}\n", c.states_accepted,
             c.states_rejected, c.commands_published);
  return 0;
}

// The plant's cycle on the receive thread: counts the states answered, then the next state.
class CountingStepper final : public PlantStepper {
 public:
  CountingStepper(const RobotDims& dims, long count) : dims_(dims), count_(count) {}
  Result<bool> step(const PlantStep& step, Eigen::Ref<const Eigen::VectorXd> /*tau*/,
                    RobotState& next) override {
    if (step.command != nullptr && step.command->state_seq == step.state_seq) ++answered_;
    if (++k_ >= count_ || g_stop) return false;
    next = test_state(dims_, k_);
    return true;
  }
  [[nodiscard]] long answered() const { return answered_; }
  [[nodiscard]] long stepped() const { return k_; }

 private:
  RobotDims dims_;
  long count_;
  long k_ = 0;
  long answered_ = 0;
};

int run_plant(Args a) {
  const RobotDims dims = test_dims();
  const bool serve = a.settings.mode == Mode::lockstep &&
                     plant_dispatch_of(a.settings) == Dispatch::receive_thread;
  // As long as the main-thread loop below waits for each answer.
  if (serve) a.settings.command_timeout = std::chrono::seconds(2);
  auto node = PlantNode::create(a.settings, dims, [](const RobotState& s, auto tau) {
    tau = -2.0 * s.v;  // damping only: the test model has no gravity
  });
  if (!node) return usage(node.error().to_string());
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration<double>(a.max_seconds);
  const auto period = std::chrono::duration<double>(1.0 / a.rate_hz);
  if (a.settings.mode == Mode::lockstep) {
    auto matched =
        (*node)->wait_for_controller(std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::duration<double>(a.max_seconds)));
    if (!matched) return usage(matched.error().to_string());
    if (!*matched) return usage("no controller matched in time");
  }
  RobotState state = test_state(dims, 0);
  Eigen::VectorXd tau(dims.nu);
  long answered = 0;
  long k = 0;
  if (serve && a.count > 0) {
    CountingStepper stepper(dims, a.count);
    Status ok = (*node)->serve(stepper, state, std::chrono::seconds(2));
    while (ok && !(*node)->serve_ended() && !g_stop && std::chrono::steady_clock::now() < end) {
      (*node)->wait_serving(std::chrono::milliseconds(10));
      ok = (*node)->service();
    }
    (*node)->stop_serving();
    if (ok) ok = (*node)->service();  // a step's failure after the last call
    if (!ok) return usage(ok.error().to_string());
    answered = stepper.answered();
    k = stepper.stepped();
  }
  for (; !serve && k < a.count && !g_stop && std::chrono::steady_clock::now() < end; ++k) {
    state = test_state(dims, k);
    state.awaits_command = a.settings.mode == Mode::lockstep;
    auto seq = (*node)->publish_state(state);
    if (!seq) return usage(seq.error().to_string());
    if (a.settings.mode == Mode::lockstep) {
      auto got = (*node)->wait_for_command(*seq, std::chrono::seconds(2));
      if (!got) return usage(got.error().to_string());
      if (*got && (*node)->command()->state_seq == *seq) ++answered;
    } else {
      if (auto ok = (*node)->poll(); !ok) return usage(ok.error().to_string());
      std::this_thread::sleep_until(start + (k + 1) * period);
    }
    (*node)->torque(state, tau);
  }
  const PlantCounters c = (*node)->counters();
  fmt::print("plant: published {} answered {} accepted {} rejected {}\n", c.states_published,
             answered, c.commands_accepted, c.commands_rejected);
  return a.settings.mode == Mode::lockstep && answered != k ? 1 : 0;
}

}  // namespace
}  // namespace ffmpc::transport

int main(int argc, char** argv) {
  using namespace ffmpc::transport;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  const auto args = parse(argc, argv);
  if (!args) return usage("bad arguments; see the comment at the top of transport_peer.cpp");
  if (args->role == "controller") return run_controller(*args);
  if (args->role == "plant") return run_plant(*args);
  return usage(fmt::format("unknown role '{}'", args->role));
}
