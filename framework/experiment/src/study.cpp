#include "ffmpc/experiment/study.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

#include "ffmpc/core/atomic_file.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/experiment/run_log.hpp"

namespace ffmpc::experiment {
namespace {

namespace fs = std::filesystem;

// The three formulations in the paper's column order; others follow in the order met.
constexpr std::array<std::string_view, 3> paper_order = {"classical", "torque_feedback",
                                                         "force_feedback"};

std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  std::string out;
  append_number(out, value);
  return out;
}

std::string stat_json(const Stat& s) {
  return fmt::format("{{\"mean\": {}, \"std\": {}}}", number(s.mean), number(s.std));
}

std::string tilt_text(double tilt) {
  // "+4", "-2.5", "0": short and sign-explicit, for folder names.
  std::string out;
  append_number(out, tilt);
  return tilt > 0 ? "+" + out : out;
}

}  // namespace

Result<StudyPlan> read_study(const ConfigView& root) {
  auto study = root.table("study");
  if (!study) return std::unexpected(std::move(study.error()));
  StudyPlan plan;
  auto configs = study->get_strings("configs");
  if (!configs) return std::unexpected(std::move(configs.error()));
  if (configs->empty()) return std::unexpected(study->error("configs", "names no config"));
  for (const std::string& name : *configs) {
    fs::path path(name);
    if (path.is_relative()) path = study->directory() / path;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      return std::unexpected(
          study->error("configs", fmt::format("names '{}', which is not a file", path.string()),
                       ErrorKind::not_found));
    }
    plan.configs.push_back(path.lexically_normal());
  }
  auto pid = study->get_bools("pid");
  if (!pid) return std::unexpected(std::move(pid.error()));
  plan.pid = *pid;
  auto seeds = study->get_ints("seeds", non_negative());
  if (!seeds) return std::unexpected(std::move(seeds.error()));
  plan.seeds = *seeds;
  auto tilts = study->get_doubles("tilts_deg", in(-45.0, 45.0));
  if (!tilts) return std::unexpected(std::move(tilts.error()));
  plan.tilts_deg = *tilts;
  for (const auto& [key, empty] :
       {std::pair{"pid", plan.pid.empty()}, std::pair{"seeds", plan.seeds.empty()},
        std::pair{"tilts_deg", plan.tilts_deg.empty()}}) {
    if (empty) return std::unexpected(study->error(key, "is empty: the study has no run"));
  }
  auto overrides = study->get_strings("set", {});
  if (!overrides) return std::unexpected(std::move(overrides.error()));
  plan.overrides = *overrides;
  plan.set_position = study->position("set");
  auto set_for = study->optional_table("set_for");
  if (!set_for) return std::unexpected(std::move(set_for.error()));
  if (*set_for) {
    for (const std::string& formulation : (*set_for)->keys()) {
      auto list = (*set_for)->get_strings(formulation);
      if (!list) return std::unexpected(std::move(list.error()));
      plan.overrides_for[formulation] = std::move(*list);
      plan.set_for_positions[formulation] = (*set_for)->position(formulation);
    }
  }
  auto threads = study->get_int("threads", 0, in(0, 1024));
  if (!threads) return std::unexpected(std::move(threads.error()));
  plan.threads = static_cast<int>(*threads);
  return plan;
}

std::vector<std::string> StudyPlan::overrides_of(std::string_view formulation) const {
  std::vector<std::string> out = overrides;
  if (const auto it = overrides_for.find(std::string(formulation)); it != overrides_for.end()) {
    out.insert(out.end(), it->second.begin(), it->second.end());
  }
  return out;
}

