// Reading [plant.imperfections] and [plant.pid].
#include <gtest/gtest.h>

#include "ffmpc/core/config.hpp"
#include "ffmpc/plant/imperfection_config.hpp"

namespace ffmpc::plant {
namespace {

Result<ImperfectionSettings> read(std::string_view text, int nv = 6) {
  auto config = Config::parse(text, "configs/x.toml");
  EXPECT_TRUE(config) << config.error().to_string();
  auto plant = config->root().table("plant");
  EXPECT_TRUE(plant) << plant.error().to_string();
  auto settings = read_imperfections(*plant, nv);
  if (!settings) return settings;
  if (auto unknown = config->check_unknown_keys(); !unknown) {
    return std::unexpected(unknown.error());
  }
  return settings;
}

TEST(ImperfectionConfig, DefaultsAreTheStudysWithThePapersDelays) {
  auto s = read("[plant]\n");
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->low_level_rate_hz, 1000.0);
  EXPECT_EQ(s->sensing.delay_cycles, 1);
  ASSERT_TRUE(s->sensing.state_noise);
  EXPECT_EQ(s->sensing.state_noise->sigma_q, 1e-3);
  ASSERT_TRUE(s->sensing.force_noise);
  EXPECT_EQ(s->sensing.force_noise->sigma, 0.01);
  ASSERT_TRUE(s->actuation.bias);
  EXPECT_EQ(s->actuation.bias->scale[1], 1.2);
  EXPECT_EQ(s->actuation.bias->offset[0], 2.0);
  ASSERT_TRUE(s->actuation.noise);
  EXPECT_EQ(s->actuation.noise->sigma, reference_torque_noise());
  ASSERT_TRUE(s->actuation.static_friction);
  ASSERT_TRUE(s->actuation.viscous_friction);
  EXPECT_EQ(s->actuation.viscous_friction->coefficient, 0.5);
  EXPECT_EQ(s->actuation.delay_cycles, 1);
  ASSERT_TRUE(s->ocp_delay);
  EXPECT_DOUBLE_EQ(s->ocp_delay->seconds, 5e-3);
  ASSERT_TRUE(s->pid);
  EXPECT_EQ(s->pid->kp, 0.7);
}

TEST(ImperfectionConfig, ReferenceCodeBehaviourAndSwitches) {
  auto s = read(R"([plant]
low_level_rate_hz = 500
[plant.imperfections.actuation_delay]
cycles = 0
[plant.imperfections.ocp_delay]
enabled = false
delay_ms = 5
[plant.imperfections.static_friction]
enabled = false
[plant.imperfections.torque_bias]
offset = [-2, 2]
[plant.pid]
kp = 0.07
)");
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->low_level_rate_hz, 500.0);
  EXPECT_EQ(s->actuation.delay_cycles, 0);
  EXPECT_FALSE(s->ocp_delay);
  EXPECT_FALSE(s->actuation.static_friction);
  EXPECT_TRUE(s->actuation.viscous_friction);
  EXPECT_EQ(s->actuation.bias->offset[0], -2.0);
  EXPECT_EQ(s->pid->kp, 0.07);
  EXPECT_EQ(s->pid->ki, 0.01);
}

TEST(ImperfectionConfig, MasterSwitchLeavesAnIdealRobotButKeepsThePid) {
  auto s = read("[plant.imperfections]\nenabled = false\n[plant.pid]\nenabled = true\n", 3);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->sensing.delay_cycles, 0);
  EXPECT_FALSE(s->sensing.state_noise);
  EXPECT_FALSE(s->sensing.force_noise);
  EXPECT_FALSE(s->actuation.bias);
  EXPECT_FALSE(s->actuation.noise);
  EXPECT_FALSE(s->actuation.static_friction);
  EXPECT_FALSE(s->actuation.viscous_friction);
  EXPECT_EQ(s->actuation.delay_cycles, 0);
  EXPECT_FALSE(s->ocp_delay);
  EXPECT_TRUE(s->pid);
}

TEST(ImperfectionConfig, BadValuesNameTheKeyAndLine) {
  auto typo = read("[plant.imperfections.state_noise]\nsigma_qq = 1e-3\n");
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.error().to_string().find("sigma_q"), std::string::npos)
      << typo.error().to_string();
  EXPECT_NE(typo.error().to_string().find("x.toml:2"), std::string::npos)
      << typo.error().to_string();

  auto size = read("[plant.imperfections.torque_noise]\nsigma = [0.1, 0.2]\n");
  ASSERT_FALSE(size);
  EXPECT_NE(size.error().to_string().find("one value per joint (6), got 2"), std::string::npos)
      << size.error().to_string();

  auto range = read("[plant.imperfections.torque_bias]\nscale = [1.2, 0.8]\n");
  ASSERT_FALSE(range);
  EXPECT_NE(range.error().to_string().find("low <= high"), std::string::npos);

  auto negative = read("[plant.imperfections.force_noise]\nsigma = -1\n");
  ASSERT_FALSE(negative);

  auto default_for_other_robot = read("[plant]\n", 7);
  ASSERT_FALSE(default_for_other_robot);
  EXPECT_NE(default_for_other_robot.error().to_string().find("needs 'sigma'"), std::string::npos);
}

}  // namespace
}  // namespace ffmpc::plant
