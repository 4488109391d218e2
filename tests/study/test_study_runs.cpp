// `ffmpc study` as a user runs it, on a small study (2 seeds x 2 tilts x 3 controllers x
// {with, without PID} = 24 short runs): study.json and tables.md are well formed, and the tables
// recomputed here from study.json's `runs` match its tables. A failing run is reported without
// ending the study. A config edited or deleted after the study was expanded changes none of its
// runs (they are built from the snapshot), and the study's folder records that snapshot.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "ffmpc/experiment/study.hpp"
#include "ffmpc_test/child_process.hpp"
#include "ffmpc_test/json.hpp"
#include "ffmpc_test/polishing_config.hpp"

namespace ffmpc::experiment {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `text` with its first `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// configs/polishing_force_feedback.toml, to be written into another folder (its URDF and its
// Cyclone config made absolute).
std::string polishing_text() {
  const std::string text = replaced(slurp("configs/polishing_force_feedback.toml"), "\"../robots/",
                                    "\"" + fs::absolute("robots").string() + "/");
  return replaced(text, "\"cyclonedds/", "\"" + fs::absolute("configs/cyclonedds").string() + "/");
}

// The same config with a plant plugin that does not exist: a run built from it fails.
std::string broken_plant(const std::string& text) {
  return replaced(text, "plugin = \"sim_bullet\"", "plugin = \"sim_bulet\"");
}

fs::path fresh_directory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> strings(const test::Json& array) {
  std::vector<std::string> out;
  for (const test::Json& s : array) out.push_back(s.get<std::string>());
  return out;
}

struct Cell {
  std::vector<double> ep, el, et;
  double lmax = 0.0, tb = 0.0;
};

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double pop_std(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

void expect_stat(const test::Json& stat, const std::vector<double>& v, const std::string& what) {
  EXPECT_NEAR(stat.at("mean").get<double>(), mean(v), 1e-9 * (1.0 + std::abs(mean(v)))) << what;
  EXPECT_NEAR(stat.at("std").get<double>(), pop_std(v), 1e-9 * (1.0 + pop_std(v))) << what;
}

TEST(StudyCommand, SmallStudyWritesTablesComputedFromItsRuns) {
  const fs::path out =
      fs::temp_directory_path() / ("ffmpc-test-study-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(FFMPC_BINARY) + " study configs/study.toml --out " +
                          out.string() +
                          " --set 'study.seeds=[19,71]' --set 'study.tilts_deg=[4.0,-4.0]'"
                          " --set plant.duration=3.1 > " +
                          (out.string() + ".txt") + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_EQ(status, 0) << slurp(out.string() + ".txt");

  const test::Json json = test::parse_json(slurp(out / "study.json"));
  const auto& runs = json.at("runs");
  ASSERT_EQ(runs.size(), 24U);
  EXPECT_EQ(json.at("study").at("failed").get<double>(), 0.0);
  std::map<std::pair<std::string, bool>, Cell> cells;
  std::map<std::string, std::map<std::pair<double, double>, std::pair<double, double>>> by_pair[2];
  for (const test::Json& r : runs) {
    ASSERT_TRUE(r.at("ok").get<bool>()) << r.at("error").get<std::string>();
    for (const char* key : {"E_P_mm", "E_lambda_N", "lambda_max_N", "t_break_pct", "E_tau_Nm"}) {
      ASSERT_TRUE(std::isfinite(r.at(key).get<double>())) << key;
      EXPECT_GE(r.at(key).get<double>(), 0.0) << key;
    }
    const std::string f = r.at("formulation").get<std::string>();
    const bool pid = r.at("pid").get<bool>();
    Cell& c = cells[{f, pid}];
    c.ep.push_back(r.at("E_P_mm").get<double>());
    c.el.push_back(r.at("E_lambda_N").get<double>());
    c.et.push_back(r.at("E_tau_Nm").get<double>());
    c.lmax = std::max(c.lmax, r.at("lambda_max_N").get<double>());
    c.tb = std::max(c.tb, r.at("t_break_pct").get<double>());
    by_pair[pid ? 1 : 0][f][{r.at("seed").get<double>(), r.at("tilt_deg").get<double>()}] = {
        r.at("E_lambda_N").get<double>(), r.at("E_tau_Nm").get<double>()};
  }
  ASSERT_EQ(cells.size(), 6U);
  for (const auto& [key, c] : cells) {
    const auto& [f, pid] = key;
    const std::string what = f + (pid ? " with PID" : " without PID");
    ASSERT_EQ(c.ep.size(), 4U) << what;
    const test::Json& cell = json.at("tables").at(pid ? "with_pid" : "without_pid").at(f);
    EXPECT_EQ(cell.at("runs").get<double>(), 4.0) << what;
    expect_stat(cell.at("E_P_mm"), c.ep, what + " E_P");
    expect_stat(cell.at("E_lambda_N"), c.el, what + " E_lambda");
    expect_stat(cell.at("E_tau_Nm"), c.et, what + " E_tau");
    EXPECT_DOUBLE_EQ(cell.at("lambda_max_N").get<double>(), c.lmax) << what;
    EXPECT_DOUBLE_EQ(cell.at("t_break_pct").get<double>(), c.tb) << what;
  }
  for (const char* f : {"classical", "torque_feedback", "force_feedback"}) {
    std::vector<double> dl, dt;
    for (const auto& [k, with] : by_pair[1][f]) {
      const auto& without = by_pair[0][f].at(k);
      dl.push_back(without.first - with.first);
      dt.push_back(without.second - with.second);
    }
    const test::Json& d = json.at("tables").at("table_iv").at(f);
    EXPECT_EQ(d.at("pairs").get<double>(), 4.0);
    expect_stat(d.at("dE_lambda_N"), dl, std::string(f) + " dE_lambda");
    expect_stat(d.at("dE_tau_Nm"), dt, std::string(f) + " dE_tau");
  }

  const std::string md = slurp(out / "tables.md");
  for (const char* needle : {"Table II", "Table III", "Table IV", "force_feedback ours",
                             "force_feedback paper", "25.52 ± 4.09", "per tilt"}) {
    EXPECT_NE(md.find(needle), std::string::npos) << needle << "\n" << md;
  }
  // Each run keeps its summary, not its (large) log.
  EXPECT_TRUE(fs::exists(out / "runs" / "force_feedback-pid-s19-t+4" / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "runs" / "force_feedback-pid-s19-t+4" / "log.csv"));
  fs::remove_all(out);
  fs::remove(out.string() + ".txt");
}

TEST(StudyRuns, AFailingRunIsReportedAndTheOthersRun) {
  const plugin::Registry registry = test::project_registry();
  // The second config names a plant plugin that does not exist: its run fails when built.
  const fs::path dir = fresh_directory("ffmpc-test-study-fail");
  const fs::path broken = dir / "broken.toml";
  std::ofstream(broken) << broken_plant(polishing_text());
  StudyPlan plan;
  plan.variants = {
      {"force_feedback", fs::absolute("configs/polishing_force_feedback.toml"), {}, {}, {}},
      {"broken", broken, {}, {}, {}}};
  plan.pid = {true};
  plan.seeds = {19};
  plan.tilts_deg = {0.0};
  plan.overrides = {"plant.duration=3.05"};
  auto runs = expand_study(plan);
  ASSERT_TRUE(runs) << runs.error().to_string();
  ASSERT_EQ(runs->size(), 2U);
  StudyOptions options;
  options.threads = 2;
  std::size_t last_done = 0, last_failed = 0;
  options.progress = [&](std::size_t done, std::size_t, std::size_t failed) {
    last_done = done;
    last_failed = failed;
  };
  const auto outcomes = run_study(
      *runs, plan, [&](const StudyRun&) -> const plugin::Registry& { return registry; }, options);
  ASSERT_EQ(outcomes.size(), 2U);
  EXPECT_TRUE(outcomes[0].ok) << outcomes[0].error;
  EXPECT_GT(outcomes[0].metrics.cycles, 0U);
  EXPECT_FALSE(outcomes[1].ok);
  EXPECT_NE(outcomes[1].error.find("sim_bulet"), std::string::npos) << outcomes[1].error;
  EXPECT_EQ(last_done, 2U);
  EXPECT_EQ(last_failed, 1U);
  const StudyTables tables = compute_tables(outcomes);
  EXPECT_EQ(tables.with_pid.at("force_feedback").runs, 1U);
  EXPECT_EQ(tables.with_pid.at("force_feedback").failed, 0U);
  EXPECT_EQ(tables.with_pid.at("broken").runs, 0U);
  EXPECT_EQ(tables.with_pid.at("broken").failed, 1U);
  fs::remove_all(dir);
}

TEST(StudyRuns, AConfigOrURDFEditedOrDeletedDuringTheStudyChangesNoRun) {
  const plugin::Registry registry = test::project_registry();
  const fs::path dir = fresh_directory("ffmpc-test-study-snapshot");
  const fs::path config = dir / "tiny.toml";
  // Its robot is a URDF of its own, which will break too.
  const fs::path urdf = dir / "iiwa.urdf";
  const std::string robot = slurp("robots/iiwa14_ft_shell.urdf");
  std::ofstream(urdf) << robot;
  const std::string original = replaced(
      polishing_text(), fs::absolute("robots/iiwa14_ft_shell.urdf").string(), urdf.string());
  std::ofstream(config) << original;
  StudyPlan plan;
  plan.variants = {{"tiny", config, {}, {}, {}}};
  plan.pid = {true};
  plan.seeds = {19, 71};
  plan.tilts_deg = {0.0};
  plan.overrides = {"plant.duration=3.2"};
  auto runs = expand_study(plan);
  ASSERT_TRUE(runs) << runs.error().to_string();
  ASSERT_EQ(runs->size(), 2U);
  ASSERT_NE((*runs)[0].snapshot, nullptr);
  EXPECT_EQ((*runs)[0].snapshot, (*runs)[1].snapshot);  // read once
  EXPECT_EQ((*runs)[0].snapshot->text, original);
  EXPECT_EQ((*runs)[0].snapshot->formulation, "force_feedback");
  const std::string hash = (*runs)[0].snapshot->hash();
  ASSERT_EQ((*runs)[0].snapshot->files.size(), 1U);
  EXPECT_EQ((*runs)[0].snapshot->files.begin()->first, urdf);
  EXPECT_EQ((*runs)[0].snapshot->files.begin()->second, robot);

  // After the expansion the file names a plant plugin that does not exist; after the first
  // run it is gone. A run that read it again would fail.
  const std::string broken = broken_plant(original);
  std::ofstream(config) << broken;
  std::ofstream(urdf) << "<robot name=\"broken\">";
  EXPECT_NE(hash, ConfigSnapshot::hash(broken));
  StudyOptions options;
  options.threads = 1;
  options.run_overrides = {"plant.duration=3.05"};  // after study.set: it wins
  options.progress = [&](std::size_t done, std::size_t, std::size_t) {
    if (done == 1) fs::remove(config);
  };
  const auto outcomes = run_study(
      *runs, plan, [&](const StudyRun&) -> const plugin::Registry& { return registry; }, options);
  ASSERT_EQ(outcomes.size(), 2U);
  for (const RunOutcome& o : outcomes) {
    EXPECT_TRUE(o.ok) << o.run.name() << ": " << o.error;
    // 3.05 s at 2 kHz: 100 cycles from t = 3 s on (3.2 s would give 400).
    EXPECT_NEAR(static_cast<double>(o.metrics.cycles), 100.0, 2.0) << o.run.name();
  }
  EXPECT_FALSE(fs::exists(config));
  ASSERT_FALSE(Experiment::from_config(Config::parse(original, config.string())->root(), registry))
      << "the broken URDF must fail a run that reads the file";

  // The record: each config's text as read and every run's overrides in the order applied.
  const fs::path out = dir / "out";
  const std::vector<std::string> extra = options.run_overrides;
  ASSERT_TRUE(write_study_snapshot(out, *runs, plan, extra,
                                   StudyOrigin{"study.toml", "9.9", "/opt/ffmpc/bin/ffmpc"}));
  EXPECT_EQ(slurp(out / "configs" / "tiny.toml"), original);
  const test::Json json = test::parse_json(slurp(out / "snapshot.json"));
  ASSERT_EQ(json.at("configs").size(), 1U);
  const test::Json& c = json.at("configs")[0];
  EXPECT_EQ(c.at("file").get<std::string>(), config.string());
  EXPECT_EQ(c.at("copy").get<std::string>(), "configs/tiny.toml");
  EXPECT_EQ(c.at("fnv1a64").get<std::string>(), hash);
  EXPECT_EQ(c.at("bytes").get<double>(), static_cast<double>(original.size()));
  ASSERT_EQ(json.at("variants").size(), 1U);
  const test::Json& v = json.at("variants")[0];
  EXPECT_EQ(v.at("name").get<std::string>(), "tiny");
  EXPECT_EQ(v.at("config").get<std::string>(), "configs/tiny.toml");
  EXPECT_EQ(v.at("formulation").get<std::string>(), "force_feedback");
  ASSERT_EQ(v.at("files").size(), 1U);
  const test::Json& f = v.at("files")[0];
  EXPECT_EQ(f.at("file").get<std::string>(), urdf.string());
  EXPECT_EQ(f.at("copy").get<std::string>(), "robots/iiwa.urdf");
  EXPECT_EQ(f.at("fnv1a64").get<std::string>(), ConfigSnapshot::hash(robot));
  EXPECT_EQ(slurp(out / "robots" / "iiwa.urdf"), robot);
  ASSERT_EQ(json.at("runs").size(), 2U);
  const test::Json& second = json.at("runs")[1];
  EXPECT_EQ(second.at("name").get<std::string>(), "tiny-pid-s71-t0");
  EXPECT_EQ(second.at("variant").get<std::string>(), "tiny");
  EXPECT_EQ(second.at("config").get<std::string>(), "configs/tiny.toml");
  EXPECT_EQ(strings(second.at("overrides")),
            (std::vector<std::string>{"plant.duration=3.2", "plant.duration=3.05",
                                      "plant.pid.enabled=true", "plant.seed=71",
                                      "plant.table.tilt_deg=0.0"}));
  fs::remove_all(dir);
}

TEST(StudyCommand, RecordsItsSnapshotAndIgnoresAConfigEditedWhileItRuns) {
  const fs::path dir = fresh_directory("ffmpc-test-study-command-snapshot");
  const std::string original = polishing_text();
  std::ofstream(dir / "tiny.toml") << original;
  std::ofstream(dir / "tiny_study.toml") << "[study]\nconfigs = [\"tiny.toml\"]\npid = [true]\n"
                                            "seeds = [19, 71]\ntilts_deg = [0.0]\n"
                                            "set = [\"plant.duration=3.05\"]\n";
  const fs::path out = dir / "out";
  auto study = test::ChildProcess::spawn({FFMPC_BINARY, "study", (dir / "tiny_study.toml").string(),
                                          "--out", out.string(), "--threads", "1"},
                                         (dir / "study.txt").string());
  ASSERT_TRUE(study);
  // snapshot.json is written before the first run: break the config as soon as it appears (the
  // second run starts seconds later; built from the file, it would fail).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out / "snapshot.json") && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(fs::exists(out / "snapshot.json")) << slurp(dir / "study.txt");
  std::ofstream(dir / "tiny.toml") << broken_plant(original);
  EXPECT_EQ(study->wait(std::chrono::seconds(300)), std::optional<int>(0))
      << slurp(dir / "study.txt");

  const test::Json result = test::parse_json(slurp(out / "study.json"));
  ASSERT_EQ(result.at("runs").size(), 2U);
  EXPECT_EQ(result.at("study").at("failed").get<double>(), 0.0) << slurp(dir / "study.txt");
  const test::Json snapshot = test::parse_json(slurp(out / "snapshot.json"));
  ASSERT_EQ(snapshot.at("configs").size(), 1U);
  EXPECT_EQ(snapshot.at("configs")[0].at("fnv1a64").get<std::string>(),
            ConfigSnapshot::hash(original));
  EXPECT_EQ(slurp(out / "configs" / "tiny.toml"), original);
  ASSERT_EQ(snapshot.at("runs").size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(snapshot.at("runs")[i].at("name").get<std::string>(),
              result.at("runs")[i].at("name").get<std::string>());
  }
  EXPECT_EQ(strings(snapshot.at("runs")[0].at("overrides")),
            (std::vector<std::string>{"plant.duration=3.05", "plant.pid.enabled=true",
                                      "plant.seed=19", "plant.table.tilt_deg=0.0"}));
  EXPECT_TRUE(fs::exists(out / "study.toml"));
  fs::remove_all(dir);
}

// Two configs of one formulation are two variants: two table rows and two sets of run folders,
// never pooled into one row or written into the same folders.
TEST(StudyCommand, TwoVariantsOfOneFormulationAreTwoRowsInDisjointFolders) {
  const fs::path dir = fresh_directory("ffmpc-test-study-variants");
  std::ofstream(dir / "soft.toml") << polishing_text();
  std::ofstream(dir / "stiff.toml") << polishing_text();
  std::ofstream(dir / "two_study.toml") << "[study]\nconfigs = [\"soft.toml\", \"stiff.toml\"]\n"
                                           "pid = [true]\nseeds = [19]\ntilts_deg = [0.0]\n"
                                           "set = [\"plant.duration=3.05\"]\n";
  const fs::path out = dir / "out";
  const std::string cmd = std::string(FFMPC_BINARY) + " study " +
                          (dir / "two_study.toml").string() + " --out " + out.string() +
                          " --threads 2 > " + (dir / "study.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "study.txt");
  const test::Json json = test::parse_json(slurp(out / "study.json"));
  const test::Json& rows = json.at("tables").at("with_pid");
  ASSERT_EQ(rows.size(), 2U) << slurp(out / "study.json");
  EXPECT_TRUE(rows.contains("soft") && rows.contains("stiff")) << slurp(out / "study.json");
  for (const auto& [name, row] : rows.items()) EXPECT_EQ(row.at("runs").get<double>(), 1.0) << name;
  const auto& runs = json.at("runs");
  ASSERT_EQ(runs.size(), 2U);
  EXPECT_NE(runs[0].at("name").get<std::string>(), runs[1].at("name").get<std::string>());
  for (const test::Json& r : runs) {
    EXPECT_TRUE(r.at("ok").get<bool>()) << r.at("error").get<std::string>();
    EXPECT_EQ(r.at("formulation").get<std::string>(), "force_feedback");
    EXPECT_TRUE(fs::exists(out / "runs" / r.at("name").get<std::string>() / "summary.json"))
        << r.at("name").get<std::string>();
  }
  std::size_t folders = 0;
  for (const auto& entry : fs::directory_iterator(out / "runs")) folders += entry.is_directory();
  EXPECT_EQ(folders, 2U);
  fs::remove_all(dir);
}

// A study of `seeds` short runs of the force-feedback config, one thread, in `dir`.
fs::path write_seed_study(const fs::path& dir, const std::string& seeds) {
  std::ofstream(dir / "tiny.toml") << polishing_text();
  std::ofstream(dir / "tiny_study.toml") << "[study]\nconfigs = [\"tiny.toml\"]\npid = [true]\n"
                                            "seeds = [" +
                                                seeds +
                                                "]\ntilts_deg = [0.0]\n"
                                                "set = [\"plant.duration=3.05\"]\n";
  return dir / "tiny_study.toml";
}

// The runs study.json lists (it must parse whenever it exists), or none when it is not there.
std::vector<std::string> listed_runs(const fs::path& study_json) {
  std::vector<std::string> names;
  if (!fs::exists(study_json)) return names;
  const test::Json json = test::parse_json(slurp(study_json));
  for (const test::Json& r : json.at("runs")) names.push_back(r.at("name").get<std::string>());
  return names;
}

// study.json is rewritten as each run finishes: a study killed with SIGKILL mid-way leaves one
// that parses and lists every run whose summary.json was written (but for the one run that may
// have finished between its summary and study.json).
TEST(StudyCommand, AStudyKilledMidWayLeavesAStudyJsonOfItsFinishedRuns) {
  const fs::path dir = fresh_directory("ffmpc-test-study-killed");
  const fs::path out = dir / "out";
  auto study = test::ChildProcess::spawn(
      {FFMPC_BINARY, "study", write_seed_study(dir, "1, 2, 3, 4, 5, 6").string(), "--out",
       out.string(), "--threads", "1"},
      (dir / "study.txt").string());
  ASSERT_TRUE(study);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  while (listed_runs(out / "study.json").size() < 2 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(study->stop(SIGKILL), std::optional<int>(-SIGKILL)) << slurp(dir / "study.txt");
  const std::vector<std::string> listed = listed_runs(out / "study.json");
  ASSERT_GE(listed.size(), 2U) << slurp(dir / "study.txt");
  ASSERT_LT(listed.size(), 6U) << "the study ended before it was killed";
  const test::Json json = test::parse_json(slurp(out / "study.json"));
  EXPECT_EQ(json.at("study").at("planned").get<double>(), 6.0);
  EXPECT_EQ(json.at("tables").at("with_pid").at("tiny").at("runs").get<double>(),
            static_cast<double>(listed.size()));
  std::vector<std::string> summaries;
  for (const auto& entry : fs::directory_iterator(out / "runs")) {
    if (fs::exists(entry.path() / "summary.json")) {
      summaries.push_back(entry.path().filename().string());
    }
  }
  for (const std::string& name : listed) {
    EXPECT_NE(std::find(summaries.begin(), summaries.end(), name), summaries.end()) << name;
  }
  EXPECT_LE(summaries.size(), listed.size() + 1);
  EXPECT_FALSE(fs::exists(out / "tables.md"));
  fs::remove_all(dir);
}

// SIGTERM ends a study like Ctrl-C: no new run starts, and study.json and tables.md list every
// run (the ones not run as failed), with exit code 1.
TEST(StudyCommand, SigtermEndsTheStudyWithItsResultsWritten) {
  const fs::path dir = fresh_directory("ffmpc-test-study-sigterm");
  const fs::path out = dir / "out";
  auto study = test::ChildProcess::spawn(
      {FFMPC_BINARY, "study", write_seed_study(dir, "1, 2, 3, 4, 5, 6").string(), "--out",
       out.string(), "--threads", "1"},
      (dir / "study.txt").string());
  ASSERT_TRUE(study);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  while (listed_runs(out / "study.json").empty() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(study->stop(SIGTERM, std::chrono::seconds(120)), std::optional<int>(1))
      << slurp(dir / "study.txt");
  const test::Json json = test::parse_json(slurp(out / "study.json"));
  ASSERT_EQ(json.at("runs").size(), 6U);
  EXPECT_TRUE(json.at("runs")[0].at("ok").get<bool>());
  EXPECT_EQ(json.at("runs")[5].at("error").get<std::string>(),
            "not run: the study was interrupted");
  EXPECT_TRUE(fs::exists(out / "tables.md"));
  fs::remove_all(dir);
}

// A sweep: one row per point, each run configured with its point (the horizon changes the
// controller, so the two rows' metrics differ), and the point recorded in study.json.
TEST(StudyCommand, ASweepGivesOneRowPerPointWithThatPointsConfig) {
  const fs::path dir = fresh_directory("ffmpc-test-study-sweep");
  std::ofstream(dir / "tiny.toml") << polishing_text();
  std::ofstream(dir / "sweep.toml") << "[study]\nconfigs = [\"tiny.toml\"]\npid = [true]\n"
                                       "seeds = [19]\ntilts_deg = [0.0]\n"
                                       "set = [\"plant.duration=3.05\"]\n"
                                       "[study.sweep]\n\"controller.horizon\" = [3, 8]\n";
  const fs::path out = dir / "out";
  const std::string cmd = std::string(FFMPC_BINARY) + " study " + (dir / "sweep.toml").string() +
                          " --out " + out.string() + " --threads 2 > " +
                          (dir / "study.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir / "study.txt");
  const test::Json json = test::parse_json(slurp(out / "study.json"));
  ASSERT_EQ(json.at("rows").size(), 2U);
  EXPECT_EQ(json.at("rows")[1].at("name").get<std::string>(), "tiny controller.horizon=8");
  EXPECT_EQ(json.at("rows")[1].at("sweep").at("controller.horizon").get<double>(), 8.0);
  const test::Json& rows = json.at("tables").at("with_pid");
  EXPECT_NE(rows.at("tiny controller.horizon=3").at("E_P_mm").at("mean").get<double>(),
            rows.at("tiny controller.horizon=8").at("E_P_mm").at("mean").get<double>());
  EXPECT_TRUE(fs::exists(out / "runs" / "tiny-controller.horizon=8-pid-s19-t0" / "summary.json"));
  const test::Json snapshot = test::parse_json(slurp(out / "snapshot.json"));
  EXPECT_EQ(strings(snapshot.at("runs")[1].at("overrides"))[1], "controller.horizon=8");
  fs::remove_all(dir);
}

// An existing --out folder is refused before anything runs: its runs would mix with the new.
TEST(StudyCommand, AnExistingResultFolderIsRefused) {
  const fs::path dir = fresh_directory("ffmpc-test-study-existing-out");
  fs::create_directories(dir / "out");
  const std::string cmd = std::string(FFMPC_BINARY) + " study " +
                          write_seed_study(dir, "1").string() + " --out " + (dir / "out").string() +
                          " > " + (dir / "study.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(slurp(dir / "study.txt")
                .find("the result folder '" + (dir / "out").string() +
                      "' exists: give a new --out folder"),
            std::string::npos)
      << slurp(dir / "study.txt");
  EXPECT_TRUE(fs::is_empty(dir / "out"));
  fs::remove_all(dir);
}

TEST(StudyCommand, AnUnknownKeyFromStudySetIsRefusedNamingTheStudyFileBeforeAnyRun) {
  const fs::path dir = fresh_directory("ffmpc-test-study-command-unknown-key");
  std::ofstream(dir / "tiny.toml") << polishing_text();
  std::ofstream(dir / "tiny_study.toml")
      << "[study]\nconfigs = [\"tiny.toml\"]\npid = [true]\n"
         "seeds = [19]\ntilts_deg = [0.0]\n"
         "set = [\"plant.duration=3.05\", \"plant.rate_hx=1e3\"]\n";
  const fs::path out = dir / "out";
  const std::string cmd = std::string(FFMPC_BINARY) + " study " +
                          (dir / "tiny_study.toml").string() + " --out " + out.string() + " > " +
                          (dir / "study.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << slurp(dir / "study.txt");
  const std::string text = slurp(dir / "study.txt");
  EXPECT_NE(text.find("--set plant.rate_hx=1e3: error: unknown key 'rate_hx' in [plant]"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("note: 'plant.rate_hx=1e3' is an entry of study.set in " +
                      (dir / "tiny_study.toml").string() + ":6:7"),
            std::string::npos)
      << text;
  EXPECT_FALSE(fs::exists(out / "study.json"));  // refused before anything ran
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ffmpc::experiment
