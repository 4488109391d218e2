// `ffmpc plant CONFIG [--mode lockstep|realtime] [--out DIR] [--set key=value ...]`: the plant
// half of the experiment of CONFIG, the controller being `ffmpc controller CONFIG` in another
// process (or on another host) over Cyclone DDS. Publishes the measured state each plant cycle,
// applies the newest command (or, after no fresh command within transport.timeout_ms, the safe
// torque: gravity compensation with joint damping) and logs as `ffmpc run` does: log.csv,
// summary.json, config.toml, plus transport.log with the transport's events (watchdog, peer).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "ffmpc/core/log.hpp"
#include "ffmpc/experiment/metrics.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/rnea.hpp"
#include "ffmpc/transport/plant_node.hpp"
#include "split_loop.hpp"

namespace ffmpc::app {
namespace {

struct PlantOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  std::string mode;
};

using Clock = std::chrono::steady_clock;

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

// The transport's log lines go to stderr (core log) and to transport.log, prefixed with the
// plant time, so that the result folder says when the watchdog tripped.
class EventLog {
 public:
  explicit EventLog(const std::filesystem::path& path) : file_(path) {}
  transport::LogSink sink() {
    return [this](LogLevel level, std::string_view line) {
      log_message(level, "[plant] {}", line);
      const std::lock_guard lock(mutex_);
      file_ << fmt::format("t={:.4f} {}: {}\n", time_,
                           level >= LogLevel::warning ? "warning" : "info", line);
      file_.flush();
    };
  }
  void set_time(double t) { time_ = t; }

 private:
  std::mutex mutex_;
  std::ofstream file_;
  double time_ = 0.0;
};

int run_plant(const PlantOptions& options) {
  auto session = open_checked_session(options.config, options.overrides);
  if (!session) return session.error();
  const ConfigView root = session->config.root();
  auto split = read_split_settings(root, options.mode);
  if (!split) return report(split.error());
  auto made = experiment::Experiment::from_config(root, session->registry);
  if (!made) return report(made.error());
  experiment::Experiment& e = **made;

  const std::filesystem::path out = output_directory(options.out, options.config);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    return report(Error(ErrorKind::io, fmt::format("cannot create the result folder '{}': {}",
                                                   out.string(), ec.message())));
  }
  {
    std::ofstream saved(out / "config.toml", std::ios::binary);
    saved << session->config.to_toml();
  }
  auto log = experiment::RunLog::create(out, e.nq(), e.nv(), e.nv());
  if (!log) return report(log.error());
  EventLog events(out / "transport.log");