Error StudyPlan::locate(Error error) const {
  constexpr std::string_view set_prefix = "--set ";
  if (error.context().empty() || !error.context().front().file.starts_with(set_prefix)) {
    return error;
  }
  const std::string assignment = error.context().front().file.substr(set_prefix.size());
  const auto written = [&](const SourcePosition& p, std::string_view list) {
    std::string where = p.file;
    if (p.line > 0) where += fmt::format(":{}:{}", p.line, p.column);
    return fmt::format("'{}' is an entry of {} in {}", assignment, list, where);
  };
  if (std::find(overrides.begin(), overrides.end(), assignment) != overrides.end()) {
    return std::move(error).note(written(set_position, "study.set"));
  }
  for (const auto& [formulation, list] : overrides_for) {
    if (std::find(list.begin(), list.end(), assignment) == list.end()) continue;
    const auto p = set_for_positions.find(formulation);
    return std::move(error).note(
        written(p == set_for_positions.end() ? SourcePosition{} : p->second,
                "study.set_for." + formulation));
  }
  return error;
}

std::string StudyRun::name() const {
  return fmt::format("{}-{}-s{}-t{}", formulation, pid ? "pid" : "nopid", seed,
                     tilt_text(tilt_deg));
}

std::vector<std::string> StudyRun::overrides() const {
  std::string tilt;
  append_number(tilt, tilt_deg);
  if (tilt.find_first_of(".e") == std::string::npos) tilt += ".0";  // a TOML float
  return {fmt::format("plant.pid.enabled={}", pid ? "true" : "false"),
          fmt::format("plant.seed={}", seed), fmt::format("plant.table.tilt_deg={}", tilt)};
}

std::vector<std::string> StudyPlan::overrides_of(const StudyRun& run,
                                                 std::span<const std::string> extra) const {
  std::vector<std::string> out = overrides_of(run.formulation);
  out.insert(out.end(), extra.begin(), extra.end());
  for (std::string& o : run.overrides()) out.push_back(std::move(o));
  return out;
}

Result<Config> ConfigSnapshot::load(std::span<const std::string> overrides) const {
  auto config = Config::parse(text, file.string());
  if (!config) return std::unexpected(std::move(config.error()));
  if (auto s = config->apply_overrides(overrides); !s) return std::unexpected(std::move(s.error()));
  return config;
}

std::string ConfigSnapshot::hash() const {
  return hash(text);
}

std::string ConfigSnapshot::hash(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", h);
}

namespace {

// An override of the study's that does not apply to `config`, reported where the study wrote it.
Error study_override_error(Error error, const SourcePosition& where, const std::string& key,
                           const fs::path& config) {
  return std::move(error)
      .at(where.file, where.line, where.column)
      .key(key)
      .note(fmt::format("while applying {} to '{}'", key, config.string()));
}

// The whole of `file`, or nothing if it cannot be read.
std::optional<std::string> read_whole(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) return std::nullopt;
  return std::move(text).str();
}

// Reads `file` once, and its controller.formulation after study.set (which may change it).
Result<ConfigSnapshot> read_snapshot(const fs::path& file, const StudyPlan& plan) {
  ConfigSnapshot snapshot;
  snapshot.file = file;
  auto text = read_whole(file);
  if (!text) {
    return std::unexpected(Error(ErrorKind::io, "cannot read the config").at(file.string()));
  }
  snapshot.text = std::move(*text);
  // A parse of its own: overrides must precede any read, and set_for follows from this one.
  auto config = snapshot.load({});
  if (!config) return std::unexpected(std::move(config.error()));
  if (auto s = config->apply_overrides(plan.overrides); !s) {
    return std::unexpected(
        study_override_error(std::move(s.error()), plan.set_position, "study.set", file));
  }
  auto controller = config->root().table("controller");
  if (!controller) return std::unexpected(std::move(controller.error()));
  auto formulation = controller->get_string("formulation");
  if (!formulation) return std::unexpected(std::move(formulation.error()));
  snapshot.formulation = std::move(*formulation);
  // The URDF too, so that every run builds the same robot. A missing or bad robot.urdf is left to
  // the run's own checks, which say where it was written.
  if (auto robot = config->root().table("robot")) {
    if (auto urdf = robot->get_existing_path("urdf")) {
      if (auto xml = read_whole(*urdf)) {
        snapshot.files[fs::absolute(*urdf).lexically_normal()] = std::move(*xml);
      }
    }
  }
  return snapshot;
}

}  // namespace

