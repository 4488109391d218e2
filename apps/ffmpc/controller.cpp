// `ffmpc controller CONFIG [--mode lockstep|realtime] [--set key=value ...]`: the controller half
// of the experiment of CONFIG, the plant being `ffmpc plant CONFIG` in another process (or on
// another host) over Cyclone DDS. Lockstep: answers every state with the command of that cycle
// (the calls of Experiment::run, in its order), from the second state on inside the state
// reader's listener on Cyclone's receive thread (transport.controller_dispatch; the main thread
// then only keeps the books every 10 ms). Realtime: takes the states that arrived, plans at
// its rate from them and publishes the plan's command (with controller.command = "riccati" also
// the Riccati gain K0 and x0*, which the plant applies at its own rate). Every command carries the
// plan's task references, which the plant logs. Builds the controller only: the plant's rate and
// the run's length come with the plant's states (docs/protocol.md), so no plant plugin is loaded.
// Ends when the plant has run its length or stops (exit 0), or when the plant is lost, silent for
// 5 s or speaks another protocol version (exit 1, with the reason).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <thread>

#include "ffmpc/core/log.hpp"

#include "commands.hpp"
#include "ffmpc/split/split_loop.hpp"
#include "ffmpc/transport/controller_node.hpp"
#include "progress.hpp"

