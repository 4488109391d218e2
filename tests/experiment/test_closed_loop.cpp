// Closed loops of the polishing task on the Bullet plant, through the configs users run.
#include "ffmpc/experiment/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>

#include "ffmpc/core/json.hpp"
#include "ffmpc/experiment/plans_file.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/rnea.hpp"
#include "ffmpc_test/polishing_config.hpp"

namespace ffmpc::experiment {
namespace {

namespace fs = std::filesystem;

using test::load_polishing;
using test::LoadedConfig;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("ffmpc_test_closed_loop_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct RunResult {
  RunSummary summary;
  fs::path dir;
};

RunResult run(const std::string& formulation, const std::string& tag,
              const std::vector<std::string>& overrides, const RunControl& control = {}) {
  LoadedConfig l = load_polishing(formulation, overrides);
  auto e = Experiment::from_config(l.config.root(), l.registry);
  EXPECT_TRUE(e) << e.error().to_string();
  EXPECT_TRUE(l.config.check_unknown_keys()) << l.config.check_unknown_keys().error().to_string();
  RunResult r{{}, fresh_dir(formulation + "_" + tag)};
  auto log = RunLog::create(r.dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  EXPECT_TRUE(log);
  auto s = (*e)->run(*log, control);
  EXPECT_TRUE(s) << s.error().to_string();
  r.summary = *s;
  return r;
}

// Column `name` of a log.csv, with the times.
std::vector<std::pair<double, double>> column(const fs::path& log, const std::string& name) {
  std::ifstream f(log);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  const auto it = std::ranges::find(header, name);
  EXPECT_NE(it, header.end()) << name;
  const auto index = static_cast<std::size_t>(it - header.begin());
  std::vector<std::pair<double, double>> out;
  while (std::getline(f, line)) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) fields.push_back(v);
    EXPECT_EQ(fields.size(), header.size()) << line;
    out.emplace_back(std::stod(fields[0]), std::stod(fields[index]));
  }
  return out;
}

class ClosedLoop : public ::testing::TestWithParam<const char*> {};

// 1.5 s: reach, raise weights, contact on at 1 s with the force ramp; the table is touched by
// about 1.3 s and contact must be kept from 1.4 s on.
TEST_P(ClosedLoop, ReachesTheTableAndKeepsContact) {
  const RunResult r = run(GetParam(), "contact", {"plant.duration=1.5"});
  EXPECT_TRUE(r.summary.completed);
  EXPECT_EQ(r.summary.plant_cycles, 3000);
  EXPECT_EQ(r.summary.solver.plans, 750);
  const auto force = column(r.dir / "log.csv", "lambda_true_z");
  ASSERT_EQ(force.size(), 3000u);
  double min_force = 1e9, max_force = 0.0;
  for (const auto& [t, f] : force) {
    if (t >= 1.4) {
      min_force = std::min(min_force, f);
      max_force = std::max(max_force, f);
    }
  }
  EXPECT_GT(min_force, 1.0)
      << "contact lost between 1.4 s and 1.5 s (classical touches at about 1.29 s)";
  EXPECT_LT(max_force, 200.0);
  // The ramp's reference at 1.5 s is 27.5 N.
  EXPECT_NEAR(column(r.dir / "log.csv", "lambda_ref_z").back().second, 27.5, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Formulations, ClosedLoop,
                         ::testing::Values("classical", "torque_feedback", "force_feedback"));

TEST(ClosedLoopRun, SameSeedGivesAByteIdenticalLog) {
  const RunResult a = run("force_feedback", "seed_a", {"plant.duration=0.3"});
  const RunResult b = run("force_feedback", "seed_b", {"plant.duration=0.3"});
  const std::string la = slurp(a.dir / "log.csv");
  EXPECT_GT(la.size(), 10000u);
  EXPECT_EQ(la, slurp(b.dir / "log.csv"));
  const RunResult c = run("force_feedback", "seed_c", {"plant.duration=0.3", "plant.seed=71"});
  EXPECT_NE(la, slurp(c.dir / "log.csv"));
}

// A study run without --keep-logs writes no log: the run, its metrics and solver statistics
// are those of the run that writes one.
TEST(ClosedLoopRun, ADiscardingLogWritesNoFileAndChangesNoResult) {
  const std::vector<std::string> overrides{"plant.duration=1.5", "metrics.start=1.0"};
  const RunResult kept = run("force_feedback", "kept", overrides);
  LoadedConfig l = load_polishing("force_feedback", overrides);
  auto e = Experiment::from_config(l.config.root(), l.registry);
  ASSERT_TRUE(e) << e.error().to_string();
  RunLog discarding = RunLog::discarding();
  EXPECT_TRUE(discarding.log_path().empty());
  auto s = (*e)->run(discarding, {});
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_TRUE(s->completed);
  EXPECT_GT(s->metrics.cycles, 0);
  EXPECT_EQ(s->metrics.cycles, kept.summary.metrics.cycles);
  EXPECT_EQ(s->metrics.position_error_mm, kept.summary.metrics.position_error_mm);
  EXPECT_EQ(s->metrics.force_error_n, kept.summary.metrics.force_error_n);
  EXPECT_EQ(s->metrics.force_max_n, kept.summary.metrics.force_max_n);
  EXPECT_EQ(s->metrics.torque_error_nm, kept.summary.metrics.torque_error_nm);
  EXPECT_EQ(s->solver.plans, kept.summary.solver.plans);
  EXPECT_EQ(s->solver.mean_iterations, kept.summary.solver.mean_iterations);
  EXPECT_EQ(s->solver.mean_kkt, kept.summary.solver.mean_kkt);
  EXPECT_TRUE(discarding.status());
  EXPECT_TRUE(discarding.sync());
}

// plans.bin beside the log: one record per plan (timing.csv's rows) after its header line, and
// log.csv byte-identical to the run without it (the prediction has data of its own).
TEST(ClosedLoopRun, LoggingPlansWritesARecordPerPlanAndChangesNoRow) {
  const std::vector<std::string> overrides{"plant.duration=1.2"};
  const RunResult off = run("classical", "plans_off", overrides);
  LoadedConfig l = load_polishing("classical", overrides);
  auto e = Experiment::from_config(l.config.root(), l.registry);
  ASSERT_TRUE(e) << e.error().to_string();
  const fs::path dir = fresh_dir("classical_plans_on");
  auto log = RunLog::create(dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  ASSERT_TRUE(log);
  ASSERT_TRUE(log->log_plans((*e)->controller()));
  EXPECT_EQ(log->plans_path(), dir / "plans.bin");
  auto s = (*e)->run(*log, {});
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(slurp(dir / "log.csv"), slurp(off.dir / "log.csv"));
  const std::string plans = slurp(dir / "plans.bin");
  const std::size_t header = plans.find('\n') + 1;
  const Json h = nlohmann::ordered_json::parse(plans.substr(0, header));
  EXPECT_EQ(h["format"], "ffmpc-plans");
  EXPECT_EQ(h["nodes"], 6);
  EXPECT_EQ(h["record_doubles"], 1 + 6 * (7 + 6));
  EXPECT_EQ(h["record"].size(), 79u);
  EXPECT_EQ(s->solver.plans, 600);
  EXPECT_EQ(plans.size(), header + 600u * 79u * 8u);
  EXPECT_EQ(plans.substr(0, header),
            dump_json(plans_header((*e)->controller().formulation(), 5), -1) + "\n");
}

// A plans.bin that cannot be written (here /dev/full behind the name) ends the run at the failed
// write as log.csv's does, naming the file, with the rows before it flushed.
TEST(ClosedLoopRun, AFailedPlansWriteEndsTheRunNamingTheFile) {
  LoadedConfig l = load_polishing("force_feedback", {"plant.duration=2.0"});
  auto e = Experiment::from_config(l.config.root(), l.registry);
  ASSERT_TRUE(e) << e.error().to_string();
  const fs::path dir = fresh_dir("force_feedback_plans_full");
  fs::create_symlink("/dev/full", dir / "plans.bin");
  auto log = RunLog::create(dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  ASSERT_TRUE(log);
  ASSERT_TRUE(log->log_plans((*e)->controller()));
  auto s = (*e)->run(*log, {});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().kind(), ErrorKind::io);
  EXPECT_EQ(s.error().message(),
            "cannot write '" + (dir / "plans.bin").string() + "': No space left on device");
  // It stopped at the first full buffer of records (about 100 plans, 0.2 s), not at the end.
  const auto rows = column(dir / "log.csv", "t");
  EXPECT_GT(rows.size(), 100u);
  EXPECT_LT(rows.back().first, 0.5);
}

TEST(ClosedLoopRun, StopLeavesAFlushedLogOfWhatRan) {
  std::atomic<bool> stop{false};
  RunControl control;
  control.stop = &stop;
  control.progress = [&](double t, double) {
    if (t >= 0.2) stop.store(true);
  };
  const RunResult r = run("classical", "stop", {"plant.duration=2.0"}, control);
  EXPECT_FALSE(r.summary.completed);
  EXPECT_LT(r.summary.t_end, 0.25);
  const auto rows = column(r.dir / "log.csv", "t");
  EXPECT_EQ(static_cast<std::int64_t>(rows.size()), r.summary.plant_cycles);
  EXPECT_NEAR(rows.back().first, r.summary.t_end, 1e-12);
}

// Force feedback with the constrained solver, lambda_z >= 0 and a torque limit below the peak
// the unconstrained run commands on its most loaded joint: the commanded torque keeps within
// the limit (the command is u_0*, a bounded control) and contact is kept from 1.4 s on.
TEST(ClosedLoopRun, ForceFeedbackWithTorqueLimitsKeepsWithinThemAndKeepsContact) {
  const RunResult free = run("force_feedback", "unlimited", {"plant.duration=1.5"});
  int joint = 0;
  double peak = 0.0;
  for (int j = 0; j < 6; ++j) {
    for (const auto& [t, tau] : column(free.dir / "log.csv", "tau_des_" + std::to_string(j))) {
      if (std::abs(tau) > peak) {
        peak = std::abs(tau);
        joint = j;
      }
    }
  }
  const double limit = 0.85 * peak;
  std::string limits = "controller.constraints.torque_limit=[";
  for (int j = 0; j < 6; ++j) {
    limits += (j == joint ? std::to_string(limit) : std::string("300.0")) + (j < 5 ? "," : "]");
  }
  const RunResult r =
      run("force_feedback", "limited",
          {"plant.duration=1.5", "controller.solver=\"csqp\"", "controller.constraints.torque=true",
           "controller.constraints.normal_force=true", limits});
  EXPECT_TRUE(r.summary.completed);
  const double parsed = std::stod(std::to_string(limit));
  int at_limit = 0;
  for (int j = 0; j < 6; ++j) {
    const double bound = j == joint ? parsed : 300.0;
    for (const auto& [t, tau] : column(r.dir / "log.csv", "tau_des_" + std::to_string(j))) {
      ASSERT_LE(std::abs(tau), bound + 1e-9) << "joint " << j << " at t = " << t;
      if (j == joint && std::abs(tau) > bound - 1e-6) ++at_limit;
    }
  }
  EXPECT_GT(at_limit, 0) << "the limit never bound";
  double min_force = 1e9;
  for (const auto& [t, f] : column(r.dir / "log.csv", "lambda_true_z")) {
    if (t >= 1.4) min_force = std::min(min_force, f);
  }
  EXPECT_GT(min_force, 1.0) << "contact lost between 1.4 s and 1.5 s";
}

// One push of 40 N along world y on the tool at 1.8 s for 0.2 s, in contact: log.csv carries it
// in exactly the cycles it acts, the tool leaves its reference while the commanded torques stay
// what the controller sent, and the run before the push is the run without it, row for row (the
// pushes draw from a generator of their own).
TEST(ClosedLoopRun, APushShowsInTheLogAndMovesTheToolNotTheMotorTorques) {
  const std::string push =
      "plant.disturbance=[{frame = \"contact\", start = 1.8, duration = 0.2, "
      "force = [0.0, 40.0, 0.0]}]";
  const RunResult without = run("force_feedback", "unpushed", {"plant.duration=2.3"});
  const RunResult with = run("force_feedback", "pushed", {"plant.duration=2.3", push});
  EXPECT_TRUE(with.summary.completed);
  const fs::path log = with.dir / "log.csv";
  const auto fy = column(log, "push_force_y");
  const auto fz = column(log, "push_force_z");
  const auto p_y = column(log, "p_y");
  const auto ref_y = column(log, "pref_y");
  const auto free_p_y = column(without.dir / "log.csv", "p_y");
  ASSERT_EQ(fy.size(), free_p_y.size());
  int pushed = 0;
  double before = 0.0, during = 0.0;
  for (std::size_t i = 0; i < fy.size(); ++i) {
    const double t = fy[i].first;
    // A row is logged after its step: the push acts on the steps that start in [1.8, 2.0).
    const bool in_window = t > 1.8 + 1e-9 && t < 2.0 + 1e-9;
    EXPECT_EQ(fy[i].second, in_window ? 40.0 : 0.0) << t;
    EXPECT_EQ(fz[i].second, 0.0) << t;
    if (in_window) ++pushed;
    const double error = std::abs(p_y[i].second - ref_y[i].second);
    if (t > 1.5 && t <= 1.8) before = std::max(before, error);
    if (in_window) during = std::max(during, error);
    if (t <= 1.8) {
      ASSERT_EQ(p_y[i].second, free_p_y[i].second) << t;
    }
  }
  EXPECT_EQ(pushed, 400);
  std::printf("max |p_y - pref_y|: 1.5-1.8 s %.2e m, during the push %.2e m\n", before, during);
  EXPECT_GT(during, 3.0 * before);
}

// [metrics] through a whole run, in the contact phase before the circle: periods of 0.5 s from
// 1.5 s and one push of 40 N for 0.1 s at 2.0 s. The run ends at 2.9 s, inside its third period:
// two are reported; the push's cycles, the 0.5 s after it and the rest are counted apart, and the
// push is what raises the position error.
TEST(ClosedLoopRun, MetricsReportEachPeriodAndTheCyclesOfAPush) {
  const RunResult r = run(
      "force_feedback", "periods",
      {"plant.duration=2.9", "metrics.start=1.5", "metrics.period=0.5", "metrics.push_window=0.5",
       "plant.disturbance=[{frame = \"contact\", start = 2.0, duration = 0.1, "
       "force = [0.0, 40.0, 0.0]}]"});
  ASSERT_TRUE(r.summary.completed);
  const Metrics& m = r.summary.metrics;
  ASSERT_EQ(m.periods.size(), 2u);
  EXPECT_EQ(m.periods[0].cycles, 1000u);
  EXPECT_EQ(m.periods[1].cycles, 1000u);
  ASSERT_TRUE(m.pushes.has_value());
  EXPECT_EQ(m.pushes->during.cycles, 200u);
  EXPECT_EQ(m.pushes->after.cycles, 1000u);
  EXPECT_EQ(m.pushes->during.cycles + m.pushes->after.cycles + m.pushes->clear.cycles, m.cycles);
  EXPECT_GT(m.pushes->during.position_error_mm, 1.5 * m.pushes->clear.position_error_mm);
  // The second period holds the push: its error is the larger.
  EXPECT_GT(m.periods[1].position_error_mm, 2.0 * m.periods[0].position_error_mm);
}

Error refusal(const std::string& override_text) {
  LoadedConfig l = load_polishing("force_feedback", {override_text});
  auto e = Experiment::from_config(l.config.root(), l.registry);
  if (!e) return e.error();
  auto unknown = l.config.check_unknown_keys();
  EXPECT_FALSE(unknown) << override_text << " was accepted";
  return unknown ? Error(ErrorKind::runtime, "accepted") : unknown.error();
}

TEST(ClosedLoopRun, RefusesAMissingPluginAnUnknownFrameAndAnUnknownKey) {
  const Error plugin = refusal("plant.plugin=\"sim_bulet\"");
  EXPECT_EQ(plugin.exit_code(), 2);
  EXPECT_NE(plugin.to_string().find("sim_bulet"), std::string::npos) << plugin.to_string();
  const Error formulation = refusal("controller.formulation=\"force_fedback\"");
  EXPECT_EQ(formulation.exit_code(), 2);
  const Error frame = refusal("robot.contact_frame=\"contactt\"");
  EXPECT_EQ(frame.exit_code(), 2);
  EXPECT_NE(frame.to_string().find("contactt"), std::string::npos) << frame.to_string();
  const Error solver = refusal("controller.solver=\"cqsp\"");
  EXPECT_EQ(solver.exit_code(), 2);
  EXPECT_NE(solver.to_string().find("csqp"), std::string::npos) << solver.to_string();
  const Error unenforced = refusal("controller.constraints.torque=true");
  EXPECT_EQ(unenforced.exit_code(), 2);
  EXPECT_NE(unenforced.to_string().find("csqp"), std::string::npos) << unenforced.to_string();
  const Error key = refusal("controller.horizonn=5");
  EXPECT_EQ(key.exit_code(), 2);
  EXPECT_NE(key.to_string().find("horizonn"), std::string::npos) << key.to_string();
}

// Found by fuzz_config (corpus/config/horizon_2e31.toml, filter_2e31.toml): a horizon of
// 2^31 - 1 nodes was allocated up front (checking the config ran for minutes), and a filter_size of
// 2^31 wrapped to a negative int (std::length_error out of the solver's constructor).
TEST(ClosedLoopRun, RefusesCountsTooLargeToAllocate) {
  for (const char* key :
       {"horizon", "filter_size", "max_iterations", "offline_iterations", "max_bad_plans"}) {
    const Error e = refusal(std::string("controller.") + key + "=2147483648");
    EXPECT_EQ(e.exit_code(), 2);
    EXPECT_NE(e.to_string().find(std::string("'controller.") + key + "' must be in ["),
              std::string::npos)
        << e.to_string();
  }
}

TEST(ClosedLoopRun, ABadPlantSettingNamesWhereItWasWritten) {
  const Error rate = refusal("plant.low_level_rate_hz=3000.0");
  EXPECT_EQ(rate.exit_code(), 2);
  EXPECT_TRUE(rate.to_string().starts_with("--set plant.low_level_rate_hz=3000.0: error: "))
      << rate.to_string();
  EXPECT_NE(rate.to_string().find("must divide the plant rate"), std::string::npos)
      << rate.to_string();
  // NaN, which no bound would refuse, is refused where it was written.
  const Error nan = refusal("plant.table.position=[0.65, nan, 0.01]");
  EXPECT_EQ(nan.exit_code(), 2);
  EXPECT_NE(nan.to_string().find("'plant.table.position[1]' must be a number, got nan"),
            std::string::npos)
      << nan.to_string();
}

// A controller that sends law(cycle, measurement) whatever the plan: only the plant's safety layer
// stands between it and the robot.
class ScriptedChannel final : public CommandChannel {
 public:
  using Law =
      std::function<void(std::int64_t, const plant::Measurement&, Eigen::Ref<Eigen::VectorXd>)>;
  explicit ScriptedChannel(Law law) : law_(std::move(law)) {}
  Status start(const plant::Measurement&) override { return {}; }
  Status exchange(std::int64_t i, double, const plant::Measurement& m,
                  Eigen::Ref<Eigen::VectorXd> tau) override {
    law_(i, m, tau);
    return {};
  }
  TaskReferences references() const override { return {}; }

 private:
  Law law_;
};

// Holds still at its reset state; from cycle `nan_from` on its q is NaN.
class NanPlant final : public plant::Plant {
 public:
  NanPlant(int n, int nan_from) : n_(n), nan_from_(nan_from) {}
  int nq() const override { return n_; }
  int nv() const override { return n_; }
  double rate_hz() const override { return 2000.0; }
  Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
               const Eigen::Ref<const Eigen::VectorXd>& v0) override {
    state_.time = 0.0;
    state_.q = q0;
    state_.v = v0;
    cycle_ = 0;
    return {};
  }
  void step(const Eigen::Ref<const Eigen::VectorXd>&) override {
    state_.time += 1.0 / rate_hz();
    if (++cycle_ >= nan_from_) state_.q[1] = std::nan("");
  }
  const plant::PlantState& state() const override { return state_; }

 private:
  int n_, nan_from_, cycle_ = 0;
  plant::PlantState state_;
};

struct ScriptedRun {
  Result<RunSummary> summary;
  fs::path dir;
  Eigen::VectorXd limit;
};

ScriptedRun run_scripted(const std::string& tag, const std::vector<std::string>& overrides,
                         const std::function<ScriptedChannel::Law(const Experiment&)>& make_law,
                         const std::function<void(plugin::Registry&)>& add_plugins = {}) {
  LoadedConfig l = load_polishing("classical", overrides);
  if (add_plugins) add_plugins(l.registry);
  auto e = Experiment::from_config(l.config.root(), l.registry);
  EXPECT_TRUE(e) << e.error().to_string();
  ScriptedRun r{fail(ErrorKind::runtime, "not run"), fresh_dir("scripted_" + tag),
                (*e)->robot().model->effort_limit};
  auto log = RunLog::create(r.dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  EXPECT_TRUE(log);
  ScriptedChannel channel(make_law(**e));
  r.summary = run_closed_loop((*e)->plant_side(), channel, *log);
  return r;
}

// The largest |column_i| / limit_i over every row of log.csv, for tau_meas_* or tau_requested_*.
double worst_ratio(const ScriptedRun& r, const std::string& prefix) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < r.limit.size(); ++i) {
    const auto rows = column(r.dir / "log.csv", prefix + std::to_string(i));
    EXPECT_FALSE(rows.empty());
    for (const auto& [t, x] : rows) worst = std::max(worst, std::abs(x) / r.limit[i]);
  }
  return worst;
}

// Gravity compensation at the measured q for 0.1 s, then 10x the effort limits: every such
// command is rejected, the plant keeps the last accepted one, and no row applies more than the
// limits.
TEST(PlantSafety, InProcessTenTimesTheLimitsAreRejectedAndNeverApplied) {
  const ScriptedRun r = run_scripted("ten_times", {"plant.duration=0.5"}, [](const Experiment& e) {
    auto data = std::make_shared<multibody::Data>(*e.robot().model);
    const auto model = e.robot().model;
    return [model, data](std::int64_t i, const plant::Measurement& m,
                         Eigen::Ref<Eigen::VectorXd> tau) {
      if (i < 200) {
        tau = multibody::compute_generalized_gravity(*model, *data, m.q);
      } else {
        tau = 10.0 * model->effort_limit;
      }
    };
  });
  ASSERT_TRUE(r.summary) << r.summary.error().to_string();
  EXPECT_LE(worst_ratio(r, "tau_meas_"), 1.0);
  ASSERT_TRUE(r.summary->safety);
  EXPECT_EQ(r.summary->safety->rejected_commands, 800);
  EXPECT_TRUE(r.summary->safety->command_accepted);
}

// A 5 Hz square wave at the limits: clamped in every row (the requested torque goes beyond), and
// the arm flung past a joint limit ends in safe mode: the run fails the safety rules.
TEST(PlantSafety, InProcessASquareWaveAtTheLimitsIsClampedInEveryRow) {
  const ScriptedRun r = run_scripted("square", {"plant.duration=0.5"}, [](const Experiment& e) {
    const Eigen::VectorXd limit = e.robot().model->effort_limit;
    return [limit](std::int64_t i, const plant::Measurement&, Eigen::Ref<Eigen::VectorXd> tau) {
      tau = ((i / 200) % 2 == 0 ? 1.0 : -1.0) * limit;
    };
  });
  ASSERT_TRUE(r.summary) << r.summary.error().to_string();
  EXPECT_LE(worst_ratio(r, "tau_meas_"), 1.0);
  EXPECT_GT(worst_ratio(r, "tau_requested_"), 1.0) << "the clamp had nothing to do";
  ASSERT_TRUE(r.summary->safety);
  EXPECT_GT(r.summary->safety->clamped_cycles, 0);
  EXPECT_TRUE(safety_failure(*r.summary));
}

// A NaN command, or a NaN measurement, ends the run with an error naming the cycle; the rows
// before it are in log.csv.
TEST(ClosedLoopRun, ANonFiniteCommandOrMeasurementEndsTheRunNamingTheCycle) {
  const ScriptedRun command =
      run_scripted("nan_command", {"plant.duration=0.5"}, [](const Experiment&) {
        return [](std::int64_t i, const plant::Measurement&, Eigen::Ref<Eigen::VectorXd> tau) {
          tau.setZero();
          if (i == 123) tau[2] = std::nan("");
        };
      });
  ASSERT_FALSE(command.summary);
  EXPECT_NE(command.summary.error().message().find("cycle 123 (t = 0.0615 s): the controller's "
                                                   "command is not finite"),
            std::string::npos)
      << command.summary.error().message();
  EXPECT_EQ(column(command.dir / "log.csv", "t").size(), 123u);

  // A plant whose q turns NaN at cycle 150.
  const ScriptedRun measured = run_scripted(
      "nan_measurement", {"plant.duration=0.5", "plant.plugin=nan_plant"},
      [](const Experiment&) {
        return [](std::int64_t, const plant::Measurement&, Eigen::Ref<Eigen::VectorXd> tau) {
          tau.setZero();
        };
      },
      [](plugin::Registry& registry) {
        registry.add<plant::Plant>(
            "nan_plant",
            [](const ConfigView&,
               const plant::PlantSetup& setup) -> Result<std::unique_ptr<plant::Plant>> {
              return std::make_unique<NanPlant>(setup.model->nv, 150);
            });
      });
  ASSERT_FALSE(measured.summary);
  const std::string text = measured.summary.error().message();
  EXPECT_NE(text.find("the plant's measurement has a non-finite"), std::string::npos) << text;
  const std::regex cycle("^cycle ([0-9]+) ");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, cycle)) << text;
  EXPECT_GE(std::stoi(m[1]), 150);
  EXPECT_EQ(column(measured.dir / "log.csv", "t").size(),
            static_cast<std::size_t>(std::stoi(m[1])));
}

}  // namespace
}  // namespace ffmpc::experiment
