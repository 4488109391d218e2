// The standard cost terms come from the Registry by name and from [[cost]] tables, with
// node gains, terminal weights and errors that name the key.
#include <gtest/gtest.h>

#include "ffmpc/core/config.hpp"
#include "ffmpc/ocp/costs/frame_costs.hpp"
#include "ffmpc/ocp/standard_costs.hpp"
#include "ffmpc_test/free_dynamics.hpp"
#include "ffmpc_test/iiwa_reach.hpp"

namespace ffmpc {
namespace {

struct Fixture {
  std::shared_ptr<const multibody::Model> model = test::load_iiwa();
  std::shared_ptr<test::FreeDynamics> dynamics = std::make_shared<test::FreeDynamics>(model, 0.01);
  plugin::Registry registry;
  ocp::CostContext context;
  Fixture() {
    ocp::register_standard_costs(registry);
    context.model = model;
    context.layout = dynamics->signal_layout();
    context.end_effector = *model->frame_id("contact");
    context.q0 = test::iiwa_q0();
  }
  ocp::Problem empty_problem(int N) const {
    ocp::Action running(dynamics, false);
    return *ocp::Problem::make(Eigen::VectorXd::Zero(14), running, N,
                               std::make_unique<ocp::Action>(dynamics, true));
  }
  Status add(ocp::Problem& problem, const std::string& toml, Config* keep = nullptr) const {
    auto config = Config::parse(toml, "test.toml");
    EXPECT_TRUE(config.has_value());
    auto tables = config->root().tables("cost");
    EXPECT_TRUE(tables.has_value());
    for (const ConfigView& t : *tables) {
      auto added = ocp::add_configured_cost(problem, t, registry, context);
      if (!added) return std::unexpected(std::move(added.error()));
    }
    if (keep != nullptr) *keep = std::move(*config);
    return {};
  }
};

TEST(StandardCosts, AreRegisteredUnderKindCost) {
  Fixture f;
  const std::vector<std::string> names = f.registry.names("cost");
  for (const char* name : {"joint_configuration", "joint_velocity", "torque_regularisation",
                           "ee_translation", "ee_orientation", "ee_velocity", "contact_force",
                           "control_regularisation", "contact_force_rate"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
}

TEST(StandardCosts, ConfiguredTermGetsNodeGainTerminalWeightAxesAndReference) {
  Fixture f;
  ocp::Problem problem = f.empty_problem(8);
  ASSERT_TRUE(f.add(problem, R"(
[[cost]]
type = "ee_translation"
weight = 65.0
terminal_weight = 100
axes_weights = [1, 1, 0]
reference = [0.65, 0.0, 0.01]
frame = "local_world_aligned"
node_gain = { slope = 2.0, cap = 10.0 }

[[cost]]
type = "ee_velocity"
weight = 0.05
frame = "world"
)")
                  .has_value());
  for (int k = 0; k < 8; ++k) {
    const ocp::Cost* c = problem.running(k).find_cost("ee_translation");
    ASSERT_NE(c, nullptr);
    EXPECT_DOUBLE_EQ(c->weight(), 65.0 * std::min(2.0 * k, 10.0));
    EXPECT_EQ(c->axes_weights(), Eigen::Vector3d(1, 1, 0));
    EXPECT_EQ(c->reference(), Eigen::Vector3d(0.65, 0.0, 0.01));
    const auto* v =
        dynamic_cast<const ocp::FrameVelocity*>(problem.running(k).find_cost("ee_velocity"));
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->reference_frame(), multibody::ReferenceFrame::world);
  }
  ASSERT_NE(problem.terminal().find_cost("ee_translation"), nullptr);
  EXPECT_DOUBLE_EQ(problem.terminal().find_cost("ee_translation")->weight(), 100.0);
  EXPECT_EQ(problem.terminal().find_cost("ee_velocity"), nullptr);  // no terminal_weight
}

TEST(StandardCosts, ErrorsNameTheKeyAndPosition) {
  Fixture f;
  ocp::Problem problem = f.empty_problem(3);
  Status typo = f.add(problem, "[[cost]]\ntype = \"ee_translaton\"\nweight = 1.0\n");
  ASSERT_FALSE(typo.has_value());
  EXPECT_NE(typo.error().to_string().find("ee_translation"), std::string::npos)
      << typo.error().to_string();
  EXPECT_NE(typo.error().to_string().find("test.toml:2"), std::string::npos)
      << typo.error().to_string();

  Status axes =
      f.add(problem, "[[cost]]\ntype = \"joint_velocity\"\nweight = 1.0\naxes_weights = [1, 2]\n");
  ASSERT_FALSE(axes.has_value());
  EXPECT_NE(axes.error().to_string().find("axes_weights"), std::string::npos)
      << axes.error().to_string();

  // Free dynamics have no contact force: the term cannot be used with this formulation.
  Status force = f.add(problem, "[[cost]]\ntype = \"contact_force\"\nweight = 1.0\n");
  ASSERT_FALSE(force.has_value());
  EXPECT_NE(force.error().to_string().find("lambda"), std::string::npos)
      << force.error().to_string();

  Config config = *Config::parse("", "x");
  ocp::Problem fresh = f.empty_problem(3);
  ASSERT_TRUE(
      f.add(fresh, "[[cost]]\ntype = \"joint_velocity\"\nweight = 1.0\nwieght = 2.0\n", &config)
          .has_value());
  Status unknown = config.check_unknown_keys();
  ASSERT_FALSE(unknown.has_value());
  EXPECT_NE(unknown.error().to_string().find("wieght"), std::string::npos);
}

}  // namespace
}  // namespace ffmpc
