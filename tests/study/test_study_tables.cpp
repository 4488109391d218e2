// The study's statistics and files from synthetic run outcomes: Tables II-IV as the reference
// computed them (mean, population std, max over runs; Table IV paired by seed and tilt), failed
// runs kept out of the statistics but counted, and the study config refused when wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "ffmpc/experiment/study.hpp"
#include "json_reader.hpp"

namespace ffmpc::experiment {
namespace {

RunOutcome outcome(std::string formulation, bool pid, std::int64_t seed, double tilt, double ep,
                   double el, double lmax, double tb, double et, bool ok = true) {
  RunOutcome o;
  o.run.formulation = std::move(formulation);
  o.run.pid = pid;
  o.run.seed = seed;
  o.run.tilt_deg = tilt;
  o.run.config = "polishing.toml";
  o.ok = ok;
  if (!ok) o.error = "broken";
  o.metrics.position_error_mm = ep;
  o.metrics.force_error_n = el;
  o.metrics.force_max_n = lmax;
  o.metrics.break_pct = tb;
  o.metrics.torque_error_nm = et;
  return o;
}

TEST(StudyTables, MeanPopulationStdAndMaxima) {
  const Stat s = mean_std(std::vector<double>{1.0, 2.0, 3.0, 6.0});
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt((4.0 + 1.0 + 0.0 + 9.0) / 4.0));  // ddof = 0, as numpy

  const std::vector<RunOutcome> runs = {
      outcome("force_feedback", true, 1, 2.0, 3.0, 2.0, 60.0, 0.0, 0.4),
      outcome("force_feedback", true, 2, 2.0, 5.0, 4.0, 70.0, 1.0, 0.6),
      outcome("force_feedback", false, 1, 2.0, 4.0, 10.0, 80.0, 0.0, 2.4),
      outcome("force_feedback", false, 2, 2.0, 4.0, 13.0, 50.0, 3.0, 2.8),
      outcome("classical", true, 1, 2.0, 7.0, 15.0, 100.0, 0.0, 0.3),
      outcome("classical", true, 2, 2.0, 0.0, 0.0, 900.0, 99.0, 0.0, false),
      outcome("classical", false, 1, 2.0, 6.0, 25.0, 55.0, 0.5, 2.5),
      outcome("classical", false, 2, 2.0, 6.0, 27.0, 59.0, 0.0, 2.7)};
  const StudyTables t = compute_tables(runs);
  // The paper's column order, whatever the order of the runs.
  ASSERT_EQ(t.formulations, (std::vector<std::string>{"classical", "force_feedback"}));
  const ControllerStats& ff = t.with_pid.at("force_feedback");
  EXPECT_EQ(ff.runs, 2U);
  EXPECT_DOUBLE_EQ(ff.position_mm.mean, 4.0);
  EXPECT_DOUBLE_EQ(ff.position_mm.std, 1.0);
  EXPECT_DOUBLE_EQ(ff.force_n.mean, 3.0);
  EXPECT_DOUBLE_EQ(ff.torque_nm.mean, 0.5);
  EXPECT_DOUBLE_EQ(ff.force_max_n, 70.0);
  EXPECT_DOUBLE_EQ(ff.break_pct, 1.0);
  // A failed run is counted, and stays out of every statistic (its 900 N would be the max).
  const ControllerStats& cl = t.with_pid.at("classical");
  EXPECT_EQ(cl.runs, 1U);
  EXPECT_EQ(cl.failed, 1U);
  EXPECT_DOUBLE_EQ(cl.force_max_n, 100.0);
  EXPECT_DOUBLE_EQ(cl.break_pct, 0.0);
  // Table IV pairs (seed, tilt): force-feedback 10 - 2 = 8 and 13 - 4 = 9.
  const ControllerDelta& d = t.table_iv.at("force_feedback");
  EXPECT_EQ(d.pairs, 2U);
  EXPECT_DOUBLE_EQ(d.force_n.mean, 8.5);
  EXPECT_DOUBLE_EQ(d.force_n.std, 0.5);
  EXPECT_DOUBLE_EQ(d.torque_nm.mean, 2.1);
  // Classical: only seed 1 has both runs.
  EXPECT_EQ(t.table_iv.at("classical").pairs, 1U);
  EXPECT_DOUBLE_EQ(t.table_iv.at("classical").force_n.mean, 10.0);