Result<std::vector<StudyRun>> expand_study(const StudyPlan& plan) {
  std::vector<StudyRun> runs;
  std::vector<std::string> formulations;
  for (const fs::path& config : plan.configs) {
    auto read = read_snapshot(config, plan);
    if (!read) return std::unexpected(std::move(read.error()));
    const auto snapshot = std::make_shared<const ConfigSnapshot>(std::move(*read));
    const std::string& formulation = snapshot->formulation;
    formulations.push_back(formulation);
    if (plan.overrides_for.contains(formulation)) {
      // Its study.set_for overrides must apply too (e.g. its `cost.N` exists); the text parses
      // and study.set applies (read_snapshot).
      if (auto checked = snapshot->load(plan.overrides_of(formulation)); !checked) {
        const auto where = plan.set_for_positions.find(formulation);
        return std::unexpected(study_override_error(
            std::move(checked.error()),
            where == plan.set_for_positions.end() ? SourcePosition{} : where->second,
            "study.set_for." + formulation, config));
      }
    }
    for (const bool pid : plan.pid) {
      for (const std::int64_t seed : plan.seeds) {
        for (const double tilt : plan.tilts_deg) {
          runs.push_back(StudyRun{runs.size(), config, formulation, pid, seed, tilt, snapshot});
        }
      }
    }
  }
  for (const auto& [formulation, list] : plan.overrides_for) {
    if (std::find(formulations.begin(), formulations.end(), formulation) == formulations.end()) {
      return fail(ErrorKind::invalid_argument,
                  fmt::format("study.set_for.{}: no config of study.configs has that "
                              "formulation{}",
                              formulation, did_you_mean(formulation, formulations)));
    }
  }
  return runs;
}

Status write_study_snapshot(const fs::path& dir, std::span<const StudyRun> runs,
                            const StudyPlan& plan, std::span<const std::string> extra) {
  std::error_code ec;
  fs::create_directories(dir / "configs", ec);
  if (ec) {
    return fail(ErrorKind::io,
                fmt::format("cannot create '{}': {}", (dir / "configs").string(), ec.message()));
  }
  // Each snapshot once, under its file name (prefixed by its number when two files share one).
  std::map<const ConfigSnapshot*, std::string> copies;
  std::set<std::string> names;
  std::map<fs::path, std::string> file_copies;  // a URDF that several configs name: one copy
  std::set<std::string> file_names;
  std::string configs_json;
  for (const StudyRun& run : runs) {
    if (run.snapshot == nullptr) {
      return fail(ErrorKind::invalid_argument,
                  fmt::format("study run {} has no config snapshot", run.name()));
    }
    if (copies.contains(run.snapshot.get())) continue;
    std::string name = run.snapshot->file.filename().string();
    if (names.contains(name)) name = fmt::format("{}-{}", copies.size() + 1, name);
    names.insert(name);
    const std::string copy = "configs/" + name;
    copies[run.snapshot.get()] = copy;
    if (auto s = write_file_atomically(dir / copy, run.snapshot->text); !s) return s;
    // Its URDF beside it (robots/, same naming), as the runs read it.
    std::string files_json;
    for (const auto& [path, text] : run.snapshot->files) {
      auto [known, added] = file_copies.try_emplace(path);
      if (added) {
        std::string file_name = path.filename().string();
        if (file_names.contains(file_name)) {
          file_name = fmt::format("{}-{}", file_copies.size(), file_name);
        }
        file_names.insert(file_name);
        known->second = "robots/" + file_name;
        fs::create_directories(dir / "robots", ec);
        if (auto s = write_file_atomically(dir / known->second, text); !s) return s;
      }
      const std::string& file_copy = known->second;
      files_json +=
          fmt::format("{}{{\"file\": {}, \"copy\": {}, \"bytes\": {}, \"fnv1a64\": {}}}",
                      files_json.empty() ? "" : ", ", json_string(path.string()),
                      json_string(file_copy), text.size(), json_string(ConfigSnapshot::hash(text)));
    }
    configs_json += fmt::format(
        "{}\n    {{\"file\": {}, \"copy\": {}, \"formulation\": {}, \"bytes\": {}, "
        "\"fnv1a64\": {}, \"files\": [{}]}}",
        configs_json.empty() ? "" : ",", json_string(fs::absolute(run.snapshot->file).string()),
        json_string(copy), json_string(run.snapshot->formulation), run.snapshot->text.size(),
        json_string(run.snapshot->hash()), files_json);
  }
  std::string out = "{\n  \"configs\": [" + configs_json + "\n  ],\n  \"runs\": [";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::string overrides;
    for (const std::string& o : plan.overrides_of(runs[i], extra)) {
      overrides += (overrides.empty() ? "" : ", ") + json_string(o);
    }
    out += fmt::format("{}\n    {{\"name\": {}, \"config\": {}, \"overrides\": [{}]}}",
                       i > 0 ? "," : "", json_string(runs[i].name()),
                       json_string(copies.at(runs[i].snapshot.get())), overrides);
  }
  out += "\n  ]\n}\n";
  return write_file_atomically(dir / "snapshot.json", out);
}

