// `ffmpc controller CONFIG [--mode lockstep|realtime] [--set key=value ...]`: the controller half
// of the experiment of CONFIG, the plant being `ffmpc plant CONFIG` in another process (or on
// another host) over Cyclone DDS. Lockstep: answers every state with the command of that cycle
// (the calls of Experiment::run, in its order). Realtime: takes the states that arrived, plans at
// its rate from them and publishes the plan's command. Ends when the plant has run the
// configured duration, stops, or is lost.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "ffmpc/transport/controller_node.hpp"
#include "split_loop.hpp"

namespace ffmpc::app {
namespace {

struct ControllerOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string mode;
};

using Clock = std::chrono::steady_clock;

int run_controller(const ControllerOptions& options) {
  auto session = open_checked_session(options.config, options.overrides);
  if (!session) return session.error();
  const ConfigView root = session->config.root();
  auto split = read_split_settings(root, options.mode);
  if (!split) return report(split.error());
  auto made = experiment::Experiment::from_config(root, session->registry);
  if (!made) return report(made.error());
  experiment::Experiment& e = **made;
  mpc::Controller& controller = e.mutable_controller();
  const transport::TransportSettings& ts = split->transport;
  const bool lockstep = ts.mode == transport::Mode::lockstep;
  if (!lockstep && controller.settings().command == mpc::CommandMode::riccati) {
    return report(
        Error(ErrorKind::config,
              "controller.command = \"riccati\" in realtime mode needs K0 and x0* on the "
              "wire, which ffmpc controller does not send yet; use \"hold\" or lockstep"));
  }
  auto node = transport::ControllerNode::create(ts, robot_dims(e));
  if (!node) return report(node.error());
  const auto connect = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(split->connect_timeout_s));
  auto found = (*node)->wait_for_plant(connect);
  if (!found) return report(found.error());
  if (!*found) {
    return report(Error(ErrorKind::runtime,
                        fmt::format("no plant on DDS domain {} within {} s (start `ffmpc plant` "
                                    "with the same config)",
                                    ts.domain, split->connect_timeout_s)));
  }
  const double rate = e.plant().rate_hz();
  const int divider = e.plan_divider();
  const auto cycles = static_cast<std::int64_t>(std::llround(e.duration() * rate));
  const int nv = e.nv();

  std::vector<transport::RobotState> states;
  transport::JointCommand command;
  command.feedback = transport::FeedbackState::none;
  command.tau_ff = Eigen::VectorXd::Zero(nv);
  bool started = false;
  std::int64_t last_plan_index = -1;  // realtime: seq / divider of the newest plan
  std::uint64_t last_seq = 0;
  int plans = 0;
  double sum_ms = 0.0, max_ms = 0.0;
  const auto idle_limit = std::chrono::seconds(5);
  auto last_state = Clock::now();
  std::string end = "the plant ran the configured duration";
  for (;;) {
    auto waiting = (*node)->wait_for_state(std::chrono::milliseconds(20));
    if (!waiting) return report(waiting.error());
    auto n = (*node)->take_states(states);
    if (!n) return report(n.error());
    if (*n == 0) {
      if ((*node)->plant() == transport::PeerState::lost) {
        end = "the plant was lost";
        break;
      }
      const auto& hb = (*node)->plant_heartbeat();
      if (started && hb && hb->status == transport::NodeStatus::stopping) {
        end = "the plant stopped";
        break;
      }
      if (started && Clock::now() - last_state > idle_limit) {
        end = "no state for 5 s";
        break;
      }
      continue;
    }
    last_state = Clock::now();
    const auto plan_at = [&](std::uint64_t seq) {
      const auto t0 = Clock::now();
      (void)controller.plan(static_cast<double>(seq) / rate);
      const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
      ++plans;
      sum_ms += ms;
      max_ms = std::max(max_ms, ms);
    };
    for (std::size_t k = 0; k < *n; ++k) {
      const transport::RobotState& s = states[k];
      const mpc::Measurement m = to_mpc(s);
      if (!started) {
        controller.start(m);  // the offline solve, from the first state as in-process
        started = true;
      }
      controller.observe(m);
      last_seq = s.seq;
      if (lockstep) {
        // Experiment::run's controller half for cycle seq.
        if (s.seq % static_cast<std::uint64_t>(divider) == 0) plan_at(s.seq);
        controller.command(m, command.tau_ff);
        command.state_seq = s.seq;
        if (auto p = (*node)->publish_command(command); !p) report(p.error());
      }
    }
    if (!lockstep) {
      // Plan once per controller period of the plant's clock, from the samples observed since
      // the last plan (their mean or the newest), and send the plan's command.
      const auto index = static_cast<std::int64_t>(last_seq) / divider;
      if (index > last_plan_index) {
        last_plan_index = index;
        plan_at(last_seq);
        const mpc::Measurement m = to_mpc(states[*n - 1]);
        controller.command(m, command.tau_ff);
        command.state_seq = last_seq;
        if (auto p = (*node)->publish_command(command); !p) report(p.error());
      }
    }
    if (static_cast<std::int64_t>(last_seq) + 1 >= cycles) break;
  }
  const transport::ControllerCounters& c = (*node)->counters();
  const std::string text = fmt::format(
      "controller ({}, {}): {} states accepted, {} rejected, {} commands published, {} refused; "
      "{} plans, solve {:.3f} ms mean, {:.3f} ms max; ended: {}\n",
      e.formulation_name(), transport::to_string(ts.mode), c.states_accepted, c.states_rejected,
      c.commands_published, c.commands_refused, plans, plans > 0 ? sum_ms / plans : 0.0, max_ms,
      end);
  std::fwrite(text.data(), 1, text.size(), stdout);
  return 0;
}

void add_controller_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<ControllerOptions>();
  CLI::App* cmd = app.add_subcommand(
      "controller", "Run the controller half of an experiment over DDS (the plant: ffmpc plant)");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  cmd->add_option("--mode", options->mode, "lockstep or realtime (overrides transport.mode)");
  cmd->callback([&ctx, options] { ctx.exit_code = run_controller(*options); });
}

const CommandRegistration registration{71, add_controller_command};

}  // namespace
}  // namespace ffmpc::app