  // study.json holds the same numbers, and null metrics for the failed run.
  const test::Json json = test::parse_json(study_json({"study.toml", 1.0, 2, {}}, t, runs));
  const test::Json& cell = json["tables"]["with_pid"]["force_feedback"];
  EXPECT_DOUBLE_EQ(cell["E_P_mm"]["mean"].number(), 4.0);
  EXPECT_DOUBLE_EQ(cell["lambda_max_N"].number(), 70.0);
  EXPECT_DOUBLE_EQ(json["tables"]["table_iv"]["force_feedback"]["dE_lambda_N"]["std"].number(),
                   0.5);
  ASSERT_EQ(json["runs"].array().size(), runs.size());
  EXPECT_FALSE(json["runs"].array()[5]["ok"].boolean());
  EXPECT_TRUE(json["runs"].array()[5]["E_lambda_N"].is_null());
  EXPECT_EQ(json["runs"].array()[5]["error"].string(), "broken");
  EXPECT_EQ(json["study"]["failed"].number(), 1.0);

  const std::string md = tables_markdown({"study.toml", 1.0, 2, {}}, t, runs);
  EXPECT_NE(md.find("Table II"), std::string::npos);
  EXPECT_NE(md.find("| 3.00 ± 1.00 | 2.04 ± 0.01 |"), std::string::npos) << md;
  EXPECT_NE(md.find("classical-pid-s2-t+2: broken"), std::string::npos) << md;
}

// A study of one seed, one tilt and the PID over `configs` (the inside of a TOML array), with
// `rest` from line 7 on (line 1 is empty, as in a raw string that starts with a newline).
std::string one_seed_study(const std::string& configs, const std::string& rest) {
  return "\n[study]\nconfigs = [" + configs + "]\npid = [true]\nseeds = [1]\ntilts_deg = [0.0]\n" +
         rest;
}

class StudyConfig : public ::testing::Test {
 protected:
  Result<StudyPlan> read(const std::string& body) {
    const auto path = std::filesystem::current_path() / "configs" / "study_test_tmp.toml";
    auto config = Config::parse(body, path.string());
    if (!config) return std::unexpected(config.error());
    config_ = std::make_unique<Config>(std::move(*config));
    return read_study(config_->root());
  }
  std::unique_ptr<Config> config_;
};

TEST_F(StudyConfig, ReadsTheProjectStudyAndExpandsIt) {
  auto config = Config::load("configs/study.toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto plan = read_study(config->root());
  ASSERT_TRUE(plan) << plan.error().to_string();
  EXPECT_EQ(plan->configs.size(), 3U);
  EXPECT_EQ(plan->pid, (std::vector<bool>{true, false}));
  EXPECT_EQ(plan->seeds, (std::vector<std::int64_t>{19, 71, 89, 83, 41, 73, 17, 47, 29, 7}));
  EXPECT_EQ(plan->tilts_deg, (std::vector<double>{6, 4, 2, 0, -2, -4, -6}));
  auto runs = expand_study(*plan);
  ASSERT_TRUE(runs) << runs.error().to_string();
  ASSERT_EQ(runs->size(), 420U);
  EXPECT_EQ(runs->front().formulation, "classical");
  EXPECT_EQ(runs->back().formulation, "force_feedback");
  EXPECT_EQ(runs->back().name(), "force_feedback-nopid-s7-t-6");
  EXPECT_EQ(runs->front().overrides(),
            (std::vector<std::string>{"plant.pid.enabled=true", "plant.seed=19",
                                      "plant.table.tilt_deg=6.0"}));
  EXPECT_TRUE(config->check_unknown_keys());
}

TEST_F(StudyConfig, RefusesAMissingConfigEmptySeedsAndNonBooleanPid) {
  const std::string head = "[study]\nconfigs = [\"polishing_classical.toml\"]\n";
  auto missing = read(
      "[study]\nconfigs = [\"nope.toml\"]\npid = [true]\nseeds = [1]\n"
      "tilts_deg = [0.0]\n");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().to_string().find("nope.toml"), std::string::npos);
  EXPECT_NE(missing.error().to_string().find(":2:"), std::string::npos)
      << missing.error().to_string();
  auto empty = read(head + "pid = [true]\nseeds = []\ntilts_deg = [0.0]\n");
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().to_string().find("seeds"), std::string::npos);
  auto pid = read(head + "pid = [1, 0]\nseeds = [1]\ntilts_deg = [0.0]\n");
  ASSERT_FALSE(pid);
  EXPECT_NE(pid.error().to_string().find("boolean"), std::string::npos) << pid.error().to_string();
}