namespace {

// One run from its config's snapshot: overrides, build (all keys checked), run, summary.
RunOutcome run_one(const StudyRun& run, const StudyPlan& plan, const plugin::Registry& registry,
                   const StudyOptions& options) {
  RunOutcome outcome;
  outcome.run = run;
  const auto started = std::chrono::steady_clock::now();
  const auto fail_with = [&](const Error& e) {
    outcome.ok = false;
    outcome.error = e.to_string();
    outcome.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return outcome;
  };
  if (run.snapshot == nullptr) {
    return fail_with(Error(ErrorKind::invalid_argument,
                           "the run has no config snapshot (runs come from expand_study)"));
  }
  auto config = run.snapshot->load(plan.overrides_of(run, options.run_overrides));
  if (!config) return fail_with(config.error());
  auto experiment = Experiment::from_config(config->root(), registry, &run.snapshot->files);
  if (!experiment) return fail_with(experiment.error());
  if (auto s = config->check_unknown_keys(); !s) return fail_with(s.error());

  // Each run logs into its own folder (or a scratch one): the log is the runner's output and
  // is dropped unless asked for; summary.json stays.
  fs::path dir =
      options.run_directory.empty()
          ? fs::temp_directory_path() / fmt::format("ffmpc-study-{}-{}", ::getpid(), run.index)
          : options.run_directory / run.name();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return fail_with(
        Error(ErrorKind::io, fmt::format("cannot create '{}': {}", dir.string(), ec.message())));
  }
  Result<RunSummary> summary;
  {
    auto log = RunLog::create(dir, (*experiment)->nq(), (*experiment)->nv(), (*experiment)->nv());
    if (!log) return fail_with(log.error());
    RunControl control;
    control.stop = options.stop;
    summary = (*experiment)->run(*log, control);
    if (summary && !options.keep_logs) {
      fs::remove(log->log_path(), ec);
      fs::remove(log->timing_path(), ec);
    }
  }
  if (!summary) return fail_with(summary.error());
  if (options.run_directory.empty()) {
    fs::remove_all(dir, ec);
  } else if (auto s =
                 summary_json(*summary, (*experiment)->plant_side()).write(dir / "summary.json");
             !s) {
    return fail_with(s.error());
  }
  if (!summary->completed) {
    return fail_with(Error(ErrorKind::runtime, fmt::format("stopped at t = {:.3f} s of {:.3f} s",
                                                           summary->t_end, summary->duration)));
  }
  outcome.ok = true;
  outcome.metrics = summary->metrics;
  outcome.plans = summary->solver.plans;
  outcome.converged_plans = summary->solver.converged;
  outcome.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return outcome;
}

}  // namespace

