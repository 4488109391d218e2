// `ffmpc study CONFIG [--out DIR] [--set key=value ...] [--threads N] [--keep-logs]`: a study
// (section VI-C's randomized study is configs/study.toml). Every run of [study] (variants x sweep
// points x pid x seeds x tilts) is one closed-loop experiment, run on a pool of threads; a
// failing run is reported and the study goes on. Plans the study into a new result folder (an
// existing one is refused) before any run: study.toml, snapshot.json, configs/ and commands.txt
// (what the runs are built from: each config is read once, when the study is expanded); then
// runs it, each run writing runs/<run>/summary.json (its record; study.json is rewritten from
// the records as each run finishes, atomically), and merges the records into study.json and
// tables.md at the end.
//
// The same in pieces, across machines that share the folder (docs/studies.md):
//   ffmpc study CONFIG --plan DIR     plans only
//   ffmpc study --shard I/N DIR       runs the runs i with i % N == I (disjoint folders)
//   ffmpc study --run NAME DIR        runs one run (commands.txt has one such line per run)
//   ffmpc study --merge DIR           study.json and tables.md from the runs' records
//   ffmpc study --resume DIR          runs the missing and failed runs, then merges
//
// `--set study.*` changes the study config; any other `--set` applies to every run's config
// (e.g. `--set plant.duration=3.5`), after the study's own overrides.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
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
#include "progress.hpp"
#include "study.hpp"

