// `ffmpc plant CONFIG [--mode lockstep|realtime] [--out DIR] [--set key=value ...]`: the plant
// half of the experiment of CONFIG, the controller being `ffmpc controller CONFIG` in another
// process (or on another host) over Cyclone DDS. Publishes the measured state each plant cycle,
// applies the newest command (or, after no fresh command within transport.timeout_ms and for a
// safe-hold command, the safe torque: gravity compensation with joint damping) and logs as `ffmpc
// run` does: log.csv, summary.json, config.toml, plus transport.log with the transport's events
// (watchdog, peer, realtime deadline misses). In lockstep each cycle runs, by default, on Cyclone's
// receive thread as its answer arrives (transport.plant_dispatch; docs/dds.md, "How the nodes
// wait"). Ctrl-C (or SIGTERM) ends the run early with a flushed log and the summary of what ran.
// Builds the plant's half only (no controller): the log's task references and the metrics use the
// references each command carries.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/core/log.hpp"
#include "ffmpc/split/split_loop.hpp"
#include "ffmpc/transport/plant_node.hpp"
#include "interrupt.hpp"
#include "progress.hpp"

namespace ffmpc::app {
namespace {

struct PlantOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  std::string mode;
  std::string progress;
};

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

int run_plant(const PlantOptions& options) {
  // Only the plant's half is built and checked; the controller process checks the rest.
  auto session = open_session(options.config, options.overrides);
  if (!session) return report(session.error());
  auto made = split::make_split_plant(session->config.root(), session->registry, options.mode);
  if (!made) return report(made.error());
  if (const int code = report_unread_keys(*session); code != 0) return code;
  experiment::PlantSide& plant = made->plant;
  const split::SplitSettings& split = made->settings;

  auto folder = create_run_folder(options.out, options.config, session->config);
  if (!folder) return report(folder.error());
  const std::filesystem::path& out = *folder;
  const int nq = plant.plant.plant->nq();
  const int nv = plant.plant.plant->nv();
  auto log = experiment::RunLog::create(out, nq, nv, nv);
  if (!log) return report(log.error());
  split::EventLog events(out / "transport.log");

  // The plant's safe torque g(q) - d v (plant.safety.damping), for the watchdog and a safe hold.
  plant::ImperfectPlant& imperfect = *plant.plant.plant;
  auto safe = [&imperfect](const transport::RobotState& s, Eigen::Ref<Eigen::VectorXd> tau) {
    imperfect.safe_torque(s.q, s.v, tau);
  };
  const transport::TransportSettings& ts = split.transport;
  auto node = transport::PlantNode::create(ts, split::robot_dims(plant.robot), safe, events.sink());
  if (!node) return report(node.error());
  const auto peer = split::await_peer(
      split, [&node](std::chrono::nanoseconds t) { return (*node)->wait_for_controller(t); },
      "controller");
  if (!peer) return report(peer.error());

  // Experiment::run's loop with DDS in place of the in-process controller.
  split::PlantChannel channel(plant, **node, split, events);
  experiment::RunControl control;
  control.stop = &stop_flag();
  Progress progress(options.progress, "plant");
  control.progress = [&progress](double t, double duration) {
    progress.update(duration > 0 ? t / duration : 1.0,
                    fmt::format("{:.2f} / {:.2f} s", t, duration));
  };
  Result<experiment::RunSummary> ran;
  {
    const InterruptGuard guard;
    if (ts.mode == transport::Mode::lockstep &&
        transport::plant_dispatch_of(ts) == transport::Dispatch::receive_thread) {
      // transport.plant_dispatch (docs/dds.md, "How the nodes wait"): each cycle runs inside the
      // command reader's listener on Cyclone's receive thread; this thread keeps the books.
      experiment::ClosedLoop loop(plant, channel, *log, control);
      Status served = loop.start();
      if (served) served = channel.serve(loop, control.stop);
      if (served) {
        ran = loop.finish();
      } else {
        loop.abandon();
        ran = std::unexpected(served.error());
      }
    } else {
      ran = experiment::run_closed_loop(plant, channel, *log, control);
    }
  }
  progress.finish();
  if (!ran) return report(ran.error());
  const experiment::RunSummary& summary = *ran;
  const split::PlantChannelCounts counts = channel.counts();
  const transport::PlantCounters c = (*node)->counters();
  const transport::DeadlineCounts& d = counts.deadlines;
  if (ts.mode == transport::Mode::realtime) {
    events.set_time(summary.t_end);
    events.write(LogLevel::info,
                 fmt::format("deadlines: {} commands, {} late (round trip > {:.2f} ms), {} missed "
                             "control periods, {} plant overruns; round trip median {:.3f} ms, "
                             "p99 {:.3f} ms, max {:.3f} ms",
                             d.commands, d.late_commands, d.period_ms, d.missed_periods, d.overruns,
                             d.latency_median_ms, d.latency_p99_ms, d.latency_max_ms));
  }
  Json js = experiment::summary_json(summary, plant);
  js["transport"] = split::transport_json(ts, c, counts);
  const std::filesystem::path summary_path = out / "summary.json";
  if (auto s = write_json(summary_path, js); !s) return report(s.error());
  std::string text;
  if (summary.interrupted) {
    text += fmt::format("interrupted at t = {:.3f} s of {:.3f} s; the files hold what ran\n",
                        summary.t_end, summary.duration);
  }
  text += fmt::format(
      "plant ({}, {}): {:.3f} s simulated, {} states, {} commands, safe mode {} times ({} cycles)\n"
      "  E_P {:.6f} mm  E_lambda {:.6f} N  lambda_max {:.6f} N  t_break {:.4f} %  E_tau {:.6f} N "
      "m\n",
      plant.controller.formulation, transport::to_string(ts.mode), summary.t_end,
      c.states_published, c.commands_accepted, c.safe_mode_entries, counts.safe_mode_cycles,
      summary.metrics.position_error_mm, summary.metrics.force_error_n, summary.metrics.force_max_n,
      summary.metrics.break_pct, summary.metrics.torque_error_nm);
  if (ts.mode == transport::Mode::realtime) {
    text += fmt::format(
        "  deadlines: {} late commands (round trip > {:.2f} ms), {} missed control periods, {} "
        "plant overruns; round trip median {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms\n",
        d.late_commands, d.period_ms, d.missed_periods, d.overruns, d.latency_median_ms,
        d.latency_p99_ms, d.latency_max_ms);
  }
  text += experiment::safety_text(summary);
  text += experiment::plans_text(summary);
  if (counts.safe_mode_cycles_after_command > 0) {
    text += fmt::format(
        "failed: the watchdog applied the safe torque for {} cycles after the "
        "first command (summary.json, transport.safe_mode_cycles_after_command)\n",
        counts.safe_mode_cycles_after_command);
  }
  text += fmt::format("files:\n  {}\n  {}\n  {}\n", log->log_path().string(), summary_path.string(),
                      (out / "transport.log").string());
  print(text);
  const bool passed = !experiment::safety_failure(summary) &&
                      !experiment::plan_failure(summary.plans) &&
                      counts.safe_mode_cycles_after_command == 0;
  return summary.completed && passed ? 0 : 1;
}

void add_plant_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<PlantOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plant", "Run the plant half of an experiment over DDS (the controller: ffmpc controller)");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  add_out_option(*cmd, options->out);
  cmd->add_option("--mode", options->mode, "lockstep or realtime (overrides transport.mode)");
  add_progress_option(*cmd, options->progress);
  cmd->callback([&ctx, options] { ctx.exit_code = run_plant(*options); });
}

const CommandRegistration registration{70, add_plant_command};

// `ffmpc check` (and every checked session) reads [transport], so its keys count as read.
const ValidatorRegistration validator{ConfigValidator{
    "the transport", {"transport"}, [](const ConfigView& root, const plugin::Registry&) -> Status {
      if (!root.has("transport")) return {};
      auto s = split::read_split_settings(root, "");
      if (!s) return std::unexpected(std::move(s.error()));
      return {};
    }}};

}  // namespace
}  // namespace ffmpc::app