std::vector<RunOutcome> run_study(std::span<const StudyRun> runs, const StudyPlan& plan,
                                  const RegistryFor& registry_for, const StudyOptions& options) {
  std::vector<RunOutcome> outcomes(runs.size());
  // Registries are looked up up front (plugin loading is not for concurrent threads); the runs
  // then only read them.
  std::map<fs::path, const plugin::Registry*> registries;
  for (const StudyRun& run : runs) {
    if (!registries.contains(run.config)) registries[run.config] = &registry_for(run.config);
  }
  int threads = options.threads > 0 ? options.threads : plan.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  threads = std::min<int>(threads, static_cast<int>(std::max<std::size_t>(1, runs.size())));

  std::atomic<std::size_t> next{0};
  std::mutex mutex;  // guards done, failed and the progress callback
  std::size_t done = 0, failed = 0;
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      RunOutcome outcome;
      if (options.stop != nullptr && options.stop->load()) {
        outcome.run = runs[i];
        outcome.error = "not run: the study was interrupted";
      } else {
        try {
          outcome = run_one(runs[i], plan, *registries.at(runs[i].config), options);
        } catch (const std::exception& e) {  // a bug in one run must not end the study
          outcome.run = runs[i];
          outcome.ok = false;
          outcome.error = fmt::format("exception: {}", e.what());
        }
      }
      const bool ok = outcome.ok;
      outcomes[i] = std::move(outcome);
      const std::lock_guard lock(mutex);
      ++done;
      if (!ok) ++failed;
      if (options.progress) options.progress(done, runs.size(), failed);
    }
  };
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  pool.clear();  // joins
  return outcomes;
}

Stat mean_std(std::span<const double> values) {
  Stat s;
  if (values.empty()) {
    s.mean = s.std = std::nan("");
    return s;
  }
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  double sq = 0.0;
  for (const double v : values) sq += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(sq / static_cast<double>(values.size()));
  return s;
}

StudyTables compute_tables(std::span<const RunOutcome> outcomes) {
  StudyTables tables;
  for (const std::string_view name : paper_order) {
    const bool present = std::any_of(outcomes.begin(), outcomes.end(), [&](const RunOutcome& o) {
      return o.run.formulation == name;
    });
    if (present) tables.formulations.emplace_back(name);
  }
  for (const RunOutcome& o : outcomes) {
    if (std::find(tables.formulations.begin(), tables.formulations.end(), o.run.formulation) ==
        tables.formulations.end()) {
      tables.formulations.push_back(o.run.formulation);
    }
  }
  for (const std::string& f : tables.formulations) {
    for (const bool pid : {true, false}) {
      std::vector<double> position, force, torque;
      ControllerStats stats;
      bool any = false;
      for (const RunOutcome& o : outcomes) {
        if (o.run.formulation != f || o.run.pid != pid) continue;
        any = true;
        if (!o.ok) {
          ++stats.failed;
          continue;
        }
        position.push_back(o.metrics.position_error_mm);
        force.push_back(o.metrics.force_error_n);
        torque.push_back(o.metrics.torque_error_nm);
        stats.force_max_n = std::max(stats.force_max_n, o.metrics.force_max_n);
        stats.break_pct = std::max(stats.break_pct, o.metrics.break_pct);
      }
      if (!any) continue;
      stats.runs = position.size();
      stats.position_mm = mean_std(position);
      stats.force_n = mean_std(force);
      stats.torque_nm = mean_std(torque);
      if (stats.runs == 0) stats.force_max_n = stats.break_pct = std::nan("");
      (pid ? tables.with_pid : tables.without_pid)[f] = stats;
    }
    // Table IV: pair the runs of one (seed, tilt) across the two settings.
    std::map<std::tuple<std::int64_t, double>, const RunOutcome*> with;
    for (const RunOutcome& o : outcomes) {
      if (o.run.formulation == f && o.run.pid && o.ok) with[{o.run.seed, o.run.tilt_deg}] = &o;
    }
    std::vector<double> d_force, d_torque;
    for (const RunOutcome& o : outcomes) {
      if (o.run.formulation != f || o.run.pid || !o.ok) continue;
      const auto it = with.find({o.run.seed, o.run.tilt_deg});
      if (it == with.end()) continue;
      d_force.push_back(o.metrics.force_error_n - it->second->metrics.force_error_n);
      d_torque.push_back(o.metrics.torque_error_nm - it->second->metrics.torque_error_nm);
    }
    if (tables.with_pid.contains(f) && tables.without_pid.contains(f)) {
      ControllerDelta delta;
      delta.pairs = d_force.size();
      delta.force_n = mean_std(d_force);
      delta.torque_nm = mean_std(d_torque);
      tables.table_iv[f] = delta;
    }
  }
  return tables;
}