namespace ffmpc::app {
namespace {

namespace fs = std::filesystem;

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

Error bad_argument(std::string message) {
  return Error(ErrorKind::invalid_argument, std::move(message));
}

// The progress of a study: runs done, failed, elapsed and left.
std::function<void(std::size_t, std::size_t, std::size_t)> study_progress(
    Progress& progress, std::chrono::steady_clock::time_point started) {
  return [&progress, started](std::size_t done, std::size_t total, std::size_t failed) {
    const double f = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double eta =
        done > 0 ? elapsed * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    progress.update(f, fmt::format("{}/{} runs, {} failed, {:.0f} s elapsed, ~{:.0f} s left", done,
                                   total, failed, elapsed, eta));
  };
}

double seconds_since(std::chrono::steady_clock::time_point started) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

// Each variant is opened once, from its snapshot as its first run will be configured (its
// overrides may choose plugins), and checked at every sweep point with that session's plugins,
// so that a bad config, override or sweep value is refused before anything runs; a variant's
// session's Registry serves its runs. The exit code of the first error otherwise.
std::expected<std::map<std::size_t, Session>, int> open_variant_sessions(
    const experiment::StudyPlan& plan, std::span<const experiment::StudyRun> runs,
    std::span<const std::string> extra) {
  std::map<std::size_t, Session> sessions;
  std::set<std::string> checked_rows;
  for (const experiment::StudyRun& run : runs) {
    if (!checked_rows.insert(run.row()).second) continue;
    auto config = run.snapshot->load(plan.overrides_of(run, extra));
    if (!config) return std::unexpected(report(plan.locate(std::move(config.error()))));
    const auto located = [&](Error e) { return plan.locate(std::move(e)); };
    if (auto known = sessions.find(run.variant); known != sessions.end()) {
      std::vector<Error> errors = validate(*config, known->second.registry);
      int code = 0;
      for (Error& e : errors) code = std::max(code, report(located(std::move(e))));
      if (!errors.empty()) return std::unexpected(code);
      continue;
    }
    auto s = open_checked_session(std::move(*config), located);
    if (!s) return std::unexpected(s.error());
    sessions.emplace(run.variant, std::move(*s));
  }
  return sessions;
}

// Expands the study of `options.config` and plans it into the new folder `out`.
int plan_study(const StudyOptions& options, const fs::path& out) {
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
  if (!plan->paper_tables.empty()) {
    if (auto read = experiment::read_paper_tables(plan->paper_tables); !read) {
      return report(std::move(read.error()).note("while reading study.paper_tables"));
    }
  }
  if (auto sessions = open_variant_sessions(*plan, *runs, run_overrides); !sessions) {
    return sessions.error();
  }
  std::error_code ec;
  if (fs::exists(out, ec)) {
    // Its runs/ would mix with the new ones, its study.json describe both.
    return report(bad_argument(
        fmt::format("the result folder '{}' exists: give a new --out folder", out.string())));
  }
  if (auto s = create_result_folder(out, "runs"); !s) return report(s.error());
  // What every run is built from, written before any runs: the study is reproducible.
  if (auto s = write_file_atomically(out / "study.toml", session->config.to_toml()); !s) {
    return report(s.error());
  }
  experiment::StudyOrigin origin;
  origin.config = options.config;
  origin.version = FFMPC_VERSION;
  origin.executable = fs::read_symlink("/proc/self/exe", ec);
  if (ec) origin.executable = "ffmpc";  // then the one on each host's PATH
  if (auto s = experiment::write_study_snapshot(out, *runs, *plan, run_overrides, origin); !s) {
    return report(s.error());
  }
  return 0;
}

Result<experiment::PlannedStudy> read_plan(const std::string& dir) {
  return experiment::read_planned_study(fs::path(dir), FFMPC_VERSION);
}

// The records of `runs` as they are in their folders; an error for a folder of another study.
Result<std::vector<experiment::RunOutcome>> read_records(
    const experiment::PlannedStudy& planned, std::span<const experiment::StudyRun> runs) {
  std::vector<experiment::RunOutcome> out;
  for (const experiment::StudyRun& run : runs) {
    auto o = experiment::read_run_outcome(run, planned.run_directory(), planned.id);
    if (!o) return std::unexpected(std::move(o.error()));
    out.push_back(std::move(*o));
  }
  return out;
}

experiment::StudyInfo study_info(const experiment::PlannedStudy& planned,
                                 const experiment::PaperTables* paper) {
  experiment::StudyInfo info;
  info.config = planned.config;
  info.threads = 0;
  info.overrides = planned.plan.overrides;
  info.overrides.insert(info.overrides.end(), planned.extra.begin(), planned.extra.end());
  info.planned = planned.runs.size();
  info.paper = paper;
  return info;
}

// Runs `runs` of `planned` into its run folders. With `incremental`, rewrites study.json from
// the records of the runs finished so far as each one ends. Returns the exit code of an error
// that stopped it (bad input, study.json not written), 0 otherwise: failed runs are records.
int run_planned(const experiment::PlannedStudy& planned, std::span<const experiment::StudyRun> runs,
                const StudyOptions& options, bool incremental) {
  if (runs.empty()) return 0;
  // A folder of another study is refused before anything is overwritten.
  if (auto records = read_records(planned, runs); !records) return report(records.error());
  auto sessions = open_variant_sessions(planned.plan, runs, planned.extra);
  if (!sessions) return sessions.error();

  int threads = options.threads > 0 ? options.threads : planned.plan.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), runs.size()));
  experiment::StudyInfo info = study_info(planned, nullptr);
  info.threads = threads;
  const auto started = std::chrono::steady_clock::now();

  std::vector<experiment::RunOutcome> finished;
  Status written;
  experiment::StudyOptions study;
  study.threads = threads;
  study.run_directory = planned.run_directory();
  study.keep_logs = options.keep_logs;
  study.run_overrides = planned.extra;
  study.study_id = planned.id;
  study.stop = &stop_flag();
  if (incremental) {
    study.finished = [&](const experiment::RunOutcome& outcome) {
      const auto at = std::upper_bound(
          finished.begin(), finished.end(), outcome.run.index,
          [](std::size_t index, const experiment::RunOutcome& o) { return index < o.run.index; });
      finished.insert(at, outcome);
      info.wall_seconds = seconds_since(started);
      auto s = write_file_atomically(
          planned.dir / "study.json",
          experiment::study_json(info, experiment::compute_tables(finished), finished));
      // The first failure is kept: the study goes on, and the end reports it.
      if (!s && written) written = std::move(s);
    };
  }
  Progress progress(options.progress, "study");
  study.progress = study_progress(progress, started);
  print(fmt::format("{} runs on {} threads -> {}\n", runs.size(), threads, planned.dir.string()));
  {
    const InterruptGuard guard;  // SIGINT and SIGTERM: no new run starts, running ones end early
    const auto outcomes = experiment::run_study(
        runs, planned.plan,
        [&sessions](const experiment::StudyRun& run) -> const plugin::Registry& {
          return sessions->at(run.variant).registry;
        },
        study);
    progress.finish();
    for (const experiment::RunOutcome& o : outcomes) {
      if (!o.ok) report_message(fmt::format("failed: {}: {}", o.run.name(), o.error));
    }
  }
  if (!written) return report(written.error());
  return 0;
}

