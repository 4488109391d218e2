#pragma once
// Studies: named variants (a config plus overrides) crossed with sweeps over any config keys,
// the low-level torque PID, seeds and table tilts, as independent closed-loop runs (one
// Experiment each), then per-row statistics in the manner of the paper's Tables II-IV (section
// VI-C), beside the paper's own when the study names a file of them.
//
//   [study]
//   configs = ["polishing_classical.toml", ...]   # shorthand: each a variant named after its file
//   pid = [true, false]                           # plant.pid.enabled
//   seeds = [19, 71, ...]                         # plant.seed
//   tilts_deg = [6, 4, ...]                       # plant.table.tilt_deg
//   set = ["plant.table.damping=100.0"]           # `--set`-style overrides of every run
//   threads = 0                                   # 0: std::thread::hardware_concurrency()
//   paper_tables = "paper_tables.toml"            # optional: the published numbers to compare
//
//   [[study.variant]]                             # a named config plus its own overrides
//   name = "force_feedback_tuned"                 # its table rows and run folders
//   config = "polishing_force_feedback.toml"      # relative to the study config's folder
//   set = ["cost.6.weight=0.03"]                  # after study.set
//
//   [study.sweep]                                 # crossed with everything else
//   "controller.horizon" = [1, 5, 10]             # any config key: a list of TOML values
//
// A table row is one (variant, sweep point); a run is one row x pid x seed x tilt, in
// <out>/runs/<run name>/. The study reads each config file once, when it is expanded (a
// ConfigSnapshot): every run is built from that text, so that editing or merging a config while
// a study runs changes none of its runs; write_study_snapshot() records the expanded study.
//
// Statistics follow the reference's numpy analysis: mean and population standard deviation
// (ddof = 0) over the runs of a row and setting; lambda_max and t_break are maxima over the runs.
// Table IV's changes pair the runs of one seed and tilt (without minus with the PID).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/experiment/metrics.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::experiment {

struct StudyRun;

// A named config plus overrides: the unit a study compares.
struct StudyVariant {
  std::string name;
  std::filesystem::path config;        // resolved against the study config's folder
  std::vector<std::string> overrides;  // its `set`, applied after study.set
  SourcePosition position;             // where it was declared
  SourcePosition set_position;         // where its `set` was written
};

// One key of [study.sweep] and its values, each as TOML text.
struct SweepKey {
  std::string key;
  std::vector<std::string> values;
  SourcePosition position;
};

struct StudyPlan {
  std::vector<StudyVariant> variants;  // study.configs first, then [[study.variant]], in order
  std::vector<bool> pid;
  std::vector<std::int64_t> seeds;
  std::vector<double> tilts_deg;
  std::vector<std::string> overrides;  // study.set
  std::vector<SweepKey> sweep;         // [study.sweep], by key name
  int threads = 0;                     // 0: hardware concurrency
  std::filesystem::path paper_tables;  // study.paper_tables, resolved; empty: none
  SourcePosition set_position;         // where study.set was written

  // study.set, then the variant's set.
  [[nodiscard]] std::vector<std::string> overrides_of(const StudyVariant& variant) const;
  // Every override of one run, in the order applied: overrides_of(its variant), its sweep
  // point, `extra` (the command line's `--set`), then run.overrides() (pid, seed, tilt).
  [[nodiscard]] std::vector<std::string> overrides_of(const StudyRun& run,
                                                      std::span<const std::string> extra) const;
  // `error` with a note of where the study wrote the override it names, when it comes from
  // study.set, a variant's set or study.sweep (an override's own position is the
  // `--set <assignment>` it is applied as, e.g. for an unknown key it adds); otherwise `error`
  // unchanged.
  [[nodiscard]] Error locate(Error error) const;
};

// Reads and checks [study] of `root` (every config file must exist).
[[nodiscard]] Result<StudyPlan> read_study(const ConfigView& root);
// The declaration of [study]'s keys.
[[nodiscard]] KeyList study_keys();

// A variant's config as read once, when the study was expanded.
struct ConfigSnapshot {
  std::filesystem::path file;  // where it was read; error positions and relative paths refer to it
  std::string text;
  std::string formulation;  // controller.formulation, after study.set and the variant's set
  // robot.urdf (after those overrides) as read with the config: the runs parse this text.
  multibody::FileTexts files;

  // The text parsed as if loaded from `file`, with `overrides` applied (nothing read yet).
  [[nodiscard]] Result<Config> load(std::span<const std::string> overrides) const;
  // FNV-1a (64 bits) of the text, 16 hex digits: tells whether the file still holds it.
  [[nodiscard]] std::string hash() const;
  [[nodiscard]] static std::string hash(std::string_view text);
};

