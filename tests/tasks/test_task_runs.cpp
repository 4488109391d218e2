// The shipped force_profile and trajectory_file configs in closed loop on the Bullet plant, and
// a task name the registry does not know.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc_test/polishing_config.hpp"

namespace ffmpc::tasks {
namespace {

namespace fs = std::filesystem;

using Table = std::map<std::string, std::vector<double>>;

// The columns of a log.csv by name.
Table read_log(const fs::path& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  Table t;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string v; std::getline(ls, v, ','); ++i) t[header.at(i)].push_back(std::stod(v));
  }
  return t;
}

// Runs `config` (under configs/) for `duration` s; returns its log.
Table run(const std::string& config, double duration) {
  auto loaded = Config::load("configs/" + config + ".toml");
  EXPECT_TRUE(loaded) << loaded.error().to_string();
  EXPECT_TRUE(loaded->apply_overrides(
      std::vector<std::string>{"plant.duration=" + std::to_string(duration)}));
  const plugin::Registry registry = test::project_registry();
  auto e = experiment::Experiment::from_config(loaded->root(), registry);
  EXPECT_TRUE(e) << e.error().to_string();
  if (!e) return {};
  EXPECT_TRUE(loaded->check_unknown_keys()) << loaded->check_unknown_keys().error().to_string();
  const fs::path dir = fs::temp_directory_path() / ("ffmpc_test_tasks_" + config);
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto log = experiment::RunLog::create(dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  EXPECT_TRUE(log);
  auto summary = (*e)->run(*log);
  EXPECT_TRUE(summary) << summary.error().to_string();
  EXPECT_TRUE(summary && summary->completed);
  // A shipped config never makes the plant's safety layer act.
  if (summary && summary->safety) {
    EXPECT_EQ(summary->safety->events(), 0) << experiment::safety_text(*summary);
  }
  return read_log(dir / "log.csv");
}

// Mean of column `name` over rows with a <= t < b.
double mean(const Table& t, const std::string& name, double a, double b) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < t.at("t").size(); ++i) {
    if (t.at("t")[i] >= a && t.at("t")[i] < b) {
      sum += t.at(name)[i];
      ++n;
    }
  }
  EXPECT_GT(n, 0);
  return sum / n;
}

// Experiment 1: a square normal-force signal at a held pose (0 N until 1.5 s, the reach, then 30,
// 50, 30 N).
TEST(ForceProfileRun, TracksTheSquareForceSignal) {
  const Table log = run("force_profile", 4.0);
  ASSERT_FALSE(log.empty());
  // The reference the task reported, step by step (a row's reference is its plan's: the step
  // shows at most one 2 ms control period after its time).
  EXPECT_EQ(mean(log, "lambda_ref_z", 0.0, 1.5), 0.0);
  EXPECT_EQ(mean(log, "lambda_ref_z", 1.503, 2.5), 30.0);
  EXPECT_EQ(mean(log, "lambda_ref_z", 2.503, 3.5), 50.0);
  EXPECT_EQ(mean(log, "lambda_ref_z", 3.503, 4.0), 30.0);
  // The plant's force settles on each step within 0.5 s.
  EXPECT_NEAR(mean(log, "lambda_true_z", 2.0, 2.5), 30.0, 1.0);
  EXPECT_NEAR(mean(log, "lambda_true_z", 3.0, 3.5), 50.0, 1.0);
  EXPECT_NEAR(mean(log, "lambda_true_z", 3.75, 4.0), 30.0, 1.0);
  // The held position is the reference throughout.
  EXPECT_NEAR(mean(log, "pref_x", 0.0, 4.0), 0.65, 1e-12);
}

// A line in the table plane from configs/trajectories/line.csv: down in 1 s, 30 N ramping to
// 40 N until 2 s, then 10 cm along y in 2 s.
TEST(TrajectoryFileRun, FollowsTheFilesPositionsAndForces) {
  const Table log = run("trajectory_file", 3.5);
  ASSERT_FALSE(log.empty());
  const auto& t = log.at("t");
  for (std::size_t i = 0; i < t.size(); ++i) {
    // A row's references are the file's rows interpolated at its plan's time (every 2 ms).
    const double plan = 0.002 * std::floor((t[i] - 0.0005) / 0.002 + 1e-9);
    if (plan >= 2.0) {
      EXPECT_NEAR(log.at("pref_y")[i], 0.05 * (plan - 2.0), 1e-12) << t[i];
    }
    if (plan > 1.001 && plan < 2.0) {
      EXPECT_NEAR(log.at("lambda_ref_z")[i], 30.0 + 10.0 * (plan - 1.001) / 0.999, 1e-9) << t[i];
    }
  }
  EXPECT_NEAR(mean(log, "lambda_true_z", 2.5, 3.5), 40.0, 3.0);
  // The contact point follows the line to a few mm.
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= 2.5) worst = std::max(worst, std::abs(log.at("p_y")[i] - log.at("pref_y")[i]));
  }
  EXPECT_LT(worst, 0.005);
}

TEST(TaskPlugin, AnUnknownTaskNameIsAnErrorAtTheKey) {
  auto config = Config::load("configs/force_profile.toml");
  ASSERT_TRUE(config);
  ASSERT_TRUE(config->apply_overrides(std::vector<std::string>{"task.plugin=\"force_profil\""}));
  const plugin::Registry registry = test::project_registry();
  auto e = experiment::Experiment::from_config(config->root(), registry);
  ASSERT_FALSE(e);
  const std::string text = e.error().to_string();
  EXPECT_NE(text.find("force_profil"), std::string::npos) << text;
  EXPECT_NE(text.find("force_profile"), std::string::npos) << text;  // did you mean
  EXPECT_EQ(e.error().exit_code(), 2);
}

}  // namespace
}  // namespace ffmpc::tasks