// study.json and tables.md from every run's record; the exit code: 1 when a run is missing or
// failed (listed on stderr and in tables.md), 2 for a folder of another study.
int merge_planned(const experiment::PlannedStudy& planned, double wall_seconds, int threads) {
  std::optional<experiment::PaperTables> paper;
  if (!planned.plan.paper_tables.empty()) {
    auto read = experiment::read_paper_tables(planned.plan.paper_tables);
    if (!read) return report(std::move(read.error()).note("while reading study.paper_tables"));
    paper = std::move(*read);
  }
  auto outcomes = read_records(planned, planned.runs);
  if (!outcomes) return report(outcomes.error());
  experiment::StudyInfo info = study_info(planned, paper ? &*paper : nullptr);
  info.threads = threads;
  info.wall_seconds = wall_seconds;
  const experiment::StudyTables tables = experiment::compute_tables(*outcomes);
  if (auto s = write_file_atomically(planned.dir / "study.json",
                                     experiment::study_json(info, tables, *outcomes));
      !s) {
    return report(s.error());
  }
  const std::string markdown = experiment::tables_markdown(info, tables, *outcomes);
  if (auto s = write_file_atomically(planned.dir / "tables.md", markdown); !s) {
    return report(s.error());
  }
  std::size_t failed = 0;
  for (const experiment::RunOutcome& o : *outcomes) {
    if (o.ok) continue;
    ++failed;
    report_message(fmt::format("failed: {}: {}", o.run.name(), o.error));
  }
  print(markdown);
  print(fmt::format("\n{} runs, {} failed; files:\n  {}\n  {}\n  {}\n", outcomes->size(), failed,
                    (planned.dir / "study.json").string(), (planned.dir / "tables.md").string(),
                    (planned.dir / "snapshot.json").string()));
  // Failed runs do not stop the study, but a script must see them.
  return failed == 0 ? 0 : 1;
}

// "I/N" with 0 <= I < N.
Result<std::pair<std::size_t, std::size_t>> parse_shard(const std::string& text) {
  const auto invalid = [&](std::string_view why) {
    return std::unexpected(
        bad_argument(fmt::format("--shard '{}': {} (I/N with 0 <= I < N, e.g. 0/3)", text, why)));
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return invalid("no '/'");
  std::size_t i = 0, n = 0;
  const auto number = [](std::string_view s, std::size_t& v) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && end == s.data() + s.size() && !s.empty();
  };
  if (!number(std::string_view(text).substr(0, slash), i) ||
      !number(std::string_view(text).substr(slash + 1), n)) {
    return invalid("not two whole numbers");
  }
  if (n == 0) return invalid("N is 0");
  if (i >= n)
    return invalid(fmt::format("I must be below N: the shards are 0/{} to {}/{}", n, n - 1, n));
  return std::pair{i, n};
}

}  // namespace

