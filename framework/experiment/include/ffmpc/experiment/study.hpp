#pragma once
// The randomized polishing study of section VI-C: every config of [study] configs, with and
// without the low-level torque PID, for every seed and table tilt, as independent closed-loop
// runs (one Experiment each), then the paper's Tables II-IV computed from the runs.
//
//   [study]
//   configs = ["polishing_classical.toml", ...]   # relative to the study config's folder
//   pid = [true, false]                           # plant.pid.enabled
//   seeds = [19, 71, ...]                         # plant.seed
//   tilts_deg = [6, 4, ...]                       # plant.table.tilt_deg
//   set = ["plant.table.damping=100.0"]           # `--set`-style overrides of every run
//   set_for.force_feedback = ["cost.6.weight=0.03"]  # overrides of one formulation's runs
//   threads = 0                                   # 0: std::thread::hardware_concurrency()
//
// The study reads each config file once, when it is expanded (a ConfigSnapshot): every run is
// built from that text, so that editing or merging a config while a study runs changes none of
// its runs; write_study_snapshot() records the expanded study in its result folder.
//
// Statistics follow the reference's numpy analysis: mean and population standard deviation
// (ddof = 0) over the runs of a controller and setting; lambda_max and t_break are maxima over
// the runs. Table IV's changes pair the runs of one seed and tilt (without minus with the PID).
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
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/experiment/metrics.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::experiment {

struct StudyRun;

struct StudyPlan {
  std::vector<std::filesystem::path> configs;  // resolved against the study config's folder
  std::vector<bool> pid;
  std::vector<std::int64_t> seeds;
  std::vector<double> tilts_deg;
  std::vector<std::string> overrides;  // study.set
  // study.set_for.<formulation>: overrides of that formulation's runs only, after study.set
  // (e.g. tuned weights, whose `cost.N` indices differ between the configs).
  std::map<std::string, std::vector<std::string>> overrides_for;
  int threads = 0;  // 0: hardware concurrency
  // Where study.set and each study.set_for list were written: an override that does not apply
  // to a config is reported there.
  SourcePosition set_position;
  std::map<std::string, SourcePosition> set_for_positions;

  // study.set, then study.set_for.<formulation>.
  [[nodiscard]] std::vector<std::string> overrides_of(std::string_view formulation) const;
  // Every override of one run, in the order applied: overrides_of(run.formulation), then
  // `extra` (the command line's `--set`), then run.overrides() (pid, seed, tilt).
  [[nodiscard]] std::vector<std::string> overrides_of(const StudyRun& run,
                                                      std::span<const std::string> extra) const;
  // `error` with a note of where the study wrote the override it names, when it comes from one
  // of study.set or study.set_for (an override's own position is the `--set <assignment>` it is
  // applied as, e.g. for an unknown key it adds); otherwise `error` unchanged.
  [[nodiscard]] Error locate(Error error) const;
};

// Reads and checks [study] of `root` (every config file must exist).
[[nodiscard]] Result<StudyPlan> read_study(const ConfigView& root);

// A config of study.configs as read once, when the study was expanded.
struct ConfigSnapshot {
  std::filesystem::path file;  // where it was read; error positions and relative paths refer to it
  std::string text;
  std::string formulation;  // controller.formulation, after study.set
  // robot.urdf (after study.set) as read with the config: the runs parse this text, not the file.
  multibody::FileTexts files;

  // The text parsed as if loaded from `file`, with `overrides` applied (nothing read yet).
  [[nodiscard]] Result<Config> load(std::span<const std::string> overrides) const;
  // FNV-1a (64 bits) of the text, 16 hex digits: tells whether the file still holds it.
  [[nodiscard]] std::string hash() const;
  [[nodiscard]] static std::string hash(std::string_view text);
};

struct StudyRun {
  std::size_t index = 0;
  std::filesystem::path config;
  std::string formulation;  // controller.formulation of the config
  bool pid = true;
  std::int64_t seed = 0;
  double tilt_deg = 0.0;
  // What the run is built from (shared by the runs of one config); run_study refuses a run
  // without one.
  std::shared_ptr<const ConfigSnapshot> snapshot;

  // "force_feedback-pid-s19-t+4": the run's folder name.
  [[nodiscard]] std::string name() const;
  // plant.pid.enabled, plant.seed and plant.table.tilt_deg as `--set` assignments.
  [[nodiscard]] std::vector<std::string> overrides() const;
};

// configs x pid x seeds x tilts, in that order. Reads each config file once (its snapshot) and
// checks that its study.set and study.set_for overrides apply.
[[nodiscard]] Result<std::vector<StudyRun>> expand_study(const StudyPlan& plan);

// Records the expanded study in `dir`, before it runs: configs/<file name> holds each config's
// text as snapshot, and snapshot.json each config's file (absolute), copy, formulation and
// hash(), and every run's name, config copy and overrides in the order applied (`extra`: the
// command line's). Together with the study config, this is all the study's runs were built
// from (the URDFs and meshes they name are read by each run).
[[nodiscard]] Status write_study_snapshot(const std::filesystem::path& dir,
                                          std::span<const StudyRun> runs, const StudyPlan& plan,
                                          std::span<const std::string> extra);

struct RunOutcome {
  StudyRun run;
  bool ok = false;    // built and ran to the end; metrics valid
  std::string error;  // why not, when !ok
  Metrics metrics;
  double wall_seconds = 0.0;
  int plans = 0;
  int converged_plans = 0;
};

struct StudyOptions {
  int threads = 0;                         // 0: hardware concurrency
  std::filesystem::path run_directory;     // each run writes <dir>/<name>/summary.json; empty: none
  bool keep_logs = false;                  // keep each run's log.csv and timing.csv
  std::vector<std::string> run_overrides;  // applied after study.set, before the run's own
  const std::atomic<bool>* stop = nullptr;  // no new run starts once set; running ones end early
  std::function<void(std::size_t done, std::size_t total, std::size_t failed)> progress;
};

// The Registry for a config (the caller loads its plugins); called once per distinct config.
using RegistryFor = std::function<const plugin::Registry&(const std::filesystem::path& config)>;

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

// One cell group of Table II/III: a controller in one setting.
struct ControllerStats {
  std::size_t runs = 0;      // successful runs the statistics are over
  std::size_t failed = 0;    // runs of this controller and setting that failed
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

struct StudyTables {
  std::vector<std::string> formulations;  // classical, torque_feedback, force_feedback, others
  std::map<std::string, ControllerStats> with_pid, without_pid;
  std::map<std::string, ControllerDelta> table_iv;
};

[[nodiscard]] Stat mean_std(std::span<const double> values);
[[nodiscard]] StudyTables compute_tables(std::span<const RunOutcome> outcomes);

struct StudyInfo {
  std::string config;  // the study config as given
  double wall_seconds = 0.0;
  int threads = 0;
  std::vector<std::string> overrides;  // every override applied to the runs (study.set + --set)
};

// study.json: {"study": ..., "tables": {"with_pid", "without_pid", "table_iv"}, "runs": [...]}.
[[nodiscard]] std::string study_json(const StudyInfo& info, const StudyTables& tables,
                                     std::span<const RunOutcome> outcomes);
// tables.md: ours beside the paper's Tables II-IV, and E_lambda, E_P per tilt.
[[nodiscard]] std::string tables_markdown(const StudyInfo& info, const StudyTables& tables,
                                          std::span<const RunOutcome> outcomes);

}  // namespace ffmpc::experiment
