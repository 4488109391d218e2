// The study's statistics and files from synthetic run outcomes: Tables II-IV as the reference
// computed them (mean, population std, max over runs; Table IV paired by seed and tilt), failed
// runs kept out of the statistics but counted, and the study config refused when wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "ffmpc/experiment/study.hpp"
#include "ffmpc_test/json.hpp"

namespace ffmpc::experiment {
namespace {

RunOutcome outcome(std::string formulation, bool pid, std::int64_t seed, double tilt, double ep,
                   double el, double lmax, double tb, double et, bool ok = true) {
  RunOutcome o;
  o.run.variant_name = formulation;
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
  // Rows in the order of the runs.
  ASSERT_EQ(t.rows, (std::vector<std::string>{"force_feedback", "classical"}));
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
  const test::Json& cell = json.at("tables").at("with_pid").at("force_feedback");
  EXPECT_DOUBLE_EQ(cell.at("E_P_mm").at("mean").get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(cell.at("lambda_max_N").get<double>(), 70.0);
  EXPECT_DOUBLE_EQ(json.at("tables")
                       .at("table_iv")
                       .at("force_feedback")
                       .at("dE_lambda_N")
                       .at("std")
                       .get<double>(),
                   0.5);
  ASSERT_EQ(json.at("runs").size(), runs.size());
  EXPECT_FALSE(json.at("runs")[5].at("ok").get<bool>());
  EXPECT_TRUE(json.at("runs")[5].at("E_lambda_N").is_null());
  EXPECT_EQ(json.at("runs")[5].at("error").get<std::string>(), "broken");
  EXPECT_EQ(json.at("study").at("failed").get<double>(), 1.0);

  // The paper's numbers come from the data file, looked up by each row's formulation.
  auto paper = read_paper_tables("configs/paper_tables.toml");
  ASSERT_TRUE(paper) << paper.error().to_string();
  StudyInfo info{"study.toml", 1.0, 2, {}};
  info.paper = &*paper;
  const std::string md = tables_markdown(info, t, runs);
  EXPECT_NE(md.find("Table II"), std::string::npos);
  EXPECT_NE(md.find("| 3.00 ± 1.00 | 2.04 ± 0.01 |"), std::string::npos) << md;
  EXPECT_NE(md.find("classical-pid-s2-t+2: broken"), std::string::npos) << md;
  EXPECT_NE(md.find("| force_feedback | 2 | 8.50 ± 0.50 | 8.51 ± 1.87 |"), std::string::npos) << md;
  // Without a paper file, ours only.
  const std::string ours = tables_markdown({"study.toml", 1.0, 2, {}}, t, runs);
  EXPECT_EQ(ours.find("paper |"), std::string::npos) << ours;
  EXPECT_EQ(ours.find("2.04"), std::string::npos) << ours;

  // A study with the PID only prints the with-PID tables: no empty Table II, no Table IV.
  std::vector<RunOutcome> with_pid;
  for (const RunOutcome& o : runs) {
    if (o.run.pid) with_pid.push_back(o);
  }
  const std::string pid_only = tables_markdown(info, compute_tables(with_pid), with_pid);
  EXPECT_NE(pid_only.find("With the low-level torque PID"), std::string::npos) << pid_only;
  EXPECT_NE(pid_only.find("E_λ (N) per tilt, with the PID"), std::string::npos) << pid_only;
  EXPECT_EQ(pid_only.find("Without the low-level torque PID"), std::string::npos) << pid_only;
  EXPECT_EQ(pid_only.find("Table IV"), std::string::npos) << pid_only;
  EXPECT_EQ(pid_only.find("without the PID"), std::string::npos) << pid_only;
  EXPECT_NE(pid_only.find("classical-pid-s2-t+2: broken"), std::string::npos) << pid_only;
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
  ASSERT_EQ(plan->variants.size(), 3U);
  EXPECT_EQ(plan->variants[1].name, "torque_feedback");
  EXPECT_EQ(plan->variants[1].config.filename(), "polishing_torque_feedback.toml");
  EXPECT_EQ(plan->pid, (std::vector<bool>{true, false}));
  EXPECT_EQ(plan->seeds, (std::vector<std::int64_t>{19, 71, 89, 83, 41, 73, 17, 47, 29, 7}));
  EXPECT_EQ(plan->tilts_deg, (std::vector<double>{6, 4, 2, 0, -2, -4, -6}));
  EXPECT_EQ(plan->paper_tables.filename(), "paper_tables.toml");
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
  EXPECT_TRUE(read_paper_tables(plan->paper_tables));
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
  auto none = read("[study]\npid = [true]\nseeds = [1]\ntilts_deg = [0.0]\n");
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().to_string().find("no [[study.variant]]"), std::string::npos)
      << none.error().to_string();
}

TEST_F(StudyConfig, ReadsTheTunedStudy) {
  auto config = Config::load("configs/study_tuned.toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto plan = read_study(config->root());
  ASSERT_TRUE(plan) << plan.error().to_string();
  ASSERT_EQ(plan->variants.size(), 3U);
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
    ASSERT_FALSE(plan->variants[run.variant].overrides.empty());
    for (const std::string& o : plan->variants[run.variant].overrides) {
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

// Two variants of one config, one with its own overrides: two rows, disjoint folders.
TEST_F(StudyConfig, AVariantsSetOverridesItsRunsOnly) {
  auto plan = read(one_seed_study(R"("polishing_force_feedback.toml")",
                                  R"(set = ["plant.duration=3.0"]
[[study.variant]]
name = "force_feedback_tuned"
config = "polishing_force_feedback.toml"
set = ["cost.6.weight=0.03", "cost.7.weight=1e-6"]
)"));
  ASSERT_TRUE(plan) << plan.error().to_string();
  ASSERT_EQ(plan->variants.size(), 2U);
  EXPECT_EQ(plan->variants[0].name, "polishing_force_feedback");
  EXPECT_EQ(
      plan->overrides_of(plan->variants[1]),
      (std::vector<std::string>{"plant.duration=3.0", "cost.6.weight=0.03", "cost.7.weight=1e-6"}));
  EXPECT_EQ(plan->overrides_of(plan->variants[0]),
            (std::vector<std::string>{"plant.duration=3.0"}));
  auto runs = expand_study(*plan);
  ASSERT_TRUE(runs) << runs.error().to_string();
  ASSERT_EQ(runs->size(), 2U);
  EXPECT_EQ((*runs)[0].name(), "polishing_force_feedback-pid-s1-t0");
  EXPECT_EQ((*runs)[1].name(), "force_feedback_tuned-pid-s1-t0");
  EXPECT_EQ((*runs)[1].formulation, "force_feedback");
  EXPECT_EQ(plan->overrides_of((*runs)[1], {})[2], "cost.7.weight=1e-6");
  EXPECT_TRUE(config_->check_unknown_keys());
}

TEST_F(StudyConfig, TwoVariantsWithOneNameOrTwoRunsInOneFolderAreRefused) {
  auto twice = read(one_seed_study(R"("polishing_classical.toml")", R"(
[[study.variant]]
name = "polishing_classical"
config = "polishing_force_feedback.toml"
)"));
  ASSERT_FALSE(twice);
  const std::string message = twice.error().to_string();
  EXPECT_NE(message.find("study_test_tmp.toml:9:8: error: two variants are named "
                         "'polishing_classical' (the other at "),
            std::string::npos)
      << message;
  auto slash = read(one_seed_study(R"()", R"(
[[study.variant]]
name = "a/b"
config = "polishing_force_feedback.toml"
)"));
  ASSERT_FALSE(slash);
  EXPECT_NE(slash.error().to_string().find("'study.variant[0].name' must be a non-empty name"),
            std::string::npos)
      << slash.error().to_string();
  auto unknown = read(one_seed_study(R"()", R"(
[[study.variant]]
name = "a"
config = "polishing_force_feedback.toml"
sett = []
)"));
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().to_string().find("unknown key 'sett'"), std::string::npos)
      << unknown.error().to_string();
  // A seed listed twice: two runs would write into one folder.
  auto seeds = read(
      "[study]\nconfigs = [\"polishing_classical.toml\"]\npid = [true]\nseeds = [3, 3]\n"
      "tilts_deg = [0.0]\n");
  ASSERT_TRUE(seeds) << seeds.error().to_string();
  auto runs = expand_study(*seeds);
  ASSERT_FALSE(runs);
  EXPECT_NE(runs.error().to_string().find(
                "runs 1 and 2 of the study would share the folder 'polishing_classical-pid-s3-t0'"),
            std::string::npos)
      << runs.error().to_string();
}

TEST_F(StudyConfig, SetForIsAnErrorNamingTheVariant) {
  auto plan = read(one_seed_study(R"("polishing_force_feedback.toml")",
                                  R"(set_for.force_feedback = ["cost.6.weight=0.03"]
)"));
  ASSERT_FALSE(plan);
  const std::string message = plan.error().to_string();
  EXPECT_NE(message.find("study_test_tmp.toml:7:"), std::string::npos) << message;
  EXPECT_NE(message.find("'study.set_for' is replaced by [[study.variant]]"), std::string::npos)
      << message;
}

TEST_F(StudyConfig, AnErrorAboutAnOverrideNamesWhereTheStudyWroteIt) {
  auto plan = read(one_seed_study(R"("polishing_classical.toml")",
                                  R"(set = ["plant.duration=3.0",
       "controller.horizn=10"]
[[study.variant]]
name = "ff"
config = "polishing_force_feedback.toml"
set = ["cost.6.wieght=0.03"]
[study.sweep]
"controller.dtt" = [0.01]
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
  const Error in_variant =
      Error(ErrorKind::config, "unknown key 'wieght'").at("--set cost.6.wieght=0.03");
  const std::string ff = plan->locate(in_variant).to_string();
  EXPECT_NE(ff.find("is an entry of the set of variant 'ff' in " + study_file + ":12:7"),
            std::string::npos)
      << ff;
  const std::string swept = plan->locate(unknown_key_of("controller.dtt=0.01")).to_string();
  EXPECT_NE(swept.find("is an entry of study.sweep in " + study_file + ":14:20"), std::string::npos)
      << swept;
  // An error from elsewhere is left as it was.
  const Error other = Error(ErrorKind::config, "bad").at("c.toml", 3, 1);
  EXPECT_EQ(plan->locate(other).to_string(), other.to_string());
}

TEST_F(StudyConfig, AnOverrideThatDoesNotApplyIsReportedWhereTheStudyWroteIt) {
  auto out_of_range = read(one_seed_study(R"()", R"(
[[study.variant]]
name = "ff"
config = "polishing_force_feedback.toml"
set = ["cost.20.weight=0.03"]
)"));
  ASSERT_TRUE(out_of_range) << out_of_range.error().to_string();
  auto refused = expand_study(*out_of_range);
  ASSERT_FALSE(refused);
  const std::string where = refused.error().to_string();
  EXPECT_NE(where.find("study_test_tmp.toml:11:7:"), std::string::npos) << where;
  EXPECT_NE(where.find("'cost' has 8 entries, '20' is not one of them"), std::string::npos)
      << where;
  EXPECT_NE(where.find("while applying the set of variant 'ff' to"), std::string::npos) << where;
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
  auto sweep = read(one_seed_study(R"("polishing_force_feedback.toml")", R"([study.sweep]
"cost.20.weight" = [1.0]
)"));
  ASSERT_TRUE(sweep) << sweep.error().to_string();
  auto bad_point = expand_study(*sweep);
  ASSERT_FALSE(bad_point);
  EXPECT_NE(bad_point.error().to_string().find("study_test_tmp.toml:8:20:"), std::string::npos)
      << bad_point.error().to_string();
  EXPECT_NE(bad_point.error().to_string().find("while applying study.sweep.\"cost.20.weight\""),
            std::string::npos)
      << bad_point.error().to_string();
}

// [study.sweep]: the cross product of its keys, one row per (variant, point), each point's
// assignments after the variant's own and before the command line's.
TEST_F(StudyConfig, ASweepCrossesItsKeysWithEveryVariant) {
  auto plan = read(one_seed_study(R"("polishing_classical.toml", "polishing_force_feedback.toml")",
                                  R"([study.sweep]
"controller.horizon" = [5, 10]
"task.circle.omega" = [3.0, 6.0, 9.0]
)"));
  ASSERT_TRUE(plan) << plan.error().to_string();
  ASSERT_EQ(plan->sweep.size(), 2U);
  EXPECT_EQ(plan->sweep[0].values, (std::vector<std::string>{"5", "10"}));
  auto runs = expand_study(*plan);
  ASSERT_TRUE(runs) << runs.error().to_string();
  ASSERT_EQ(runs->size(), 12U);
  const StudyRun& run = (*runs)[7];  // force_feedback, the second point: horizon 5, omega 6
  EXPECT_EQ(run.variant_name, "polishing_force_feedback");
  EXPECT_EQ(run.sweep, (std::vector<std::string>{"controller.horizon=5", "task.circle.omega=6.0"}));
  EXPECT_EQ(run.row(), "polishing_force_feedback controller.horizon=5, task.circle.omega=6.0");
  EXPECT_EQ(run.name(),
            "polishing_force_feedback-controller.horizon=5-task.circle.omega=6.0-pid-s1-t0");
  const std::vector<std::string> extra{"plant.duration=4.0"};
  EXPECT_EQ(plan->overrides_of(run, extra),
            (std::vector<std::string>{"controller.horizon=5", "task.circle.omega=6.0",
                                      "plant.duration=4.0", "plant.pid.enabled=true",
                                      "plant.seed=1", "plant.table.tilt_deg=0.0"}));
  std::vector<RunOutcome> outcomes;
  for (const StudyRun& r : *runs) {
    RunOutcome o;
    o.run = r;
    o.ok = true;
    outcomes.push_back(o);
  }
  const StudyTables tables = compute_tables(outcomes);
  ASSERT_EQ(tables.rows.size(), 12U);
  EXPECT_EQ(tables.rows[7], run.row());
  EXPECT_EQ(tables.row_info.at(run.row()).formulation, "force_feedback");
  const test::Json json = test::parse_json(study_json({"s.toml", 1.0, 1, {}}, tables, outcomes));
  EXPECT_EQ(json.at("rows")[7].at("sweep").at("controller.horizon").get<double>(), 5.0);
  EXPECT_EQ(json.at("runs")[7].at("sweep").at("task.circle.omega").get<double>(), 6.0);
  EXPECT_EQ(json.at("runs")[7].at("variant").get<std::string>(), "polishing_force_feedback");

  for (const auto& [body, needle] : std::vector<std::pair<std::string, std::string>>{
           {"[study.sweep]\n\"plant.seed\" = [1, 2]\n",
            "'study.sweep.plant.seed' is set by study.seeds"},
           {"[study.sweep]\n\"controller.horizon\" = []\n", "is empty: no sweep point"},
           {"[study.sweep]\ncontroller.horizon = [1]\n", "is a table: quote the whole key"},
           {"[study.sweep]\n\"controller.horizon\" = 5\n", "must be an array of values"}}) {
    auto refused = read(one_seed_study(R"("polishing_classical.toml")", body));
    ASSERT_FALSE(refused) << body;
    EXPECT_NE(refused.error().to_string().find(needle), std::string::npos)
        << refused.error().to_string();
  }
}

TEST(PaperTables, AreReadFromTheirFileWithPositionedErrors) {
  auto paper = read_paper_tables("configs/paper_tables.toml");
  ASSERT_TRUE(paper) << paper.error().to_string();
  EXPECT_EQ(paper->runs, 70);
  ASSERT_TRUE(paper->without_pid.contains("torque_feedback"));
  EXPECT_DOUBLE_EQ(paper->without_pid.at("torque_feedback").break_pct, 32.75);
  EXPECT_DOUBLE_EQ(paper->with_pid.at("classical").position_mm.std, 1.43);
  EXPECT_DOUBLE_EQ(paper->table_iv.at("force_feedback").torque_nm.mean, 1.95);
  const auto dir = std::filesystem::temp_directory_path();
  const auto bad = dir / "ffmpc-test-paper-tables.toml";
  std::ofstream(bad) << "title = \"t\"\n[with_pid.x]\nE_P_mm = [1.0]\n";
  auto refused = read_paper_tables(bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(
      refused.error().to_string().find(":3:10: error: 'with_pid.x.E_P_mm' must be [mean, std]"),
      std::string::npos)
      << refused.error().to_string();
  std::ofstream(bad) << "title = \"t\"\n[with_pid.x]\nE_PP_mm = [1.0, 2.0]\n";
  auto unknown = read_paper_tables(bad);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().to_string().find("unknown key 'E_PP_mm'"), std::string::npos)
      << unknown.error().to_string();
  std::filesystem::remove(bad);
}

// A run `ffmpc run` would end with exit 1 (the plant's safe mode after a command, or ending on a
// fallback plan or in a safe hold) is a failed run of the study, not a row of its tables.
TEST(StudyOutcome, ARunEndedBySafetyOrByFailedSolvesIsNotOk) {
  const StudyRun run{};
  RunSummary s;
  s.completed = true;
  s.plant_cycles = 100;
  s.safety = plant::SafetyCounts{};
  s.safety->command_accepted = true;
  EXPECT_TRUE(outcome_from_summary(run, s, 1.0).ok);

  RunSummary unsafe = s;
  unsafe.safety->safe_cycles_after_command = 25;
  unsafe.safety->first_safe_cycle = 2075;
  const RunOutcome a = outcome_from_summary(run, unsafe, 1.0);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.error.find("from cycle 2075"), std::string::npos) << a.error;

  RunSummary held = s;
  held.plans.add(3200, mpc::PlanStatus::fallback);
  held.plans.add(3208, mpc::PlanStatus::safe_hold);
  const RunOutcome b = outcome_from_summary(run, held, 1.0);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.error.find("safe hold"), std::string::npos) << b.error;

  // A run that recovered from its bad plans is ok.
  RunSummary recovered = held;
  recovered.plans.add(3300, mpc::PlanStatus::good);
  EXPECT_TRUE(outcome_from_summary(run, recovered, 1.0).ok);
}

}  // namespace
}  // namespace ffmpc::experiment