TEST_F(StudyConfig, ReadsTheTunedStudy) {
  auto config = Config::load("configs/study_tuned.toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto plan = read_study(config->root());
  ASSERT_TRUE(plan) << plan.error().to_string();
  EXPECT_EQ(plan->overrides_for.size(), 3U);
  auto runs = expand_study(*plan);
  ASSERT_TRUE(runs) << runs.error().to_string();
  EXPECT_EQ(runs->size(), 420U);
  // The `cost.N` / `task.phase.N` indices point at the terms the tuning scaled (an index off by
  // one would silently retune another term).
  for (const StudyRun& run : {runs->front(), (*runs)[140], runs->back()}) {
    auto c = Config::load(run.config);
    ASSERT_TRUE(c) << c.error().to_string();
    auto costs = c->root().tables("cost");
    auto task = c->root().table("task");
    ASSERT_TRUE(costs && task);
    auto phases = task->tables("phase");
    ASSERT_TRUE(phases);
    for (const std::string& o : plan->overrides_for.at(run.formulation)) {
      const auto index = [&](std::size_t from) { return std::stoul(o.substr(from)); };
      if (o.starts_with("cost.")) {
        auto name = (*costs)[index(5)].get_string("name");
        ASSERT_TRUE(name);
        EXPECT_TRUE(*name == "force" || *name == "torque_reg") << run.formulation << ": " << o;
      } else {
        ASSERT_TRUE(o.starts_with("task.phase.")) << o;
        auto name = (*phases)[index(11)].get_string("name");
        ASSERT_TRUE(name);
        EXPECT_EQ(*name, "circle") << run.formulation << ": " << o;
      }
    }
  }
  EXPECT_TRUE(config->check_unknown_keys());
}

TEST_F(StudyConfig, SetForOverridesOneFormulationsRunsOnly) {
  auto plan = read(one_seed_study(R"("polishing_classical.toml", "polishing_force_feedback.toml")",
                                  R"(set = ["plant.duration=3.0"]
[study.set_for]
force_feedback = ["cost.6.weight=0.03", "cost.7.weight=1e-6"]
)"));
  ASSERT_TRUE(plan) << plan.error().to_string();
  EXPECT_EQ(
      plan->overrides_of("force_feedback"),
      (std::vector<std::string>{"plant.duration=3.0", "cost.6.weight=0.03", "cost.7.weight=1e-6"}));
  EXPECT_EQ(plan->overrides_of("classical"), (std::vector<std::string>{"plant.duration=3.0"}));
  auto runs = expand_study(*plan);
  ASSERT_TRUE(runs) << runs.error().to_string();
  EXPECT_EQ(runs->size(), 2U);
  EXPECT_TRUE(config_->check_unknown_keys());
}

TEST_F(StudyConfig, AnErrorAboutAnOverrideNamesWhereTheStudyWroteIt) {
  auto plan = read(one_seed_study(R"("polishing_classical.toml", "polishing_force_feedback.toml")",
                                  R"(set = ["plant.duration=3.0",
       "controller.horizn=10"]
[study.set_for]
force_feedback = ["cost.6.wieght=0.03"]
)"));
  ASSERT_TRUE(plan) << plan.error().to_string();
  // The error a run's config gives for an unknown key an override added.
  const auto unknown_key_of = [](const std::string& assignment) {
    auto config = Config::parse("[controller]\nhorizon = 5\n", "c.toml");
    EXPECT_TRUE(config);
    EXPECT_TRUE(config->apply_override(assignment));
    (void)config->root().table("controller")->get_int("horizon");
    auto s = config->check_unknown_keys();
    EXPECT_FALSE(s);
    return s.error();
  };
  const std::string study_file =
      (std::filesystem::current_path() / "configs" / "study_test_tmp.toml").string();
  const std::string set = plan->locate(unknown_key_of("controller.horizn=10")).to_string();
  EXPECT_TRUE(set.starts_with("--set controller.horizn=10: error: unknown key 'horizn'")) << set;
  EXPECT_NE(
      set.find("note: 'controller.horizn=10' is an entry of study.set in " + study_file + ":7:7"),
      std::string::npos)
      << set;
  // A command line's --set is not the study's.
  const std::string own = plan->locate(unknown_key_of("controller.horizonn=3")).to_string();
  EXPECT_EQ(own.find("is an entry of"), std::string::npos) << own;
  const Error in_set_for =
      Error(ErrorKind::config, "unknown key 'wieght'").at("--set cost.6.wieght=0.03");
  const std::string ff = plan->locate(in_set_for).to_string();
  EXPECT_NE(ff.find("is an entry of study.set_for.force_feedback in " + study_file + ":10:18"),
            std::string::npos)
      << ff;
  // An error from elsewhere is left as it was.
  const Error other = Error(ErrorKind::config, "bad").at("c.toml", 3, 1);
  EXPECT_EQ(plan->locate(other).to_string(), other.to_string());
}

TEST_F(StudyConfig, SetForRefusesAFormulationNoConfigHas) {
  auto plan = read(one_seed_study(R"("polishing_classical.toml", "polishing_force_feedback.toml")",
                                  R"(set_for.force_feedbak = ["cost.6.weight=0.03"]
)"));
  ASSERT_TRUE(plan) << plan.error().to_string();
  auto runs = expand_study(*plan);
  ASSERT_FALSE(runs);
  const std::string message = runs.error().to_string();
  EXPECT_NE(message.find("study.set_for.force_feedbak"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'force_feedback'"), std::string::npos) << message;

  // An override that does not apply to a config is reported where the study wrote it.
  auto out_of_range =
      read(one_seed_study(R"("polishing_classical.toml", "polishing_force_feedback.toml")",
                          R"(set_for.force_feedback = ["cost.20.weight=0.03"]
)"));
  ASSERT_TRUE(out_of_range) << out_of_range.error().to_string();
  auto refused = expand_study(*out_of_range);
  ASSERT_FALSE(refused);
  const std::string where = refused.error().to_string();
  EXPECT_NE(where.find("study_test_tmp.toml:7:"), std::string::npos) << where;
  EXPECT_NE(where.find("'cost' has 8 entries, '20' is not one of them"), std::string::npos)
      << where;
  EXPECT_NE(where.find("while applying study.set_for.force_feedback to"), std::string::npos)
      << where;
  EXPECT_NE(where.find("polishing_force_feedback.toml"), std::string::npos) << where;
  auto malformed = read(one_seed_study(R"("polishing_classical.toml")", R"(set = ["plant.duration"]
)"));
  ASSERT_TRUE(malformed) << malformed.error().to_string();
  auto unapplied = expand_study(*malformed);
  ASSERT_FALSE(unapplied);
  EXPECT_TRUE(unapplied.error().to_string().starts_with(
      (std::filesystem::current_path() / "configs" / "study_test_tmp.toml").string() + ":7:7: "))
      << unapplied.error().to_string();
  EXPECT_NE(unapplied.error().to_string().find("while applying study.set to"), std::string::npos)
      << unapplied.error().to_string();

  auto wrong_type =
      read(one_seed_study(R"("polishing_classical.toml")", R"(set_for.classical = "cost.6.weight=3"
)"));
  ASSERT_FALSE(wrong_type);
  EXPECT_NE(wrong_type.error().to_string().find("set_for.classical"), std::string::npos)
      << wrong_type.error().to_string();
}

}  // namespace
}  // namespace ffmpc::experiment
