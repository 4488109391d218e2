// `ffmpc study CONFIG [--out DIR] [--set key=value ...] [--threads N] [--keep-logs]`: a study
// (section VI-C's randomized study is configs/study.toml). Every run of [study] (variants x sweep
// points x pid x seeds x tilts) is one closed-loop experiment, run on a pool of threads; a
// failing run is reported and the study goes on. Writes into a new result folder (an existing
// one is refused) study.toml, snapshot.json and configs/ before any run (what the runs are built
// from: each config is read once, when the study is expanded), runs/<run>/summary.json and
// study.json as each run finishes (atomically: a study killed at any point leaves a study.json
// of the runs finished so far), and tables.md at the end.
//
// `--set study.*` changes the study config; any other `--set` applies to every run's config
// (e.g. `--set plant.duration=3.5`), after the study's own overrides.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "commands.hpp"
#include "ffmpc/core/atomic_file.hpp"
#include "ffmpc/experiment/study.hpp"
#include "interrupt.hpp"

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

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

// The progress bar on a terminal.
std::function<void(std::size_t, std::size_t, std::size_t)> progress_bar(
    std::chrono::steady_clock::time_point started) {
  return [started](std::size_t done, std::size_t total, std::size_t failed) {
    constexpr int width = 40;
    const double f = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const int filled = static_cast<int>(f * width);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double eta =
        done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    const std::string bar =
        fmt::format("\r[{}{}] {}/{} runs, {} failed, {:.0f} s elapsed, ~{:.0f} s left ",
                    std::string(filled, '#'), std::string(width - filled, ' '), done, total, failed,
                    elapsed, eta);
    std::fwrite(bar.data(), 1, bar.size(), stderr);
    std::fflush(stderr);
  };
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
  std::optional<experiment::PaperTables> paper;
  if (!plan->paper_tables.empty()) {
    auto read = experiment::read_paper_tables(plan->paper_tables);
    if (!read) return report(std::move(read.error()).note("while reading study.paper_tables"));
    paper = std::move(*read);
  }

  // Each variant is opened once, from its snapshot as its first run will be configured (its
  // overrides may choose plugins), and checked at every sweep point with that session's plugins,
  // so that a bad config, override or sweep value is refused before anything runs; a variant's
  // session's Registry serves its runs.
  std::map<std::size_t, Session> sessions;
  std::set<std::string> checked_rows;
  for (const experiment::StudyRun& run : *runs) {
    if (!checked_rows.insert(run.row()).second) continue;
    auto config = run.snapshot->load(plan->overrides_of(run, run_overrides));
    if (!config) return report(plan->locate(std::move(config.error())));
    const auto located = [&](Error e) { return plan->locate(std::move(e)); };
    if (auto known = sessions.find(run.variant); known != sessions.end()) {
      std::vector<Error> errors = validate(*config, known->second.registry);
      int code = 0;
      for (Error& e : errors) code = std::max(code, report(located(std::move(e))));
      if (!errors.empty()) return code;
      continue;
    }
    auto s = open_checked_session(std::move(*config), located);
    if (!s) return s.error();
    sessions.emplace(run.variant, std::move(*s));
  }

  const fs::path out = output_directory(options.out, options.config);
  std::error_code ec;
  if (fs::exists(out, ec)) {
    // Its runs/ would mix with the new ones, its study.json describe both.
    return report(
        Error(ErrorKind::invalid_argument,
              fmt::format("the result folder '{}' exists: give a new --out folder", out.string())));
  }
  if (auto s = create_result_folder(out, "runs"); !s) return report(s.error());
  // What every run is built from, written before any runs: the study is reproducible.
  if (auto s = write_file_atomically(out / "study.toml", session->config.to_toml()); !s) {
    return report(s.error());
  }
  if (auto s = experiment::write_study_snapshot(out, *runs, *plan, run_overrides); !s) {
    return report(s.error());
  }

  int threads = options.threads > 0 ? options.threads : plan->threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  threads =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), runs->size()));
  experiment::StudyInfo info;
  info.config = options.config;
  info.threads = threads;
  info.overrides = plan->overrides;
  info.overrides.insert(info.overrides.end(), run_overrides.begin(), run_overrides.end());
  info.planned = runs->size();
  info.paper = paper ? &*paper : nullptr;
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };

  // study.json of the runs finished so far, in the order of the runs, rewritten as each ends.
  std::vector<experiment::RunOutcome> finished;
  Status written;
  const auto write_results = [&](std::span<const experiment::RunOutcome> outcomes) {
    info.wall_seconds = elapsed();
    return write_file_atomically(
        out / "study.json",
        experiment::study_json(info, experiment::compute_tables(outcomes), outcomes));
  };

  experiment::StudyOptions study;
  study.threads = threads;
  study.run_directory = out / "runs";
  study.keep_logs = options.keep_logs;
  study.run_overrides = run_overrides;
  study.stop = &stop_flag();
  study.finished = [&](const experiment::RunOutcome& outcome) {
    const auto at = std::upper_bound(
        finished.begin(), finished.end(), outcome.run.index,
        [](std::size_t index, const experiment::RunOutcome& o) { return index < o.run.index; });
    finished.insert(at, outcome);
    // The first failure is kept: the study goes on, and the end reports it.
    if (auto s = write_results(finished); !s && written) written = std::move(s);
  };
  const bool tty = isatty(STDERR_FILENO) == 1;
  if (tty) study.progress = progress_bar(started);
  print(fmt::format("{} runs on {} threads -> {}\n", runs->size(), threads, out.string()));

  std::vector<experiment::RunOutcome> outcomes;
  {
    const InterruptGuard guard;  // SIGINT and SIGTERM: no new run starts, running ones end early
    outcomes = experiment::run_study(
        *runs, *plan,
        [&sessions](const experiment::StudyRun& run) -> const plugin::Registry& {
          return sessions.at(run.variant).registry;
        },
        study);
  }
  if (tty) std::fputs("\n", stderr);

  if (!written) return report(written.error());
  if (auto s = write_results(outcomes); !s) return report(s.error());
  const experiment::StudyTables tables = experiment::compute_tables(outcomes);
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
