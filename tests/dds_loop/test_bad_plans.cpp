// What a failed solve sends (docs/architecture.md, "Failed solves"), on 2 s of the classical
// polishing run with the test cost term `nan_after` (tests/example_plugin/nan_cost.cpp), whose
// residual turns NaN from its K-th calc call on (K = 10000: about 1.6 s into the run):
//  - in process, through the Experiment API: after the first bad plan each command is the last
//    good plan's, shifted by the time elapsed since it was solved (interpolated here from the
//    solution saved when that plan was made), and the next warm start is that shifted plan, for
//    max_bad_plans - 1 plans; then a safe hold, in which the plant applies g(q̂) - d v̂; no
//    non-finite torque and none beyond the limits in any row; both sides' counts;
//  - `ffmpc run`, and `ffmpc plant` + `ffmpc controller` in lockstep over DDS (domain 77): exit 1
//    naming the cycles, the counts in summary.json, the plant's log equal to `ffmpc run`'s;
//  - NaN for a while, then fine: the run leaves its fallback (or its safe hold) and exits 0;
//  - controller.max_bad_plans below 1 is refused, naming the key and its line.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/rnea.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "ffmpc_test/child_process.hpp"
#include "ffmpc_test/json.hpp"
#include "ffmpc_test/polishing_config.hpp"

