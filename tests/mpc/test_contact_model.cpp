// Contact models: contact_model.hpp's how-to snippet builds as a plugin and runs (it implements
// calc only, so its derivatives are the numerical ones of the default calc_diff), and the
// numerical derivatives equal the analytic ones of Hunt-Crossley.
#include "ffmpc/mpc/contact_model.hpp"

#include <gtest/gtest.h>

#include "ffmpc/plugin/loader.hpp"
#include "ffmpc/testing/derivatives.hpp"

namespace ffmpc::mpc {
namespace {

namespace fs = std::filesystem;

plugin::Registry registry_with(std::initializer_list<const char*> plugins) {
  plugin::Registry registry;
  for (const char* p : plugins) {
    const auto file = fs::path(FFMPC_TEST_PLUGIN_DIR) / (std::string("ffmpc_plugin_") + p + ".so");
    const auto loaded = plugin::load_plugin(file, registry);
    EXPECT_TRUE(loaded) << loaded.error().to_string();
  }
  return registry;
}

std::unique_ptr<ContactModel> create(const plugin::Registry& registry, const std::string& name,
                                     const std::string& toml, const ocp::ContactFrame& frame) {
  auto config = Config::parse(toml, "contact.toml");
  EXPECT_TRUE(config) << config.error().to_string();
  auto model = registry.create<ContactModel>(name, ContactModelContext{frame}, config->root());
  EXPECT_TRUE(model) << model.error().to_string();
  return model ? std::move(*model) : nullptr;
}

const ocp::ContactFrame z_axis{multibody::FrameId{0}, 1, {2, 0, 0}};
const ocp::ContactFrame xyz_axes{multibody::FrameId{0}, 3, {0, 1, 2}};

TEST(ContactModelSnippet, BuildsAndIsDifferentiatedNumerically) {
  const plugin::Registry registry = registry_with({"spring"});
  for (const ocp::ContactFrame& frame : {z_axis, xyz_axes}) {
    const auto spring = create(registry, "spring", "gain = 200.0\n", frame);
    ASSERT_TRUE(spring);
    auto data = spring->make_data();
    ContactKinematics k;
    k.velocity = Eigen::Vector3d(0.1, -0.2, 0.3);
    const Eigen::VectorXd lambda = Eigen::VectorXd::Constant(frame.naxes, 20.0);
    spring->calc(*data, k, lambda);
    spring->calc_diff(*data, k, lambda);
    for (int i = 0; i < frame.naxes; ++i) {
      const int a = frame.axes[static_cast<std::size_t>(i)];
      EXPECT_DOUBLE_EQ(data->rate[i], -200.0 * k.velocity[a]);
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(data->drate_dvelocity(i, j), j == a ? -200.0 : 0.0, 1e-7);
      }
    }
    EXPECT_LT(data->drate_ddeflection.cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(data->drate_dacceleration.cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(data->drate_dlambda.cwiseAbs().maxCoeff(), 1e-9);
    // calc_diff leaves the rate of calc.
    EXPECT_DOUBLE_EQ(data->rate[0], -200.0 * k.velocity[frame.axes[0]]);
  }
}

TEST(NumericalContactDerivatives, EqualHuntCrossleysAnalyticOnes) {
  const plugin::Registry registry = registry_with({"hunt_crossley"});
  for (const ocp::ContactFrame& frame : {z_axis, xyz_axes}) {
    const std::string toml = "stiffness = [2e4]\ndamping = [50.0]\nsmoothing = 1e-3\n";
    const auto analytic = create(registry, "hunt_crossley", toml, frame);
    ASSERT_TRUE(analytic);
    const ContactModelNumDiff numerical(create(registry, "hunt_crossley", toml, frame));
    mpc::ContactKinematics center;
    center.deflection = Eigen::Vector3d(0.0, 0.0, -0.004);
    const auto points = testing::random_contact_points(
        frame.naxes, center, Eigen::Vector3d(0.002, 0.05, 0.5), 30.0, 6, 11);
    auto a = analytic->make_data();
    auto n = numerical.make_data();
    for (const auto& p : points) {
      analytic->calc(*a, p.kinematics, p.lambda);
      analytic->calc_diff(*a, p.kinematics, p.lambda);
      numerical.calc(*n, p.kinematics, p.lambda);
      numerical.calc_diff(*n, p.kinematics, p.lambda);
      const auto close = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
        return (x - y).cwiseAbs().maxCoeff() / std::max(1.0, y.cwiseAbs().maxCoeff());
      };
      EXPECT_LT(close(n->drate_ddeflection, a->drate_ddeflection), 1e-5);
      EXPECT_LT(close(n->drate_dvelocity, a->drate_dvelocity), 1e-5);
      EXPECT_LT(close(n->drate_dacceleration, a->drate_dacceleration), 1e-5);
      EXPECT_LT(close(n->drate_dlambda, a->drate_dlambda), 1e-5);
      EXPECT_GT(a->drate_ddeflection.cwiseAbs().maxCoeff(), 1.0);
      EXPECT_EQ(n->rate, a->rate);
    }
  }
}

}  // namespace
}  // namespace ffmpc::mpc
