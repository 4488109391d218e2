// The polishing task's schedule: phases, accumulated overrides, switching, the references.
#include "schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

namespace ffmpc::tasks {
namespace {

// The [[cost]] tables of a config as the task sees them (residual sizes of the polishing terms).
std::vector<mpc::CostTerm> cost_terms(const ConfigView& root) {
  static const std::map<std::string, Eigen::Index> kSizes = {
      {"translation", 3}, {"rotation", 3}, {"force", 1}};
  std::vector<mpc::CostTerm> terms;
  auto tables = root.tables("cost");
  EXPECT_TRUE(tables) << tables.error().to_string();
  for (const ConfigView& t : *tables) {
    auto settings = ocp::read_cost_term_settings(t);
    EXPECT_TRUE(settings) << settings.error().to_string();
    mpc::CostTerm term;
    term.name = settings->name;
    const auto size = kSizes.find(term.name);
    term.nr = settings->axes_weights.size() != 0 ? settings->axes_weights.size()
              : size != kSizes.end()             ? size->second
                                                 : 6;
    term.configured = std::move(*settings);
    terms.push_back(std::move(term));
  }
  return terms;
}

Result<Schedule> schedule_of(const Config& config) {
  auto task = config.root().table("task");
  if (!task) return std::unexpected(task.error());
  return Schedule::from_config(*task, cost_terms(config.root()), 5, 0.003);
}

// The polishing task of the soft-contact (force-feedback) reference config.
constexpr const char* kTask = R"(
[[cost]]
type = "state_regularisation"
name = "state_reg"
weight = 0.02
[[cost]]
type = "ee_translation"
name = "translation"
weight = 65.0
terminal_weight = 0.3
[[cost]]
type = "ee_rotation"
name = "rotation"
weight = 20.0
active = false
[[cost]]
type = "contact_force"
name = "force"
weight = 0.01
active = false

[task]
switch = "whole_horizon"
target = [0.65, 0.0, 0.01]
circle = { radius = 0.07, omega = 3.0, start = 3.0 }

[[task.phase]]
name = "reach"
start = 0.0
translation = "target"

[[task.phase]]
name = "raise_weights"
start = 0.5
[task.phase.cost.translation]
weight = 1.0
node_gain = { slope = 2.0, cap = 10.0 }

[[task.phase]]
name = "contact"
start = 1.0
contact = true
reset_anchor = true
translation = "contact_switch"
force_ramp = { from = 5.0, to = 50.0, until = 2.0 }
[task.phase.cost.translation]
weight = 50.0
axes_weights = [1.0, 1.0, 0.0]
[task.phase.cost.rotation]
active = true
[task.phase.cost.force]
active = true

[[task.phase]]
name = "circle"
start = 3.0
translation = "circle"
[task.phase.cost.translation]
weight = 150.0
)";

Schedule polishing(const std::string& extra = "") {
  auto config = Config::parse(std::string(kTask) + extra, "task.toml");
  EXPECT_TRUE(config) << config.error().to_string();
  auto s = schedule_of(*config);
  EXPECT_TRUE(s) << s.error().to_string();
  EXPECT_TRUE(config->check_unknown_keys()) << config->check_unknown_keys().error().to_string();
  return std::move(*s);
}

TEST(Schedule, ReadsPhasesAndAccumulatesOverrides) {
  Schedule s = polishing();
  ASSERT_EQ(s.phases().size(), 4u);
  const auto tr = *s.cost_index("translation");
  EXPECT_EQ(s.phases()[0].costs[tr].weight, 65.0);
  EXPECT_EQ(s.phases()[0].costs[tr].terminal_weight, 0.3);
  EXPECT_TRUE(s.phases()[1].costs[tr].node_gain.has_value());
  // The contact phase's weight replaces the node gain; the circle phase keeps its axes weights.
  EXPECT_FALSE(s.phases()[2].costs[tr].node_gain.has_value());
  EXPECT_EQ(s.phases()[3].costs[tr].weight, 150.0);
  EXPECT_EQ(s.phases()[3].costs[tr].axes_weights, Eigen::Vector3d(1.0, 1.0, 0.0));
  EXPECT_TRUE(s.phases()[3].costs[*s.cost_index("force")].active);
  EXPECT_TRUE(s.phases()[3].contact);
  EXPECT_FALSE(s.phases()[0].contact);
}

TEST(Schedule, NodeGainRaisesTranslationWeightAlongTheHorizon) {
  Schedule s = polishing();
  const auto tr = *s.cost_index("translation");
  s.begin_plan(0.6, Eigen::Vector3d::Zero());
  // min(2 k, 10) on running nodes; the terminal node keeps its terminal weight.
  const double expected[] = {0.0, 2.0, 4.0, 6.0, 8.0};
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(s.weight_at_node(tr, k), expected[k]) << k;
  EXPECT_DOUBLE_EQ(s.weight_at_node(tr, 5), 0.3);
  EXPECT_EQ(s.weight_at_node(*s.cost_index("force"), 2), 0.0);
}

TEST(Schedule, WholeHorizonSwitchesWhenThePhaseStartEntersTheHorizon) {
  Schedule s = polishing();
  const Eigen::Vector3d p(0.7, 0.02, 0.012);
  // t + N dt = 0.9845 < 1: no contact yet.
  EXPECT_FALSE(s.begin_plan(0.9695, p));
  EXPECT_FALSE(s.contact_at_node(0));
  EXPECT_EQ(s.translation_reference(0), Eigen::Vector3d(0.65, 0.0, 0.01));
  // t + N dt = 1.0 (15 ms before the contact phase): every node switches, the anchor is reset.
  EXPECT_TRUE(s.begin_plan(0.985, p));
  for (int k = 0; k <= 5; ++k) EXPECT_TRUE(s.contact_at_node(k)) << k;
  EXPECT_EQ(s.anchor(), p);
  EXPECT_EQ(s.translation_reference(0), p);
  EXPECT_DOUBLE_EQ(s.force_reference(0), 5.0);  // node times before the ramp start
  // The anchor is reset once: later plans keep it.
  EXPECT_FALSE(s.begin_plan(1.2, Eigen::Vector3d::Zero()));
  EXPECT_EQ(s.anchor(), p);
}

TEST(Schedule, PerNodeSwitchesEachNodeAtItsOwnTime) {
  auto config = Config::parse(std::string(kTask), "task.toml");
  ASSERT_TRUE(config);
  ASSERT_TRUE(config->apply_override("task.switch=\"per_node\""));
  auto ps = schedule_of(*config);
  ASSERT_TRUE(ps) << ps.error().to_string();
  ps->begin_plan(0.991, Eigen::Vector3d::Zero());  // node k at 0.991 + 0.003 k
  const bool expected[] = {false, false, false, true, true, true};
  for (int k = 0; k <= 5; ++k) EXPECT_EQ(ps->contact_at_node(k), expected[k]) << k;
  EXPECT_TRUE(ps->anchor_set());
}

TEST(Schedule, ForceRampsLinearlyThenHolds) {
  Schedule s = polishing();
  s.begin_plan(1.5, Eigen::Vector3d::Zero());
  EXPECT_NEAR(s.force_reference(0), 27.5, 1e-12);
  EXPECT_NEAR(s.force_reference(2), 5.0 + 45.0 * 0.506, 1e-9);
  s.begin_plan(2.5, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(s.force_reference(0), 50.0);
}

TEST(Schedule, CircleStartsAtTheContactSwitchPosition) {
  Schedule s = polishing();
  const Eigen::Vector3d ps(0.66, 0.01, 0.01);
  s.begin_plan(0.99, ps);
  s.begin_plan(2.99, Eigen::Vector3d::Zero());
  // Node 0 at 2.99 s: the circle phase is in effect but its time starts at 3 s.
  EXPECT_TRUE((s.translation_reference(0) - ps).norm() < 1e-15);
  s.begin_plan(3.5, Eigen::Vector3d::Zero());
  const double a = 3.0 * 0.5;
  const Eigen::Vector3d expected = ps + 0.07 * Eigen::Vector3d(1 - std::cos(a), -std::sin(a), 0);
  EXPECT_TRUE((s.translation_reference(0) - expected).norm() < 1e-15);
  const double a3 = 3.0 * (0.5 + 3 * 0.003);
  EXPECT_NEAR(s.translation_reference(3).y(), ps.y() - 0.07 * std::sin(a3), 1e-15);
  // Diametrically opposite the start after half a period: center + R.
  s.begin_plan(3.0 + std::numbers::pi / 3.0, Eigen::Vector3d::Zero());
  EXPECT_NEAR(s.translation_reference(0).x(), ps.x() + 0.14, 1e-12);
}

TEST(Schedule, ToolPointsDown) {
  Schedule s = polishing();
  const Eigen::Matrix3d& r = s.rotation_reference();
  // rpy(pi, 0, pi): the tool's z axis points along -z in the world.
  EXPECT_NEAR((r.col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.col(0) - Eigen::Vector3d(-1, 0, 0)).norm(), 0.0, 1e-12);
}

Error refusal(const std::string& text) {
  auto config = Config::parse(text, "bad.toml");
  EXPECT_TRUE(config) << config.error().to_string();
  auto s = schedule_of(*config);
  EXPECT_FALSE(s);
  return s ? Error(ErrorKind::runtime, "accepted") : s.error();
}

TEST(Schedule, RefusesAnOverrideOfAnUnknownCostWithItsPosition) {
  std::string text = kTask;
  text += "[task.phase.cost.translatoin]\nweight = 1.0\n";
  const Error e = refusal(text);
  EXPECT_NE(e.to_string().find("translatoin"), std::string::npos) << e.to_string();
  EXPECT_NE(e.to_string().find("did you mean 'translation'"), std::string::npos) << e.to_string();
  EXPECT_NE(e.to_string().find("bad.toml:"), std::string::npos) << e.to_string();
}

TEST(Schedule, RefusesPhasesOutOfOrderAndACircleWithoutAnchor) {
  EXPECT_NE(refusal(R"(
[task]
[[task.phase]]
name = "a"
start = 0.0
[[task.phase]]
name = "b"
start = 0.0
)")
                .to_string()
                .find("after the previous phase"),
            std::string::npos);
  EXPECT_NE(refusal(R"(
[task]
[[task.phase]]
name = "a"
start = 0.0
translation = "circle"
)")
                .to_string()
                .find("resets the anchor"),
            std::string::npos);
  EXPECT_NE(refusal("[task]\n").to_string().find("at least one"), std::string::npos);
}

}  // namespace
}  // namespace ffmpc::tasks