struct StudyRun {
  std::size_t index = 0;
  std::size_t variant = 0;  // index into StudyPlan::variants
  std::string variant_name;
  std::filesystem::path config;
  std::string formulation;         // controller.formulation of the variant
  std::vector<std::string> sweep;  // its sweep point as `key=value` assignments; empty: none
  bool pid = true;
  std::int64_t seed = 0;
  double tilt_deg = 0.0;
  // What the run is built from (shared by the runs of one variant); run_study refuses a run
  // without one.
  std::shared_ptr<const ConfigSnapshot> snapshot;

  // Its table row: "force_feedback", or "force_feedback controller.horizon=10" in a sweep.
  [[nodiscard]] std::string row() const;
  // "force_feedback-pid-s19-t+4", "force_feedback-controller.horizon=10-pid-s19-t+4": its
  // folder name (brackets, quotes and spaces of sweep values dropped, '/' as '_').
  [[nodiscard]] std::string name() const;
  // plant.pid.enabled, plant.seed and plant.table.tilt_deg as `--set` assignments.
  [[nodiscard]] std::vector<std::string> overrides() const;
};

// variants x sweep points x pid x seeds x tilts, in that order. Reads each config file once,
// checks that the overrides of every variant and sweep point apply, and refuses two runs that
// would share a folder.
[[nodiscard]] Result<std::vector<StudyRun>> expand_study(const StudyPlan& plan);

// Where a planned study comes from, recorded in its snapshot.json.
struct StudyOrigin {
  std::string config;                // the study config as given (tables.md's title)
  std::string version;               // the ffmpc that planned it: only the same one runs it
  std::filesystem::path executable;  // that ffmpc (absolute), for the runs' command lines
};

// Records the expanded study in `dir`, before it runs: configs/<file name> holds each config's
// text as snapshot, robots/ each variant's URDF, paper_tables.toml the study's paper_tables,
// snapshot.json a "plan" header (format, ffmpc version, the plan's id: hash() of the text below
// the header), the study (its config as given, study.set, `extra`: the command line's --set,
// threads), each config's file (absolute), copy and hash(), each variant's config copy,
// formulation and set, and every run's name, variant, config copy, sweep point, pid, seed, tilt,
// overrides in the order applied and command line; commands.txt the command lines, one a line.
// Together this is all the study's runs are built from (the meshes the URDFs name are read by
// each run, and paths inside a config resolve against its original file, which snapshot.json
// records absolute).
[[nodiscard]] Status write_study_snapshot(const std::filesystem::path& dir,
                                          std::span<const StudyRun> runs, const StudyPlan& plan,
                                          std::span<const std::string> extra,
                                          const StudyOrigin& origin);

// The command line that runs one planned run on any host that sees `dir` (absolute paths):
// `<executable> study --run <name> <dir>`.
[[nodiscard]] std::string run_command(const StudyOrigin& origin, const std::filesystem::path& dir,
                                      const StudyRun& run);

// A study as planned into a folder, read back from its snapshot.json: what `--shard`, `--run`,
// `--merge` and `--resume` run and merge.
struct PlannedStudy {
  std::filesystem::path dir;
  std::string id;      // the plan's id; every run folder's summary.json carries it
  std::string config;  // the study config as given
  StudyPlan plan;      // variants, study.set, threads and paper_tables (the copy in `dir`)
  std::vector<std::string> extra;  // the command line's --set, applied to every run
  std::vector<StudyRun> runs;      // each with its snapshot, read from `dir`
  [[nodiscard]] std::filesystem::path run_directory() const { return dir / "runs"; }
};

// Reads the plan in `dir`; refuses a folder without one, a plan of another ffmpc `version`, a
// snapshot.json or config copy whose hash differs from the planned one (edited by hand), naming
// the file and the entry.
[[nodiscard]] Result<PlannedStudy> read_planned_study(const std::filesystem::path& dir,
                                                      std::string_view version);

struct RunOutcome {
  StudyRun run;
  bool ok = false;    // built and ran to the end; metrics valid
  std::string error;  // why not, when !ok
  Metrics metrics;
  double wall_seconds = 0.0;
  int plans = 0;
  int converged_plans = 0;
};

// A run's outcome from its summary: not ok when the run stopped early, or when `ffmpc run`
// would exit 1 for it (safety_failure, plan_failure). Its verdict is recorded in the run's
// summary.json ("study"), which read_run_outcome() reads back.
[[nodiscard]] RunOutcome outcome_from_summary(const StudyRun& run, const RunSummary& summary,
                                              double wall_seconds);

// The one path from a run's files to its record in study.json and tables.md (a one-machine
// study, --merge and --resume all take it): <runs>/<name>/summary.json, or failed.json for a run
// that failed before it had a summary; a run with neither is "not run". An error (not an
// outcome) when a file there belongs to another study than `id`, or to another run.
[[nodiscard]] Result<RunOutcome> read_run_outcome(const StudyRun& run,
                                                  const std::filesystem::path& runs,
                                                  std::string_view id);
