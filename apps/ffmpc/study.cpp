// `ffmpc study CONFIG [--out DIR] [--set key=value ...] [--threads N] [--keep-logs]`: the
// randomized polishing study of section VI-C. Every run of [study] (configs x pid x seeds x
// tilts) is one closed-loop experiment, run on a pool of threads; a failing run is reported and
// the study goes on. Writes study.json (Tables II-IV and every run's metrics), tables.md (ours
// beside the paper's) and runs/<run>/summary.json into the result folder, and before any run
// study.toml, snapshot.json and configs/ (what the runs are built from: each config is read once,
// when the study is expanded, so that editing a config while the study runs changes nothing).
//
// `--set study.*` changes the study config; any other `--set` applies to every run's config
// (e.g. `--set plant.duration=3.5`), after the study's own `set` list.
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <thread>

#include "commands.hpp"
#include "ffmpc/core/atomic_file.hpp"
#include "ffmpc/experiment/study.hpp"

namespace ffmpc::app {
namespace {

namespace fs = std::filesystem;

struct StudyOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  int threads = 0;
  bool keep_logs = false;
};

std::atomic<bool> study_stop{false};

extern "C" void on_study_interrupt(int /*signal*/) {
  study_stop.store(true);
}

class StudyInterruptGuard {
 public:
  StudyInterruptGuard() {
    study_stop.store(false);
    struct sigaction action {};
    action.sa_handler = on_study_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
  }
  StudyInterruptGuard(const StudyInterruptGuard&) = delete;
  StudyInterruptGuard& operator=(const StudyInterruptGuard&) = delete;
  ~StudyInterruptGuard() { sigaction(SIGINT, &previous_, nullptr); }

 private:
  struct sigaction previous_ {};
};

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

int run_study_command(const StudyOptions& options) {
  std::vector<std::string> study_overrides, run_overrides;
  for (const std::string& o : options.overrides) {
    (o.starts_with("study.") ? study_overrides : run_overrides).push_back(o);
  }
  auto session = open_checked_session(options.config, study_overrides);
  if (!session) return session.error();
  auto plan = experiment::read_study(session->config.root());
  if (!plan) return report(plan.error());
  auto runs = experiment::expand_study(*plan);
  if (!runs) return report(runs.error());

  // Each config is opened and checked once, from its snapshot as its first run will be
  // configured, so that a bad config or override is refused before anything runs; its
  // session's Registry serves its runs.
  std::vector<std::string> all_overrides = plan->overrides;
  all_overrides.insert(all_overrides.end(), run_overrides.begin(), run_overrides.end());
  std::map<fs::path, Session> sessions;
  for (const experiment::StudyRun& run : *runs) {
    if (sessions.contains(run.config)) continue;
    auto config = run.snapshot->load(plan->overrides_of(run, run_overrides));
    if (!config) return report(plan->locate(std::move(config.error())));
    auto s = open_checked_session(std::move(*config),
                                  [&](Error e) { return plan->locate(std::move(e)); });
    if (!s) return s.error();
    sessions.emplace(run.config, std::move(*s));
  }

  const fs::path out = output_directory(options.out, options.config);
  if (auto s = create_result_folder(out, "runs"); !s) return report(s.error());
  // What every run is built from, written before any runs: the study is reproducible.
  if (auto s = write_file_atomically(out / "study.toml", session->config.to_toml()); !s) {
    return report(s.error());
  }
  if (auto s = experiment::write_study_snapshot(out, *runs, *plan, run_overrides); !s) {
    return report(s.error());
  }

  experiment::StudyOptions study;
  study.threads = options.threads;
  study.run_directory = out / "runs";
  study.keep_logs = options.keep_logs;
  study.run_overrides = run_overrides;
  study.stop = &study_stop;
  const bool tty = isatty(STDERR_FILENO) == 1;
  const auto started = std::chrono::steady_clock::now();
  if (tty) {
    study.progress = [started](std::size_t done, std::size_t total, std::size_t failed) {
      constexpr int width = 40;
      const double f = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
      const int filled = static_cast<int>(f * width);
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      const double eta =
          done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
      const std::string bar =
          fmt::format("\r[{}{}] {}/{} runs, {} failed, {:.0f} s elapsed, ~{:.0f} s left ",
                      std::string(filled, '#'), std::string(width - filled, ' '), done, total,
                      failed, elapsed, eta);
      std::fwrite(bar.data(), 1, bar.size(), stderr);
      std::fflush(stderr);
    };
  }
  int threads = options.threads > 0 ? options.threads : plan->threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  print(fmt::format("{} runs on {} threads -> {}\n", runs->size(),
                    std::min<std::size_t>(static_cast<std::size_t>(threads), runs->size()),
                    out.string()));
  study.threads = threads;

  std::vector<experiment::RunOutcome> outcomes;
  {
    const StudyInterruptGuard guard;
    outcomes = experiment::run_study(
        *runs, *plan,
        [&sessions](const fs::path& config) -> const plugin::Registry& {
          return sessions.at(config).registry;
        },
        study);
  }
  if (tty) std::fputs("\n", stderr);

  experiment::StudyInfo info;
  info.config = options.config;
  info.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  info.threads =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), runs->size()));
  info.overrides = all_overrides;
  const experiment::StudyTables tables = experiment::compute_tables(outcomes);
  if (auto s =
          write_file_atomically(out / "study.json", experiment::study_json(info, tables, outcomes));
      !s) {
    return report(s.error());
  }
  const std::string markdown = experiment::tables_markdown(info, tables, outcomes);
  if (auto s = write_file_atomically(out / "tables.md", markdown); !s) return report(s.error());

  std::size_t failed = 0;
  for (const experiment::RunOutcome& o : outcomes) {
    if (o.ok) continue;
    ++failed;
    std::fputs(fmt::format("failed: {}: {}\n", o.run.name(), o.error).c_str(), stderr);
  }
  print(markdown);
  print(fmt::format("\n{} runs, {} failed, {:.1f} s; files:\n  {}\n  {}\n  {}\n", outcomes.size(),
                    failed, info.wall_seconds, (out / "study.json").string(),
                    (out / "tables.md").string(), (out / "snapshot.json").string()));
  // Failed runs do not stop the study, but a script must see them.
  return failed == 0 ? 0 : 1;
}

void add_study_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "study", "Run the randomized study of [study] in parallel: study.json, tables.md");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  add_out_option(*cmd, options->out);
  cmd->add_option("--threads", options->threads,
                  "Worker threads (default: study.threads, else all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--keep-logs", options->keep_logs, "Keep each run's log.csv and timing.csv");
  cmd->callback([&ctx, options] { ctx.exit_code = run_study_command(*options); });
}

const CommandRegistration registration{40, add_study_command};

const ValidatorRegistration validator{
    ConfigValidator{"the study",
                    {"study"},
                    [](const ConfigView& root, const plugin::Registry& /*registry*/) -> Status {
                      if (!root.has("study")) return {};
                      auto plan = experiment::read_study(root);
                      if (!plan) return std::unexpected(std::move(plan.error()));
                      return {};
                    }}};

}  // namespace
}  // namespace ffmpc::app