  // Safe torque: tau = g(q) - d v (gravity compensation with joint damping).
  const multibody::Model& model = *e.robot().model;
  multibody::Data data(model);
  const double damping = split->safe_damping;
  auto safe = [&model, &data, damping](const transport::RobotState& s,
                                       Eigen::Ref<Eigen::VectorXd> tau) {
    tau = multibody::compute_generalized_gravity(model, data, s.q) - damping * s.v;
  };
  const transport::TransportSettings& ts = split->transport;
  const bool lockstep = ts.mode == transport::Mode::lockstep;
  auto node = transport::PlantNode::create(ts, robot_dims(e), safe, events.sink());
  if (!node) return report(node.error());
  const auto connect = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(split->connect_timeout_s));
  auto found = (*node)->wait_for_controller(connect);
  if (!found) return report(found.error());
  if (!*found) {
    return report(Error(ErrorKind::runtime,
                        fmt::format("no controller on DDS domain {} within {} s (start `ffmpc "
                                    "controller` with the same config)",
                                    ts.domain, split->connect_timeout_s)));
  }

  // The plant's half of Experiment::run. The controller object only follows the schedule (no
  // solve) so that the log's references are those the remote controller plans with.
  plant::ImperfectPlant& plant = e.plant();
  mpc::Controller& follower = e.mutable_controller();
  if (auto s = plant.reset(e.robot().q0, e.robot().v0, e.seed()); !s) return report(s.error());
  const auto wall_start = Clock::now();
  const int nv = e.nv();
  const double rate = plant.rate_hz();
  const auto cycles = static_cast<std::int64_t>(std::llround(e.duration() * rate));
  const auto to_mpc_m = [](const plant::Measurement& m) {
    return mpc::Measurement{m.q, m.v, m.tau, m.contact_force};
  };
  follower.start(to_mpc_m(plant.measurement()));

  experiment::MetricsAccumulator metrics(nv);
  experiment::MetricsSample sample;
  experiment::LogRow row;
  transport::RobotState state;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(nv);
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  std::int64_t safe_cycles = 0, unanswered = 0;
  bool lost = false;
  auto next = Clock::now();
  std::int64_t i = 0;
  for (; i < cycles; ++i) {
    const double t = static_cast<double>(i) / rate;
    events.set_time(t);
    const plant::Measurement& m = plant.measurement();
    state.q = m.q;
    state.v = m.v;
    state.tau = m.tau;
    state.contact_force = m.contact_force;
    state.awaits_command = lockstep;
    state.stamp_ns =
        lockstep
            ? static_cast<std::int64_t>(std::llround(t * 1e9))
            : std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
                  .count();
    auto seq = (*node)->publish_state(state);
    if (!seq) return report(seq.error());
    follower.observe(to_mpc_m(m));
    if (i % e.plan_divider() == 0) follower.follow(t);
    if (lockstep) {
      // Wait for the answer; without one within the timeout the watchdog decides (safe torque).
      // The first answer follows the controller's offline solve: wait as long as for connecting.
      auto answered = (*node)->wait_for_command(*seq, i == 0 ? connect : ts.command_timeout);
      if (!answered) return report(answered.error());
      if (!*answered) ++unanswered;
    } else {
      if (auto s = (*node)->poll(); !s) return report(s.error());
    }
    (*node)->torque(state, tau);
    if ((*node)->safe_mode()) ++safe_cycles;
    plant.step(tau);

    const plant::PlantState& s = plant.true_state();
    const plant::Measurement& sensed = plant.measurement();
    row.t = s.time;
    row.q = s.q;
    row.v = s.v;
    row.tau_des = tau;
    row.tau_meas = plant.applied_torque();
    row.lambda_true_z = s.normal_force;
    row.lambda_meas_z = sensed.normal_force;
    row.lambda_ref_z = follower.force_reference();
    row.p = s.contact_position;
    row.p_ref = follower.translation_reference();
    log->write(row);
    sample.t = s.time;
    sample.p = s.contact_position;
    sample.p_ref = row.p_ref;
    sample.lambda_z = s.normal_force;
    sample.lambda_ref_z = row.lambda_ref_z;
    sample.tau_meas = row.tau_meas;
    sample.tau_des = tau;
    metrics.add(sample);

    if ((*node)->controller() == transport::PeerState::lost && lockstep) {
      // Lockstep cannot go on without the controller: end the run (the log says why).
      lost = true;
      ++i;
      break;
    }
    if (!lockstep) {
      next += period;
      std::this_thread::sleep_until(next);
    }
  }
  if (auto f = log->flush(); !f) return report(f.error());
  experiment::RunSummary summary;
  summary.duration = e.duration();
  summary.plant_cycles = i;
  summary.t_end = static_cast<double>(i) / rate;
  summary.completed = i == cycles;
  summary.metrics = metrics.result();
  summary.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  summary.real_time_factor = summary.wall_seconds > 0 ? summary.t_end / summary.wall_seconds : 0;
  const transport::PlantCounters& c = (*node)->counters();
  experiment::JsonObject tj;
  tj.add("mode", transport::to_string(ts.mode))
      .add("domain", static_cast<long long>(ts.domain))
      .add("states_published", static_cast<long long>(c.states_published))
      .add("commands_accepted", static_cast<long long>(c.commands_accepted))
      .add("commands_rejected", static_cast<long long>(c.commands_rejected))
      .add("safe_mode_entries", static_cast<long long>(c.safe_mode_entries))
      .add("safe_mode_cycles", static_cast<long long>(safe_cycles))
      .add("unanswered_states", static_cast<long long>(unanswered))
      .add("controller_lost", lost || (*node)->controller() == transport::PeerState::lost);
  experiment::JsonObject js = experiment::summary_json(summary, e);
  js.add("transport", tj);
  const std::filesystem::path summary_path = out / "summary.json";
  if (auto s = js.write(summary_path); !s) return report(s.error());
  print(fmt::format(
      "plant ({}, {}): {:.3f} s simulated, {} states, {} commands, safe mode {} times ({} cycles)\n"
      "  E_P {:.6f} mm  E_lambda {:.6f} N  lambda_max {:.6f} N  t_break {:.4f} %  E_tau {:.6f} N "
      "m\n"
      "files:\n  {}\n  {}\n  {}\n",
      e.formulation_name(), transport::to_string(ts.mode), summary.t_end, c.states_published,
      c.commands_accepted, c.safe_mode_entries, safe_cycles, summary.metrics.position_error_mm,
      summary.metrics.force_error_n, summary.metrics.force_max_n, summary.metrics.break_pct,
      summary.metrics.torque_error_nm, log->log_path().string(), summary_path.string(),
      (out / "transport.log").string()));
  return summary.completed ? 0 : 1;
}

void add_plant_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<PlantOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plant", "Run the plant half of an experiment over DDS (the controller: ffmpc controller)");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  add_out_option(*cmd, options->out);
  cmd->add_option("--mode", options->mode, "lockstep or realtime (overrides transport.mode)");
  cmd->callback([&ctx, options] { ctx.exit_code = run_plant(*options); });
}

const CommandRegistration registration{70, add_plant_command};

}  // namespace
}  // namespace ffmpc::app