// The same from the text of one of those files (`file` names it in errors).
[[nodiscard]] Result<RunOutcome> run_outcome_from_json(const StudyRun& run, std::string_view text,
                                                       const std::string& file,
                                                       std::string_view id);

struct StudyOptions {
  int threads = 0;                         // 0: hardware concurrency
  std::filesystem::path run_directory;     // each run writes <dir>/<name>/summary.json; empty: none
  bool keep_logs = false;                  // keep each run's log.csv and timing.csv
  std::vector<std::string> run_overrides;  // applied after the study's, before the run's own
  std::string study_id;  // written into each run's summary.json (PlannedStudy::id)
  const std::atomic<bool>* stop = nullptr;  // no new run starts once set; running ones end early
  std::function<void(std::size_t done, std::size_t total, std::size_t failed)> progress;
  // Called with each outcome as its run finishes, one call at a time (e.g. to write study.json).
  std::function<void(const RunOutcome& finished)> finished;
};

// The Registry for a run's variant (the caller loads its plugins, which the variant's overrides
// may choose); called once per variant, with its first run.
using RegistryFor = std::function<const plugin::Registry&(const StudyRun& run)>;

// Runs every run on a pool of std::threads; a failing run is reported in its outcome, never
// aborts the others. Outcomes are in the order of `runs`.
[[nodiscard]] std::vector<RunOutcome> run_study(std::span<const StudyRun> runs,
                                                const StudyPlan& plan,
                                                const RegistryFor& registry_for,
                                                const StudyOptions& options);

struct Stat {
  double mean = 0.0;
  double std = 0.0;  // population (ddof = 0)
};

// One cell group of Table II/III: a row (variant, sweep point) in one setting.
struct ControllerStats {
  std::size_t runs = 0;      // successful runs the statistics are over
  std::size_t failed = 0;    // runs of this row and setting that failed
  Stat position_mm;          // E_P
  Stat force_n;              // E_lambda
  Stat torque_nm;            // E_tau
  double force_max_n = 0.0;  // lambda_max, max over runs
  double break_pct = 0.0;    // t_break, max over runs
};

// Table IV: without minus with the PID, over the (seed, tilt) pairs where both runs succeeded.
struct ControllerDelta {
  std::size_t pairs = 0;
  Stat force_n;
  Stat torque_nm;
};

// What a table row is: a variant at a sweep point.
struct StudyRow {
  std::string variant;
  std::string formulation;
  std::vector<std::string> sweep;  // `key=value` assignments
};

struct StudyTables {
  std::vector<std::string> rows;  // StudyRun::row(), in the order of the runs
  std::map<std::string, StudyRow> row_info;
  std::map<std::string, ControllerStats> with_pid, without_pid;
  std::map<std::string, ControllerDelta> table_iv;
};

[[nodiscard]] Stat mean_std(std::span<const double> values);
[[nodiscard]] StudyTables compute_tables(std::span<const RunOutcome> outcomes);

// Published numbers to print beside a study's (study.paper_tables), keyed by formulation: a
// row is compared with the entry of its variant's formulation. A statistic the file does not
// give is NaN.
struct PaperCell {
  Stat position_mm, force_n, torque_nm;
  double force_max_n = 0.0, break_pct = 0.0;
};
struct PaperDelta {
  Stat force_n, torque_nm;
};
struct PaperTables {
  std::string title;        // "the paper's Tables II-IV"
  std::int64_t runs = 0;    // runs per cell
  std::string torque_note;  // where its E_tau comes from, when it gives one
  std::map<std::string, PaperCell> with_pid, without_pid;
  std::map<std::string, PaperDelta> table_iv;
};
[[nodiscard]] Result<PaperTables> read_paper_tables(const std::filesystem::path& file);
// The declaration of a paper-tables file's keys.
[[nodiscard]] KeyList paper_tables_keys();

struct StudyInfo {
  std::string config;  // the study config as given
  double wall_seconds = 0.0;
  int threads = 0;
  std::vector<std::string> overrides;  // every override applied to the runs (study.set + --set)
  std::size_t planned = 0;             // runs of the whole study; 0: as many as the outcomes
  const PaperTables* paper = nullptr;  // printed beside ours; none: ours only
};

// study.json: {"study": ..., "rows": [...], "tables": {"with_pid", "without_pid", "table_iv"},
// "runs": [...]}; `outcomes` may be the runs finished so far.
[[nodiscard]] std::string study_json(const StudyInfo& info, const StudyTables& tables,
                                     std::span<const RunOutcome> outcomes);
// tables.md: ours beside the paper's Tables II-IV, and E_lambda, E_P per tilt.
[[nodiscard]] std::string tables_markdown(const StudyInfo& info, const StudyTables& tables,
                                          std::span<const RunOutcome> outcomes);

}  // namespace ffmpc::experiment