int run_study_command(const StudyOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const int modes = (options.config.empty() ? 0 : 1) + (options.shard.empty() ? 0 : 1) +
                    (options.run.empty() ? 0 : 1) + (options.merge.empty() ? 0 : 1) +
                    (options.resume.empty() ? 0 : 1);
  if (modes != 1 || (!options.plan.empty() && options.config.empty())) {
    return report(bad_argument(
        "give one of: CONFIG (with --out or --plan), --shard I/N DIR, --run NAME DIR, --merge DIR, "
        "--resume DIR"));
  }
  if (options.config.empty() && (!options.overrides.empty() || !options.out.empty())) {
    return report(bad_argument(
        "--set and --out belong to the plan (CONFIG): a planned study runs as planned"));
  }

  if (!options.config.empty()) {
    if (!options.plan.empty() && !options.out.empty()) {
      return report(bad_argument("give --plan DIR or --out DIR, not both"));
    }
    const fs::path out = options.plan.empty() ? output_directory(options.out, options.config)
                                              : fs::path(options.plan);
    if (const int code = plan_study(options, out); code != 0) return code;
    auto planned = read_plan(out.string());
    if (!planned) return report(planned.error());
    if (!options.plan.empty()) {
      print(fmt::format("{} runs planned in {}; their command lines: {}\n", planned->runs.size(),
                        out.string(), (out / "commands.txt").string()));
      return 0;
    }
    const int threads = options.threads > 0 ? options.threads : planned->plan.threads;
    if (const int code = run_planned(*planned, planned->runs, options, true); code != 0) {
      return code;
    }
    return merge_planned(*planned, seconds_since(started), threads);
  }

  const std::string& dir = !options.shard.empty()   ? options.shard[1]
                           : !options.run.empty()   ? options.run[1]
                           : !options.merge.empty() ? options.merge
                                                    : options.resume;
  auto planned = read_plan(dir);
  if (!planned) return report(planned.error());
  if (!options.merge.empty()) return merge_planned(*planned, seconds_since(started), 0);

  std::vector<experiment::StudyRun> selected;
  if (!options.shard.empty()) {
    auto shard = parse_shard(options.shard[0]);
    if (!shard) return report(shard.error());
    for (const experiment::StudyRun& run : planned->runs) {
      if (run.index % shard->second == shard->first) selected.push_back(run);
    }
  } else if (!options.run.empty()) {
    for (const experiment::StudyRun& run : planned->runs) {
      if (run.name() == options.run[0]) selected.push_back(run);
    }
    if (selected.empty()) {
      return report(
          bad_argument(fmt::format("the study in '{}' has no run '{}' (its runs: {})", dir,
                                   options.run[0], (fs::path(dir) / "commands.txt").string())));
    }
  } else {
    auto records = read_records(*planned, planned->runs);
    if (!records) return report(records.error());
    for (const experiment::RunOutcome& o : *records) {
      if (!o.ok) selected.push_back(o.run);
    }
    print(fmt::format("{} of {} runs to run again\n", selected.size(), planned->runs.size()));
  }
  if (const int code = run_planned(*planned, selected, options, false); code != 0) return code;
  if (!options.resume.empty()) {
    return merge_planned(*planned, seconds_since(started), options.threads);
  }
  // A shard's failed runs are results, which --merge lists: the shard itself succeeded.
  return 0;
}

namespace {

void add_study_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "study", "Run the randomized study of [study] in parallel: study.json, tables.md");
  cmd->add_option("CONFIG", options->config,
                  "Study config (TOML): a file or the name of a shipped one, e.g. study")
      ->transform(config_validator());
  add_set_option(*cmd, options->overrides);
  add_out_option(*cmd, options->out);
  cmd->add_option("--threads", options->threads,
                  "Worker threads (default: study.threads, else all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--keep-logs", options->keep_logs, "Keep each run's log.csv and timing.csv");
  add_progress_option(*cmd, options->progress);
  cmd->add_option("--plan", options->plan,
                  "Plan the study of CONFIG into DIR (snapshot, commands.txt); run nothing")
      ->type_name("DIR");
  cmd->add_option("--shard", options->shard, "Run the planned runs i with i % N == I")
      ->expected(2)
      ->type_name("I/N DIR");
  cmd->add_option("--run", options->run, "Run one planned run (a line of DIR/commands.txt)")
      ->expected(2)
      ->type_name("NAME DIR");
  cmd->add_option("--merge", options->merge,
                  "study.json and tables.md from the run folders of the planned study in DIR")
      ->type_name("DIR");
  cmd->add_option("--resume", options->resume,
                  "Run the missing and failed runs of the planned study in DIR, then merge")
      ->type_name("DIR");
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
