// `ffmpc run CONFIG [--out DIR] [--set key=value ...]`: one closed-loop experiment. Writes
// log.csv, timing.csv, summary.json, config.toml (the config as run, overrides applied) and, with
// [log] plans = true, plans.bin into the result folder and prints the metrics. The whole config is
// checked (plugins, frames, keys) before anything runs. Ctrl-C ends the run early with a flushed
// log and the summary of what ran.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/core/try.hpp"
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/ocp/standard_costs.hpp"
#include "ffmpc/solver/solver.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "run.hpp"

namespace ffmpc::app {
namespace {

struct RunOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  std::string progress;
};

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
}

}  // namespace

Result<RunOutcome> run_experiment(const Session& session, const std::filesystem::path& config,
                                  const std::string& out, const experiment::RunControl& control) {
  RunOutcome outcome;
  outcome.experiment =
      FFMPC_TRY(experiment::Experiment::from_config(session.config.root(), session.registry));
  outcome.folder = FFMPC_TRY(create_run_folder(out, config, session.config));
  outcome.log =
      FFMPC_TRY(experiment::RunLog::create(outcome.folder, outcome.experiment->nq(),
                                           outcome.experiment->nv(), outcome.experiment->nv()));
  if (outcome.experiment->log_settings().plans) {
    FFMPC_TRY(outcome.log->log_plans(outcome.experiment->controller()));
  }
  outcome.summary = FFMPC_TRY(outcome.experiment->run(*outcome.log, control));
  outcome.summary_path = outcome.folder / "summary.json";
  if (auto s =
          write_json(outcome.summary_path,
                     experiment::summary_json(outcome.summary, outcome.experiment->plant_side()));
      !s) {
    return std::unexpected(std::move(s.error()));
  }
  return outcome;
}

namespace {

int run_run(const RunOptions& options) {
  auto session = open_checked_session(options.config, options.overrides);
  if (!session) return session.error();
  Progress progress(options.progress, "run");
  experiment::RunControl control;
  control.stop = &stop_flag();
  control.progress = [&progress](double t, double duration) {
    progress.update(duration > 0 ? t / duration : 1.0,
                    fmt::format("{:.2f} / {:.2f} s", t, duration));
  };
  Result<RunOutcome> outcome;
  {
    const InterruptGuard guard;
    outcome = run_experiment(*session, options.config, options.out, control);
  }
  progress.finish();
  if (!outcome) return report(outcome.error());
  const experiment::Experiment& e = *outcome->experiment;
  const experiment::RunSummary& s = outcome->summary;
  const experiment::MetricsSettings& metrics = e.plant_side().metrics;
  std::string text;
  if (!s.completed) {
    text += fmt::format("interrupted at t = {:.3f} s of {:.3f} s; the files hold what ran\n",
                        s.t_end, s.duration);
  }
  text += fmt::format(
      "{} (seed {}), {:.3f} s simulated, real-time factor {:.2f}\n"
      "  E_P        {:9.3f} mm   position error (x, y), t >= {:g} s\n"
      "  E_lambda   {:9.3f} N    force error\n"
      "  lambda_max {:9.3f} N    max force\n"
      "  t_break    {:9.3f} %    cycles out of contact\n"
      "  E_tau      {:9.4f} N m  torque tracking error\n"
      "  solver     {} plans, {:.2f} iterations on average (max {}), {} converged, "
      "solve {:.3f} ms mean, {:.3f} ms max\n"
      "files:\n  {}\n  {}\n{}  {}\n",
      e.formulation_name(), e.seed(), s.t_end, s.real_time_factor, s.metrics.position_error_mm,
      metrics.start, s.metrics.force_error_n, s.metrics.force_max_n, s.metrics.break_pct,
      s.metrics.torque_error_nm, s.solver.plans, s.solver.mean_iterations, s.solver.max_iterations,
      s.solver.converged, s.solver.mean_solve_ms, s.solver.max_solve_ms,
      outcome->log->log_path().string(), outcome->log->timing_path().string(),
      outcome->log->plans_path().empty()
          ? ""
          : fmt::format("  {}\n", outcome->log->plans_path().string()),
      outcome->summary_path.string());
  if (metrics.period > 0.0) {
    const experiment::PeriodStats st = experiment::period_stats(s.metrics.periods);
    text += fmt::format(
        "  per period ({} of {:g} s): E_P {:.3f} ± {:.3f} mm, E_lambda {:.3f} ± {:.3f} N\n",
        s.metrics.periods.size(), metrics.period, st.position_mean_mm, st.position_std_mm,
        st.force_mean_n, st.force_std_n);
  }
  if (const auto& p = s.metrics.pushes) {
    text += fmt::format(
        "  pushes: E_P {:.3f} / {:.3f} / {:.3f} mm, E_lambda {:.3f} / {:.3f} / {:.3f} N "
        "(during / {:g} s after / clear)\n",
        p->during.position_error_mm, p->after.position_error_mm, p->clear.position_error_mm,
        p->during.force_error_n, p->after.force_error_n, p->clear.force_error_n,
        metrics.push_window);
  }
  if (s.metrics.cycles == 0) {
    text += fmt::format("(no metrics: the run ended before t = {:g} s)\n", metrics.start);
  }
  text += experiment::safety_text(s);
  text += experiment::plans_text(s);
  print(text);
  return s.completed && !experiment::safety_failure(s) && !experiment::plan_failure(s.plans) ? 0
                                                                                             : 1;
}

void add_run_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run", "Run one closed-loop experiment: log.csv, timing.csv, summary.json, metrics");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  add_out_option(*cmd, options->out);
  add_progress_option(*cmd, options->progress);
  cmd->callback([&ctx, options] { ctx.exit_code = run_run(*options); });
}

const CommandRegistration registration{30, add_run_command};

// The standard cost terms of framework/ocp and solvers of framework/solver, unless another
// built-in registration added them.
const BuiltinsRegistration standard_costs{[](plugin::Registry& registry) {
  if (!registry.contains("cost", "joint_configuration")) ocp::register_standard_costs(registry);
  if (!registry.contains("solver", "sqp")) solver::register_standard_solvers(registry);
}};

// `ffmpc check` and every command that opens a checked session build the experiment (without
// running it), so that a missing plugin, an unknown frame or a bad value is refused up front.
const ValidatorRegistration validator{
    ConfigValidator{"the experiment",
                    {"robot", "controller", "cost", "task", "plant", "metrics", "log"},
                    [](const ConfigView& root, const plugin::Registry& registry) -> Status {
                      // A config of another kind (a study, a transport setup without a controller)
                      // is not ours.
                      if (!root.has("controller") && !root.has("robot")) return {};
                      auto e = experiment::Experiment::from_config(root, registry);
                      if (!e) return std::unexpected(std::move(e.error()));
                      return {};
                    }}};

}  // namespace
}  // namespace ffmpc::app