namespace ffmpc::experiment {
namespace {

namespace fs = std::filesystem;
using test::ChildProcess;
using test::read_file;
using namespace std::chrono_literals;

constexpr long long kNanFrom = 10000;
constexpr int kMaxBadPlans = 3;  // controller.max_bad_plans's default
const std::string kExe = FFMPC_EXE;

fs::path out_dir(const std::string& name) {
  const fs::path dir = fs::path(FFMPC_TEST_OUT) / ("bad_plans_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// configs/polishing_classical.toml (tests run from the source root) for 2 s with the nan_after
// term (NaN for `calls` calls from call K, 0: for ever), loading it from a folder of its own
// (one per config: a test must not overwrite a library another test's process has loaded).
std::string nan_config(const std::string& name, long long calls) {
  const fs::path plugins = fs::path(FFMPC_TEST_OUT) / ("bad_plans_" + name + "_plugins");
  fs::create_directories(plugins);
  fs::copy_file(fs::path(FFMPC_TEST_PLUGIN_DIR) / "ffmpc_plugin_nan_cost.so",
                plugins / "ffmpc_plugin_nan_cost.so", fs::copy_options::overwrite_existing);
  std::string text = read_file("configs/polishing_classical.toml");
  text = std::regex_replace(text, std::regex("\"\\.\\./robots/"),
                            "\"" + fs::absolute("robots").string() + "/");
  text = std::regex_replace(text, std::regex("\"cyclonedds/"),
                            "\"" + fs::absolute("configs/cyclonedds").string() + "/");
  text = std::regex_replace(text, std::regex("\nduration = [0-9.]+"), "\nduration = 2.0");
  text += fmt::format(
      "\n[[cost]]\ntype = \"nan_after\"\nname = \"nan\"\nweight = 1.0\nnan_from_call = {}\n"
      "nan_calls = {}\n\n[plugins]\npaths = [\"{}\"]\n",
      kNanFrom, calls, plugins.string());
  const fs::path path = fs::path(FFMPC_TEST_OUT) / ("bad_plans_" + name + ".toml");
  std::ofstream(path) << text;
  return path.string();
}

// Column `name` of a log.csv, one value per row.
std::vector<double> column(const fs::path& log, const std::string& name) {
  std::istringstream in(read_file(log.string()));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  const auto it = std::ranges::find(header, name);
  EXPECT_NE(it, header.end()) << name;
  const auto index = static_cast<std::size_t>(it - header.begin());
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string v;
    for (std::size_t k = 0; k <= index; ++k) std::getline(ls, v, ',');
    out.push_back(std::stod(v));
  }
  return out;
}

// The integer of the first member `key` of a summary.json's text, or -1 when it has none.
long long json_int(const std::string& json, const std::string& key) {
  const ffmpc::test::Json summary = ffmpc::test::parse_json(json);
  const ffmpc::test::Json* v = ffmpc::test::find_key(summary, key);
  return v != nullptr && v->is_number_integer() ? v->get<long long>() : -1;
}

// The in-process controller, with what each cycle commanded and what the test expects of it.
class Recorder final : public CommandChannel {
 public:
  struct Row {
    std::int64_t cycle = 0;
    mpc::PlanStatus status = mpc::PlanStatus::good;
    Eigen::VectorXd tau;
    Eigen::VectorXd expected;  // fallback: the shifted good plan's u0; safe hold: g(q̂) - d v̂
  };

  Recorder(mpc::Controller& controller, int divider, double rate, const multibody::Model& model)
      : inner_(controller, divider, rate, nullptr), c_(controller), data_(model), model_(model) {}
  [[nodiscard]] Status start(const plant::Measurement& m0) override {
    auto s = inner_.start(m0);
    if (c_.status() == mpc::PlanStatus::good) save_good(0.0);
    return s;
  }
  [[nodiscard]] Status exchange(std::int64_t i, double t, const plant::Measurement& m,
                                Eigen::Ref<Eigen::VectorXd> tau) override {
    auto s = inner_.exchange(i, t, m, tau);
    const bool planned = inner_.cycle().plans_at(i);
    Row row{i, c_.status(), tau, Eigen::VectorXd::Zero(tau.size())};
    if (planned && row.status == mpc::PlanStatus::good) save_good(t);
    if (planned && row.status != mpc::PlanStatus::good) {
      // The shifted good plan's first control, linear between its nodes.
      const double nodes = (t - good_t_) / c_.formulation().dt();
      const auto k = static_cast<std::size_t>(std::floor(nodes));
      const double a = nodes - static_cast<double>(k);
      fallback_ = k + 1 < good_us_.size() ? ((1.0 - a) * good_us_[k] + a * good_us_[k + 1]).eval()
                                          : good_us_.back();
      // The warm start of the next solve: that shifted plan, not the failed iterate.
      warm_start_error_ =
          std::max(warm_start_error_, (c_.solver().plan().us[0] - fallback_).cwiseAbs().maxCoeff());
    }
    if (row.status == mpc::PlanStatus::fallback) row.expected = fallback_;
    if (row.status == mpc::PlanStatus::safe_hold) {
      row.expected = multibody::compute_generalized_gravity(model_, data_, m.q) - 2.0 * m.v;
    }
    rows_.push_back(std::move(row));
    return s;
  }
  [[nodiscard]] TaskReferences references() const override { return inner_.references(); }
  [[nodiscard]] mpc::PlanStatus plan_status() const override { return inner_.plan_status(); }
  [[nodiscard]] const std::vector<Row>& rows() const { return rows_; }
  [[nodiscard]] double warm_start_error() const { return warm_start_error_; }
  [[nodiscard]] const ControllerCycle& cycle() const { return inner_.cycle(); }

 private:
  void save_good(double t) {
    good_us_ = c_.solver().plan().us;
    good_t_ = t;
  }

  InProcessChannel inner_;
  mpc::Controller& c_;
  multibody::Data data_;
  const multibody::Model& model_;
  std::vector<Eigen::VectorXd> good_us_;
  double good_t_ = 0.0;
  Eigen::VectorXd fallback_;
  double warm_start_error_ = 0.0;
  std::vector<Row> rows_;
};

TEST(BadPlans, InProcessTheLastGoodPlanShiftedThenASafeHoldAndNoWildTorque) {
  const std::string config_path = nan_config("in_process", 0);
  auto config = Config::load(config_path);
  ASSERT_TRUE(config) << config.error().to_string();
  plugin::Registry registry = test::project_registry();
  auto loaded = plugin::load_plugin(
      fs::path(FFMPC_TEST_OUT) / "bad_plans_in_process_plugins" / "ffmpc_plugin_nan_cost.so",
      registry);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  auto e = Experiment::from_config(config->root(), registry);
  ASSERT_TRUE(e) << e.error().to_string();
  const fs::path dir = out_dir("in_process");
  auto log = RunLog::create(dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  ASSERT_TRUE(log);
  Recorder recorder((*e)->mutable_controller(), (*e)->plan_divider(), (*e)->plant().rate_hz(),
                    *(*e)->robot().model);
  auto summary = run_closed_loop((*e)->plant_side(), recorder, *log);
  ASSERT_TRUE(summary) << summary.error().to_string();

  const auto& rows = recorder.rows();
  ASSERT_EQ(rows.size(), 4000u);
  const auto first_bad = std::ranges::find_if(
      rows, [](const Recorder::Row& r) { return r.status != mpc::PlanStatus::good; });
  ASSERT_NE(first_bad, rows.end()) << "call " << kNanFrom << " was never reached";
  const std::int64_t bad_from = first_bad->cycle;
  const int divider = (*e)->plan_divider();
  const std::int64_t hold_from = bad_from + static_cast<std::int64_t>(kMaxBadPlans - 1) * divider;
  EXPECT_GT(bad_from, 2000);  // a good second of the run first: the fallback has a plan to use
  for (const Recorder::Row& r : rows) {
    SCOPED_TRACE(fmt::format("cycle {}", r.cycle));
    ASSERT_TRUE(r.tau.allFinite());
    const mpc::PlanStatus expected = r.cycle < bad_from    ? mpc::PlanStatus::good
                                     : r.cycle < hold_from ? mpc::PlanStatus::fallback
                                                           : mpc::PlanStatus::safe_hold;
    ASSERT_EQ(r.status, expected);
    if (r.status == mpc::PlanStatus::fallback) {
      EXPECT_LT((r.tau - r.expected).cwiseAbs().maxCoeff(), 1e-12)
          << r.tau.transpose() << " vs " << r.expected.transpose();
    }
  }
  EXPECT_LT(recorder.warm_start_error(), 1e-12);

  // The plant's side: the safe torque requested in the hold, every applied torque within limits.
  const Eigen::VectorXd limit = (*e)->robot().model->effort_limit;
  for (int j = 0; j < (*e)->nv(); ++j) {
    const auto des = column(dir / "log.csv", fmt::format("tau_des_{}", j));
    const auto meas = column(dir / "log.csv", fmt::format("tau_meas_{}", j));
    ASSERT_EQ(des.size(), rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      ASSERT_TRUE(std::isfinite(des[i]) && std::isfinite(meas[i])) << i;
      ASSERT_LE(std::abs(meas[i]), limit[j]) << i;
      if (rows[i].status == mpc::PlanStatus::safe_hold) {
        ASSERT_NEAR(des[i], rows[i].expected[j], 1e-9) << "cycle " << i << ", joint " << j;
      }
    }
  }

  const PlanCounts& plant = summary->plans;
  const PlanCounts& controller = recorder.cycle().plan_counts();
  for (const PlanCounts* c : {&plant, &controller}) {
    EXPECT_EQ(c->fallback, (kMaxBadPlans - 1) * divider);
    EXPECT_EQ(c->safe_hold, 4000 - hold_from);
    EXPECT_EQ(c->last, mpc::PlanStatus::safe_hold);
    EXPECT_EQ(c->bad_since_cycle, bad_from);
    EXPECT_EQ(c->safe_hold_since_cycle, hold_from);
  }
  EXPECT_EQ((*e)->controller().bad_plans(), (4000 - bad_from) / divider);
  const auto failure = plan_failure(plant);
  ASSERT_TRUE(failure);
  EXPECT_NE(failure->find(fmt::format("from cycle {} on; the plans were bad from cycle {} on",
                                      hold_from, bad_from)),
            std::string::npos)
      << *failure;
}

std::vector<std::string> run_args(const std::string& config, const fs::path& out) {
  return {kExe, "run", config, "--out", out.string()};
}

int run_to_end(const std::vector<std::string>& argv, const fs::path& output) {
  auto child = ChildProcess::spawn(argv, output.string());
  if (!child) return -1000;
  const auto rc = child->wait(240s);
  return rc ? *rc : -1001;
}

TEST(BadPlans, RunAndTheTwoProcessesExitOneNamingTheCycleWithTheCountsInTheirSummaries) {
  const std::string config = nan_config("processes", 0);
  const fs::path in = out_dir("run");
  ASSERT_EQ(run_to_end(run_args(config, in / "run"), in / "run.txt"), 1)
      << read_file((in / "run.txt").string());
  const std::string run_summary = read_file((in / "run" / "summary.json").string());
  const long long bad_from = json_int(run_summary, "bad_since_cycle");
  const long long hold_from = json_int(run_summary, "safe_hold_since_cycle");
  ASSERT_GT(bad_from, 0) << run_summary;
  EXPECT_EQ(hold_from, bad_from + (kMaxBadPlans - 1) * 4);
  EXPECT_EQ(json_int(run_summary, "fallback_cycles"), (kMaxBadPlans - 1) * 4);
  EXPECT_EQ(json_int(run_summary, "safe_hold_cycles"), 4000 - hold_from);
  EXPECT_EQ(json_int(run_summary, "bad_plans"), (4000 - bad_from) / 4);
  const std::string named = fmt::format(
      "failed: the run ended in a safe hold (the plant's safe torque) from cycle {} on; the plans "
      "were bad from cycle {} on",
      hold_from, bad_from);
  EXPECT_NE(read_file((in / "run.txt").string()).find(named), std::string::npos)
      << read_file((in / "run.txt").string());

  // The same over DDS in lockstep, each side counting on its own.
  const fs::path split = out_dir("dds");
  const std::vector<std::string> sets = {"--set", "transport.domain=77", "--set",
                                         "transport.timeout_ms=5000"};
  std::vector<std::string> controller_argv = {kExe, "controller", config};
  controller_argv.insert(controller_argv.end(), sets.begin(), sets.end());
  auto controller = ChildProcess::spawn(controller_argv, (split / "controller.txt").string());
  ASSERT_TRUE(controller);
  std::vector<std::string> plant_argv = {kExe, "plant", config, "--out", (split / "out").string()};
  plant_argv.insert(plant_argv.end(), sets.begin(), sets.end());
  EXPECT_EQ(run_to_end(plant_argv, split / "plant.txt"), 1)
      << read_file((split / "plant.txt").string());
  const auto controller_rc = controller->wait(60s);
  ASSERT_TRUE(controller_rc);
  const std::string controller_text = read_file((split / "controller.txt").string());
  EXPECT_EQ(*controller_rc, 1) << controller_text;
  EXPECT_NE(controller_text.find(fmt::format("plans: {} bad plans, {} commands from the last "
                                             "good plan, {} safe-hold commands",
                                             (4000 - bad_from) / 4, (kMaxBadPlans - 1) * 4,
                                             4000 - hold_from)),
            std::string::npos)
      << controller_text;
  EXPECT_NE(controller_text.find(named), std::string::npos) << controller_text;
  EXPECT_NE(read_file((split / "plant.txt").string()).find(named), std::string::npos);
  const std::string plant_summary = read_file((split / "out" / "summary.json").string());
  EXPECT_EQ(json_int(plant_summary, "bad_since_cycle"), bad_from);
  EXPECT_EQ(json_int(plant_summary, "safe_hold_since_cycle"), hold_from);
  EXPECT_EQ(json_int(plant_summary, "fallback_cycles"), (kMaxBadPlans - 1) * 4);
  EXPECT_EQ(json_int(plant_summary, "safe_hold_cycles"), 4000 - hold_from);
  // The plant applied what `ffmpc run`'s did, in every row (lockstep is the in-process run).
  const std::string header = read_file((in / "run" / "log.csv").string()).substr(0, 2000);
  std::stringstream names(header.substr(0, header.find('\n')));
  for (std::string name; std::getline(names, name, ',');) {
    const auto a = column(in / "run" / "log.csv", name);
    const auto b = column(split / "out" / "log.csv", name);
    ASSERT_EQ(a.size(), b.size()) << name;
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_TRUE(std::isfinite(b[i])) << name << " row " << i;
      ASSERT_NEAR(a[i], b[i], 1e-9) << name << " row " << i;
    }
  }
}

TEST(BadPlans, MaxBadPlansIsCheckedAndNamed) {
  const fs::path out = out_dir("check");
  EXPECT_EQ(run_to_end({kExe, "check", "configs/polishing_classical.toml", "--set",
                        "controller.max_bad_plans=0"},
                       out / "check.txt"),
            2);
  const std::string text = read_file((out / "check.txt").string());
  EXPECT_NE(text.find("--set controller.max_bad_plans=0: error: 'controller.max_bad_plans' must "
                      "be in [1, 1000000], got 0"),
            std::string::npos)
      << text;
}

// NaN for 2 calls (one bad plan), and for 2500 calls (long enough for a safe hold): each run
// commands from good plans again afterwards and exits 0.
TEST(BadPlans, ATransientFailureRecoversAndExitsZero) {
  for (const long long calls : {2LL, 2500LL}) {
    SCOPED_TRACE(fmt::format("NaN for {} calls", calls));
    const std::string config = nan_config(fmt::format("transient_{}", calls), calls);
    const fs::path out = out_dir(fmt::format("transient_{}", calls));
    EXPECT_EQ(run_to_end(run_args(config, out / "run"), out / "run.txt"), 0)
        << read_file((out / "run.txt").string());
    const std::string summary = read_file((out / "run" / "summary.json").string());
    const ffmpc::test::Json parsed = ffmpc::test::parse_json(summary);
    const ffmpc::test::Json* ended_in = ffmpc::test::find_key(parsed, "ended_in");
    EXPECT_TRUE(ended_in != nullptr && *ended_in == "good") << summary;
    EXPECT_GE(json_int(summary, "bad_plans"), 1) << summary;
    EXPECT_GT(json_int(summary, "first_bad_cycle"), 0) << summary;
    EXPECT_EQ(json_int(summary, "bad_since_cycle"), -1) << summary;
    if (calls > 2) {
      EXPECT_GT(json_int(summary, "safe_hold_cycles"), 0) << summary;
    }
  }
}

}  // namespace
}  // namespace ffmpc::experiment