namespace {

std::string setting_json(const StudyTables& tables, const std::map<std::string, ControllerStats>& m,
                         const std::string& indent) {
  std::string out = "{";
  bool first = true;
  for (const std::string& f : tables.formulations) {
    const auto it = m.find(f);
    if (it == m.end()) continue;
    const ControllerStats& s = it->second;
    out += fmt::format(
        "{}\n{}  {}: {{\"runs\": {}, \"failed\": {}, \"E_P_mm\": {}, \"E_lambda_N\": {}, "
        "\"E_tau_Nm\": {}, \"lambda_max_N\": {}, \"t_break_pct\": {}}}",
        first ? "" : ",", indent, json_string(f), s.runs, s.failed, stat_json(s.position_mm),
        stat_json(s.force_n), stat_json(s.torque_nm), number(s.force_max_n), number(s.break_pct));
    first = false;
  }
  return out + "\n" + indent + "}";
}

}  // namespace

std::string study_json(const StudyInfo& info, const StudyTables& tables,
                       std::span<const RunOutcome> outcomes) {
  std::size_t failed = 0;
  for (const RunOutcome& o : outcomes) failed += o.ok ? 0 : 1;
  std::string overrides = "[";
  for (std::size_t i = 0; i < info.overrides.size(); ++i) {
    overrides += (i > 0 ? ", " : "") + json_string(info.overrides[i]);
  }
  overrides += "]";
  std::string out = "{\n";
  out += fmt::format(
      "  \"study\": {{\"config\": {}, \"runs\": {}, \"failed\": {}, \"threads\": {}, "
      "\"wall_seconds\": {}, \"overrides\": {}}},\n",
      json_string(info.config), outcomes.size(), failed, info.threads, number(info.wall_seconds),
      overrides);
  out += "  \"tables\": {\n";
  out += "    \"with_pid\": " + setting_json(tables, tables.with_pid, "    ") + ",\n";
  out += "    \"without_pid\": " + setting_json(tables, tables.without_pid, "    ") + ",\n";
  out += "    \"table_iv\": {";
  bool first = true;
  for (const std::string& f : tables.formulations) {
    const auto it = tables.table_iv.find(f);
    if (it == tables.table_iv.end()) continue;
    out += fmt::format("{}\n      {}: {{\"pairs\": {}, \"dE_lambda_N\": {}, \"dE_tau_Nm\": {}}}",
                       first ? "" : ",", json_string(f), it->second.pairs,
                       stat_json(it->second.force_n), stat_json(it->second.torque_nm));
    first = false;
  }
  out += "\n    }\n  },\n  \"runs\": [";
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const RunOutcome& o = outcomes[i];
    const Metrics& m = o.metrics;
    const auto metric = [&](double v) { return o.ok ? number(v) : std::string("null"); };
    out += fmt::format(
        "{}\n    {{\"name\": {}, \"formulation\": {}, \"config\": {}, \"pid\": {}, "
        "\"seed\": {}, \"tilt_deg\": {}, \"ok\": {}, \"E_P_mm\": {}, \"E_lambda_N\": {}, "
        "\"lambda_max_N\": {}, \"t_break_pct\": {}, \"E_tau_Nm\": {}, \"plans\": {}, "
        "\"converged_plans\": {}, \"wall_seconds\": {}, \"error\": {}}}",
        i > 0 ? "," : "", json_string(o.run.name()), json_string(o.run.formulation),
        json_string(o.run.config.filename().string()), o.run.pid ? "true" : "false", o.run.seed,
        number(o.run.tilt_deg), o.ok ? "true" : "false", metric(m.position_error_mm),
        metric(m.force_error_n), metric(m.force_max_n), metric(m.break_pct),
        metric(m.torque_error_nm), o.plans, o.converged_plans, number(o.wall_seconds),
        o.ok ? std::string("null") : json_string(o.error));
  }
  out += "\n  ]\n}\n";
  return out;
}