namespace ffmpc::tasks {
namespace {

// The shipped polishing configs describe the section VI task (tests run from the source root).
class PolishingConfig : public ::testing::TestWithParam<const char*> {};

TEST_P(PolishingConfig, HasTheFourPhasesOfTheStudy) {
  auto config = Config::load(std::string("configs/polishing_") + GetParam() + ".toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto s = schedule_of(*config);
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_EQ(s->phases().size(), 4u);
  EXPECT_EQ(s->phases()[1].start, 0.5);
  EXPECT_TRUE(s->phases()[2].contact && s->phases()[2].reset_anchor);
  EXPECT_EQ(s->phases()[3].translation, TranslationTarget::circle);
  const auto force = s->cost_index("force");
  ASSERT_TRUE(force.has_value());
  EXPECT_FALSE(s->phases()[0].costs[*force].active);
  EXPECT_TRUE(s->phases()[3].costs[*force].active);
  s->begin_plan(2.5, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(s->force_reference(0), 50.0);
  // The reference sets the terminal node's translation weight with the running nodes' (not
  // scaled by dt): without it the circle is not tracked (E_P about 50 mm instead of about 3).
  const auto tr = s->cost_index("translation");
  ASSERT_TRUE(tr.has_value());
  s->begin_plan(5.0, Eigen::Vector3d::Zero());
  EXPECT_GT(s->weight_at_node(*tr, 4), 1.0);
  EXPECT_DOUBLE_EQ(s->weight_at_node(*tr, 5), s->weight_at_node(*tr, 4));
}

INSTANTIATE_TEST_SUITE_P(Formulations, PolishingConfig,
                         ::testing::Values("classical", "torque_feedback", "force_feedback"));

}  // namespace
}  // namespace ffmpc::tasks