namespace ffmpc::app {
namespace {

struct ControllerOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string mode;
  std::string progress;
};

using Clock = std::chrono::steady_clock;

int run_controller(const ControllerOptions& options) {
  // Only the controller's half is built and checked; the plant process checks the rest.
  auto session = open_session(options.config, options.overrides);
  if (!session) return report(session.error());
  auto made = split::make_split_controller(session->config.root(), session->registry, options.mode);
  if (!made) return report(made.error());
  if (const int code = report_unread_keys(*session); code != 0) return code;
  mpc::Controller& controller = *made->controller;
  const transport::TransportSettings& ts = made->settings.transport;
  const bool lockstep = ts.mode == transport::Mode::lockstep;
  auto node = transport::ControllerNode::create(ts, split::robot_dims(made->robot));
  if (!node) return report(node.error());
  const auto peer = split::await_peer(
      made->settings, [&node](std::chrono::nanoseconds t) { return (*node)->wait_for_plant(t); },
      "plant");
  if (!peer) return report(peer.error());

  // The plant's rate and the run's length, from its first state.
  double rate = 0.0;
  int divider = 1;
  std::int64_t cycles = 0;  // 0: until the plant stops
  double period_ms = 0.0;
  // Experiment::run's controller half (the same object as in-process), fed by the states.
  std::optional<experiment::ControllerCycle> cycle;
  std::vector<transport::RobotState> states;
  transport::JointCommand command;
  command.feedback = transport::FeedbackState::none;
  command.tau_ff = Eigen::VectorXd::Zero(made->robot.model->nv);
  bool started = false;
  std::int64_t last_plan_index = -1;  // realtime: seq / divider of the newest plan
  std::optional<std::uint64_t> last_seq;
  std::uint64_t skipped = 0;  // realtime: states never seen (best-effort, keep-last 1)
  int slow_plans = 0;         // plans whose solve took longer than the control period
  const auto idle_limit = std::chrono::seconds(5);
  auto last_state = Clock::now();
  std::string end = "the plant ran the configured duration";
  int exit_code = 0;
  const auto publish = [&] {
    if (auto p = (*node)->publish_command(command); !p) report(p.error());
  };
  // The first state: the plant's rate (which the controller's must divide) and the run's length,
  // then the offline solve from it, as in-process.
  const auto begin = [&](const transport::RobotState& s) -> Status {
    if (!(s.rate_hz > 0.0)) {
      return fail(ErrorKind::runtime,
                  fmt::format("the plant announced a rate of {} Hz in state seq {}; it must be "
                              "positive (docs/protocol.md)",
                              s.rate_hz, s.seq));
    }
    auto cv = session->config.root().table("controller");
    if (!cv) return std::unexpected(cv.error());
    auto d = experiment::plan_divider(s.rate_hz, controller.settings().rate_hz, *cv);
    if (!d) return std::unexpected(std::move(d.error()).note("the rate the plant announced"));
    rate = s.rate_hz;
    divider = *d;
    cycles = static_cast<std::int64_t>(s.run_cycles);
    period_ms = 1e3 * divider / rate;
    cycle.emplace(controller, divider, rate);
    (void)cycle->start(split::to_mpc(s));
    started = true;
    return {};
  };
  // One state: the controller half of Experiment::run for cycle seq. Lockstep: answered at once.
  // Realtime (a batch, or one state at a time on the receive thread): observed; the newest state
  // of a new control period of the plant's seq plans, from the samples observed since the last
  // plan (their mean or the newest), and the plan's command goes out: tau* and, with command =
  // "riccati", K0 and x0* for the plant to apply at its rate. Returns whether to publish.
  std::atomic<std::int64_t> newest_seq{-1};
  std::atomic<bool> finished{false};
  const auto observe = [&](const transport::RobotState& s, transport::JointCommand& out) {
    const mpc::Measurement m = split::to_mpc(s);
    if (last_seq && s.seq > *last_seq + 1) skipped += s.seq - *last_seq - 1;
    last_seq = s.seq;
    newest_seq = static_cast<std::int64_t>(s.seq);
    if (cycles > 0 && static_cast<std::int64_t>(s.seq) + 1 >= cycles) finished = true;
    if (lockstep) {
      cycle->cycle(static_cast<std::int64_t>(s.seq), m, out.tau_ff);
      split::wire_plan_log(*cycle, out);
      out.state_seq = s.seq;
      return true;
    }
    cycle->observe(m);
    return false;
  };
  const auto plan_if_due = [&](transport::JointCommand& out) {
    const auto index = static_cast<std::int64_t>(*last_seq) / divider;
    if (index <= last_plan_index) return false;
    last_plan_index = index;
    const auto t0 = Clock::now();
    (void)cycle->plan(static_cast<double>(*last_seq) / rate);
    const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
    slow_plans += ms > period_ms ? 1 : 0;
    split::wire_command(controller, out);
    split::wire_plan_log(*cycle, out);
    out.state_seq = *last_seq;
    cycle->count_command(static_cast<std::int64_t>(*last_seq));
    return true;
  };
  // transport.controller_dispatch (docs/dds.md, "How the nodes wait"): after the first state,
  // whose offline solve stays on this thread, the receive thread may answer the states itself
  // (the default in lockstep), and this thread only keeps the books.
  const bool on_receive_thread = transport::dispatch_of(ts) == transport::Dispatch::receive_thread;
  const auto ended = [&](bool idle) {
    if (const auto& v = (*node)->foreign_version()) {
      end = fmt::format(
          "protocol version mismatch (the plant speaks version {}, this controller "
          "{}; see interfaces/ffmpc.idl)",
          *v, transport::kProtocolVersion);
      exit_code = 1;
      return true;
    }
    if (finished) return true;
    if (!idle) return false;
    // A plant that ends cleanly says so (heartbeat "stopping") before its writers go; one that
    // dies is noticed through liveliness.
    const auto& hb = (*node)->plant_heartbeat();
    if (started && hb && hb->status == transport::NodeStatus::stopping) {
      end = "the plant stopped";
      return true;
    }
    if ((*node)->plant() == transport::PeerState::lost) {
      end = newest_seq >= 0 ? fmt::format("the plant was lost after state seq {} of {}",
                                          newest_seq.load(), cycles)
                            : std::string("the plant was lost before its first state");
      exit_code = 1;
      return true;
    }
    if (started && Clock::now() - last_state > idle_limit) {
      end = "no state for 5 s";
      exit_code = 1;
      return true;
    }
    return false;
  };
  bool serving = false;
  Progress progress(options.progress, "controller");
  for (;;) {
    if (const std::int64_t seq = newest_seq; cycles > 0 && seq >= 0) {
      progress.update(static_cast<double>(seq + 1) / static_cast<double>(cycles),
                      fmt::format("state {} of {}", seq + 1, cycles));
    }
    if (serving) {
      // The receive thread answers; wake up now and then for the bookkeeping and the ends.
      const std::int64_t seen = newest_seq;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (auto ok = (*node)->service(); !ok) return report(ok.error());
      if (newest_seq != seen) last_state = Clock::now();
      if (ended(newest_seq == seen)) break;
      continue;
    }
    auto waiting = (*node)->wait_for_state(std::chrono::milliseconds(20));
    if (!waiting) return report(waiting.error());
    auto n = (*node)->take_states(states);
    if (!n) return report(n.error());
    if (ended(*n == 0)) break;
    if (*n == 0) continue;
    last_state = Clock::now();
    for (std::size_t k = 0; k < *n; ++k) {
      if (!started) {
        if (auto s = begin(states[k]); !s) return report(s.error());
      }
      if (observe(states[k], command)) publish();
    }
    if (!lockstep && plan_if_due(command)) publish();
    if (finished) break;
    if (on_receive_thread && started) {
      auto served = (*node)->serve(
          [&](const transport::RobotState& s, transport::JointCommand& out) {
            return observe(s, out) || (!lockstep && plan_if_due(out));
          },
          command);
      if (!served) return report(served.error());
      serving = true;
    }
  }
  if (serving) {
    if (auto ok = (*node)->serve({}); !ok) return report(ok.error());
  }
  progress.finish();
  const transport::ControllerCounters& c = (*node)->counters();
  const experiment::SolverStatistics st =
      cycle ? cycle->statistics() : experiment::SolverStatistics{};
  std::string text = fmt::format(
      "controller ({}, {}, command {}): {} states accepted, {} rejected, {} ignored (a second "
      "writer's), {} commands published, {} refused; {} plans, solve {:.3f} ms mean, {:.3f} ms "
      "max",
      controller.formulation().name(), transport::to_string(ts.mode),
      controller.settings().command == mpc::CommandMode::riccati ? "riccati" : "hold",
      c.states_accepted, c.states_rejected, c.states_ignored, c.commands_published,
      c.commands_refused, st.plans, st.mean_solve_ms, st.max_solve_ms);
  if (!lockstep) {
    text += fmt::format(
        "; {} plans slower than the control period ({:.2f} ms), {} states "
        "skipped (newer ones arrived first)",
        slow_plans, period_ms, skipped);
  }
  text += fmt::format("; ended: {}\n", end);
  if (cycle) {
    const experiment::PlanCounts& p = cycle->plan_counts();
    if (p.first_bad_cycle) {
      text += fmt::format(
          "plans: {} bad plans, {} commands from the last good plan, {} safe-hold commands\n",
          controller.bad_plans(), p.fallback, p.safe_hold);
    }
    if (const auto failure = experiment::plan_failure(p)) {
      text += fmt::format("failed: {}\n", *failure);
      end = *failure;
      exit_code = 1;
    }
  }
  std::fwrite(text.data(), 1, text.size(), stdout);
  if (exit_code != 0) log_message(LogLevel::error, "[controller] {}", end);
  return exit_code;
}

void add_controller_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<ControllerOptions>();
  CLI::App* cmd = app.add_subcommand(
      "controller", "Run the controller half of an experiment over DDS (the plant: ffmpc plant)");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  cmd->add_option("--mode", options->mode, "lockstep or realtime (overrides transport.mode)");
  add_progress_option(*cmd, options->progress);
  cmd->callback([&ctx, options] { ctx.exit_code = run_controller(*options); });
}

const CommandRegistration registration{71, add_controller_command};

}  // namespace
}  // namespace ffmpc::app
