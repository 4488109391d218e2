// `ffmpc study` as a user runs it, on a small study (2 seeds x 2 tilts x 3 controllers x
// {with, without PID} = 24 short runs): study.json and tables.md are well formed, and the tables
// recomputed here from study.json's `runs` match its tables. And a failing run is reported
// without ending the study.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "ffmpc/experiment/study.hpp"
#include "ffmpc/ocp/standard_costs.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "json_reader.hpp"

namespace ffmpc::experiment {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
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
  EXPECT_NEAR(stat["mean"].number(), mean(v), 1e-9 * (1.0 + std::abs(mean(v)))) << what;
  EXPECT_NEAR(stat["std"].number(), pop_std(v), 1e-9 * (1.0 + pop_std(v))) << what;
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
  const auto& runs = json["runs"].array();
  ASSERT_EQ(runs.size(), 24U);
  EXPECT_EQ(json["study"]["failed"].number(), 0.0);
  std::map<std::pair<std::string, bool>, Cell> cells;
  std::map<std::string, std::map<std::pair<double, double>, std::pair<double, double>>> by_pair[2];
  for (const test::Json& r : runs) {
    ASSERT_TRUE(r["ok"].boolean()) << r["error"].string();
    for (const char* key : {"E_P_mm", "E_lambda_N", "lambda_max_N", "t_break_pct", "E_tau_Nm"}) {
      ASSERT_TRUE(std::isfinite(r[key].number())) << key;
      EXPECT_GE(r[key].number(), 0.0) << key;
    }
    const std::string f = r["formulation"].string();
    const bool pid = r["pid"].boolean();
    Cell& c = cells[{f, pid}];
    c.ep.push_back(r["E_P_mm"].number());
    c.el.push_back(r["E_lambda_N"].number());
    c.et.push_back(r["E_tau_Nm"].number());
    c.lmax = std::max(c.lmax, r["lambda_max_N"].number());
    c.tb = std::max(c.tb, r["t_break_pct"].number());
    by_pair[pid ? 1 : 0][f][{r["seed"].number(), r["tilt_deg"].number()}] = {
        r["E_lambda_N"].number(), r["E_tau_Nm"].number()};
  }
  ASSERT_EQ(cells.size(), 6U);
  for (const auto& [key, c] : cells) {
    const auto& [f, pid] = key;
    const std::string what = f + (pid ? " with PID" : " without PID");
    ASSERT_EQ(c.ep.size(), 4U) << what;
    const test::Json& cell = json["tables"][pid ? "with_pid" : "without_pid"][f];
    EXPECT_EQ(cell["runs"].number(), 4.0) << what;
    expect_stat(cell["E_P_mm"], c.ep, what + " E_P");
    expect_stat(cell["E_lambda_N"], c.el, what + " E_lambda");
    expect_stat(cell["E_tau_Nm"], c.et, what + " E_tau");
    EXPECT_DOUBLE_EQ(cell["lambda_max_N"].number(), c.lmax) << what;
    EXPECT_DOUBLE_EQ(cell["t_break_pct"].number(), c.tb) << what;
  }
  for (const char* f : {"classical", "torque_feedback", "force_feedback"}) {
    std::vector<double> dl, dt;
    for (const auto& [k, with] : by_pair[1][f]) {
      const auto& without = by_pair[0][f].at(k);
      dl.push_back(without.first - with.first);
      dt.push_back(without.second - with.second);
    }
    const test::Json& d = json["tables"]["table_iv"][f];
    EXPECT_EQ(d["pairs"].number(), 4.0);
    expect_stat(d["dE_lambda_N"], dl, std::string(f) + " dE_lambda");
    expect_stat(d["dE_tau_Nm"], dt, std::string(f) + " dE_tau");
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
  plugin::Registry registry;
  ocp::register_standard_costs(registry);
  const auto plugins = plugin::load_plugins(plugin::default_search_path(), registry);
  ASSERT_TRUE(plugin::first_error(plugins));
  // The second config names a plant plugin that does not exist: its run fails when built.
  const fs::path dir =
      fs::temp_directory_path() / ("ffmpc-test-study-fail-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path broken = dir / "broken.toml";
  {
    std::string text = slurp("configs/polishing_force_feedback.toml");
    const std::string from = "plugin = \"sim_bullet\"";
    text.replace(text.find(from), from.size(), "plugin = \"sim_bulet\"");
    const std::string urdf = "\"../robots/";
    text.replace(text.find(urdf), urdf.size(), "\"" + fs::absolute("robots").string() + "/");
    std::ofstream(broken) << text;
  }
  StudyPlan plan;
  plan.configs = {fs::absolute("configs/polishing_force_feedback.toml"), broken};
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
      *runs, plan, [&](const fs::path&) -> const plugin::Registry& { return registry; }, options);
  ASSERT_EQ(outcomes.size(), 2U);
  EXPECT_TRUE(outcomes[0].ok) << outcomes[0].error;
  EXPECT_GT(outcomes[0].metrics.cycles, 0U);
  EXPECT_FALSE(outcomes[1].ok);
  EXPECT_NE(outcomes[1].error.find("sim_bulet"), std::string::npos) << outcomes[1].error;
  EXPECT_EQ(last_done, 2U);
  EXPECT_EQ(last_failed, 1U);
  const StudyTables tables = compute_tables(outcomes);
  EXPECT_EQ(tables.with_pid.at("force_feedback").runs, 1U);
  EXPECT_EQ(tables.with_pid.at("force_feedback").failed, 1U);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ffmpc::experiment