namespace {

// The paper's Tables II-IV (section VI-C), as printed; E_tau is not in Tables II-III: the
// reference implementation's result files give it (docs/results.md).
struct PaperCell {
  Stat position_mm, force_n;
  double force_max_n, break_pct;
  Stat torque_nm;  // reference result files
};
struct PaperDelta {
  Stat force_n, torque_nm;
};
const std::map<std::string_view, PaperCell>& paper_table(bool pid) {
  static const std::map<std::string_view, PaperCell> with = {
      {"classical", {{7.94, 1.43}, {15.21, 5.70}, 185.75, 0.00, {0.303, 0.073}}},
      {"torque_feedback", {{3.87, 0.65}, {12.44, 4.16}, 211.00, 0.00, {0.353, 0.068}}},
      {"force_feedback", {{3.07, 0.01}, {2.04, 0.01}, 111.97, 0.00, {0.393, 0.261}}}};
  static const std::map<std::string_view, PaperCell> without = {
      {"classical", {{5.75, 0.06}, {25.52, 4.09}, 59.36, 0.51, {2.534, 0.620}}},
      {"torque_feedback", {{2.44, 0.01}, {33.98, 4.42}, 105.57, 32.75, {2.551, 0.632}}},
      {"force_feedback", {{4.59, 0.01}, {10.55, 4.40}, 110.95, 0.00, {2.342, 0.491}}}};
  return pid ? with : without;
}
const std::map<std::string_view, PaperDelta>& paper_delta() {
  static const std::map<std::string_view, PaperDelta> table = {
      {"classical", {{10.31, 6.85}, {2.24, 0.08}}},
      {"torque_feedback", {{21.55, 4.95}, {2.20, 0.07}}},
      {"force_feedback", {{8.51, 1.87}, {1.95, 0.26}}}};
  return table;
}

std::string pm(const Stat& s, int digits) {
  if (!std::isfinite(s.mean)) return "–";
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, digits, s.std, digits);
}
std::string fixed(double v, int digits) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–";
}

std::string setting_markdown(const StudyTables& tables, bool pid) {
  const auto& ours = pid ? tables.with_pid : tables.without_pid;
  const auto& paper = paper_table(pid);
  std::string header = "| | ", rule = "|---|";
  std::vector<std::string> rows(6);
  rows[0] = "| runs (failed) |";
  rows[1] = "| E_P (mm) |";
  rows[2] = "| E_λ (N) |";
  rows[3] = "| λ_max (N) |";
  rows[4] = "| t_break (%) |";
  rows[5] = "| E_τ (N m) |";
  for (const std::string& f : tables.formulations) {
    const auto it = ours.find(f);
    if (it == ours.end()) continue;
    const ControllerStats& s = it->second;
    const auto p = paper.find(f);
    const bool has_paper = p != paper.end();
    header += fmt::format("{} ours | {} paper | ", f, f);
    rule += "---|---|";
    rows[0] += fmt::format(" {} ({}) | 70 |", s.runs, s.failed);
    rows[1] += fmt::format(" {} | {} |", pm(s.position_mm, 2),
                           has_paper ? pm(p->second.position_mm, 2) : "–");
    rows[2] +=
        fmt::format(" {} | {} |", pm(s.force_n, 2), has_paper ? pm(p->second.force_n, 2) : "–");
    rows[3] += fmt::format(" {} | {} |", fixed(s.force_max_n, 2),
                           has_paper ? fixed(p->second.force_max_n, 2) : "–");
    rows[4] += fmt::format(" {} | {} |", fixed(s.break_pct, 2),
                           has_paper ? fixed(p->second.break_pct, 2) : "–");
    rows[5] += fmt::format(" {} | {} |", pm(s.torque_nm, 3),
                           has_paper ? pm(p->second.torque_nm, 3) + " ¹" : "–");
  }
  std::string out = header + "\n" + rule + "\n";
  for (const std::string& r : rows) out += r + "\n";
  return out;
}

}  // namespace

std::string tables_markdown(const StudyInfo& info, const StudyTables& tables,
                            std::span<const RunOutcome> outcomes) {
  std::size_t failed = 0;
  for (const RunOutcome& o : outcomes) failed += o.ok ? 0 : 1;
  std::string out =
      fmt::format("# Polishing study: {}\n\n{} runs ({} failed), {} threads, {:.1f} s wall time.\n",
                  info.config, outcomes.size(), failed, info.threads, info.wall_seconds);
  if (!info.overrides.empty()) {
    out += "Overrides of every run:";
    for (const std::string& o : info.overrides) out += fmt::format(" `{}`", o);
    out += "\n";
  }
  out +=
      "\nMean ± population std over the runs of a controller; λ_max and t_break: maximum over the "
      "runs. The paper's columns are its Tables II-IV (70 runs each).\n\n";
  out +=
      "## Without the low-level torque PID (paper: Table II)\n\n" + setting_markdown(tables, false);
  out +=
      "\n## With the low-level torque PID (paper: Table III)\n\n" + setting_markdown(tables, true);
  out +=
      "\n¹ E_τ is not in the paper's Tables II-III; these are the reference implementation's "
      "result files.\n";
  out += "\n## Change without minus with the PID (paper: Table IV)\n\n";
  out += "| | pairs | ΔE_λ (N) ours | ΔE_λ (N) paper | ΔE_τ (N m) ours | ΔE_τ (N m) paper |\n";
  out += "|---|---|---|---|---|---|\n";
  for (const std::string& f : tables.formulations) {
    const auto it = tables.table_iv.find(f);
    if (it == tables.table_iv.end()) continue;
    const auto p = paper_delta().find(f);
    const bool has_paper = p != paper_delta().end();
    out += fmt::format("| {} | {} | {} | {} | {} | {} |\n", f, it->second.pairs,
                       pm(it->second.force_n, 2), has_paper ? pm(p->second.force_n, 2) : "–",
                       pm(it->second.torque_nm, 2), has_paper ? pm(p->second.torque_nm, 2) : "–");
  }
  // Per tilt: the mean over seeds (the lines of the reference's figures).
  std::set<double, std::greater<>> tilt_set;
  for (const RunOutcome& o : outcomes) tilt_set.insert(o.run.tilt_deg);
  for (const bool pid : {false, true}) {
    for (const auto& [title, pick] :
         {std::pair<const char*, double Metrics::*>{"E_λ (N)", &Metrics::force_error_n},
          std::pair<const char*, double Metrics::*>{"E_P (mm)", &Metrics::position_error_mm}}) {
      out += fmt::format("\n## {} per tilt, {} the PID (mean over seeds)\n\n| |", title,
                         pid ? "with" : "without");
      std::string rule = "|---|";
      for (const double t : tilt_set) {
        out += fmt::format(" {}° |", fixed(t, 1));
        rule += "---|";
      }
      out += "\n" + rule + "\n";
      for (const std::string& f : tables.formulations) {
        out += "| " + f + " |";
        for (const double t : tilt_set) {
          std::vector<double> v;
          for (const RunOutcome& o : outcomes) {
            if (o.ok && o.run.formulation == f && o.run.pid == pid && o.run.tilt_deg == t) {
              v.push_back(o.metrics.*pick);
            }
          }
          out += fmt::format(" {} |", v.empty() ? "–" : fixed(mean_std(v).mean, 2));
        }
        out += "\n";
      }
    }
  }
  if (failed > 0) {
    out += "\n## Failed runs\n\n";
    for (const RunOutcome& o : outcomes) {
      if (!o.ok) out += fmt::format("- {}: {}\n", o.run.name(), o.error);
    }
  }
  return out;
}

}  // namespace ffmpc::experiment
