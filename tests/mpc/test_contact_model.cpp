// Contact models: contact_model.hpp's how-to snippet builds as a plugin and runs (it implements
// calc_law only, so its derivatives are the numerical ones of the default calc_law_diff), the
// numerical derivatives equal the analytic ones of Hunt-Crossley, and the laws written in three
// axes give, on the configured ones, what the per-axis implementations gave.
#include "ffmpc/mpc/contact_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ffmpc/plugin/loader.hpp"
#include "ffmpc/testing/derivatives.hpp"

namespace ffmpc::mpc {
namespace {

namespace fs = std::filesystem;

plugin::Registry registry_with(std::initializer_list<const char*> plugins,
                               const char* folder = FFMPC_TEST_PLUGIN_DIR) {
  plugin::Registry registry;
  for (const char* p : plugins) {
    const auto file = fs::path(folder) / (std::string("ffmpc_plugin_") + p + ".so");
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

// Two fixed points of the contact kinematics, λ = 15 N on every configured axis.
std::vector<ContactKinematics> pinned_points() {
  std::vector<ContactKinematics> points(2);
  points[0].deflection = {0.001, -0.002, -0.004};
  points[0].velocity = {0.03, 0.01, -0.05};
  points[0].acceleration = {0.4, -0.3, 0.2};
  points[1].deflection = {-0.0005, 0.001, -0.0015};
  points[1].velocity = {-0.02, 0.04, 0.01};
  points[1].acceleration = {-0.1, 0.2, -0.6};
  return points;
}

// λ̇ on the configured axes, then the rows of ∂λ̇/∂Δp, ∂λ̇/∂ṗ, ∂λ̇/∂p̈; and ∂λ̇/∂λ = 0.
void expect_law(const ContactModel& model, const ContactKinematics& k,
                const std::vector<double>& expected) {
  const int dim = model.dim();
  ASSERT_EQ(expected.size(), static_cast<std::size_t>(dim + 9 * dim));
  auto data = model.make_data();
  const Eigen::VectorXd lambda = Eigen::VectorXd::Constant(dim, 15.0);
  model.calc(*data, k, lambda);
  model.calc_diff(*data, k, lambda);
  std::vector<double> got(data->rate.data(), data->rate.data() + dim);
  for (const Eigen::MatrixXd* m :
       {&data->drate_ddeflection, &data->drate_dvelocity, &data->drate_dacceleration}) {
    for (int i = 0; i < dim; ++i) {
      for (int j = 0; j < 3; ++j) got.push_back((*m)(i, j));
    }
  }
  for (std::size_t e = 0; e < expected.size(); ++e) {
    EXPECT_NEAR(got[e], expected[e], 1e-12 * std::max(1.0, std::abs(expected[e]))) << "entry " << e;
  }
  EXPECT_EQ(data->drate_dlambda.cwiseAbs().maxCoeff(), 0.0);
}

// The linear model's law in three axes, on z and xyz, is eq. 18 axis by axis with that axis's
// K and B: what the per-axis implementation computed.
TEST(ContactLaw, LinearIsEq18OnEachConfiguredAxis) {
  const plugin::Registry registry = registry_with({"force_feedback"}, FFMPC_PLUGIN_DIR);
  for (const ocp::ContactFrame& frame : {z_axis, xyz_axes}) {
    const auto linear = create(registry, "linear",
                               "stiffness = [1000.0, 2000.0, 3000.0]\n"
                               "damping = [100.0, 200.0, 300.0]\n",
                               frame);
    ASSERT_TRUE(linear);
    for (const ContactKinematics& k : pinned_points()) {
      std::vector<double> expected;
      for (int i = 0; i < frame.naxes; ++i) {
        const int a = frame.axes[static_cast<std::size_t>(i)];
        expected.push_back(-1000.0 * (a + 1) * k.velocity[a] - 100.0 * (a + 1) * k.acceleration[a]);
      }
      for (const double gain : {0.0, 1000.0, 100.0}) {  // Δp, ṗ, p̈
        for (int i = 0; i < frame.naxes; ++i) {
          const int a = frame.axes[static_cast<std::size_t>(i)];
          for (int j = 0; j < 3; ++j) expected.push_back(j == a ? -gain * (a + 1) : 0.0);
        }
      }
      expect_law(*linear, k, expected);
    }
  }
}

// Hunt-Crossley with a tilted normal (every axis has a part), on z and xyz, at the pinned points:
// the numbers the per-axis implementation (λ̇_i = ḟ n̂_{axis i}) gave there.
TEST(ContactLaw, HuntCrossleyEqualsThePerAxisImplementation) {
  const std::vector<std::vector<double>> expected = {
      {22.557265827737773, -1460.254250740006, 973.50283382667078, -4867.5141691333538,
       -157.39875357033014, 104.93250238022011, -524.66251190110052, -0.00073659771766149053,
       0.00049106514510766043, -0.0024553257255383017},
      {1.38577009762779, -162.38433791849752, 108.25622527899836, -541.2811263949917,
       -103.88579337553504, 69.257195583690034, -346.28597791845016, -0.00028625425023079171,
       0.00019083616682052782, -0.00095418083410263907},
      {6.7671797483213316,      -4.5114531655475547,     22.557265827737773,
       -438.07627522200175,     292.05085014800119,      -1460.254250740006,
       292.05085014800125,      -194.70056676533417,     973.50283382667078,
       -1460.254250740006,      973.50283382667078,      -4867.5141691333538,
       -47.219626071099043,     31.479750714066029,      -157.39875357033014,
       31.479750714066032,      -20.986500476044021,     104.93250238022011,
       -157.39875357033014,     104.93250238022011,      -524.66251190110052,
       -0.00022097931529844715, 0.00014731954353229811,  -0.00073659771766149053,
       0.00014731954353229811,  -9.8213029021532075e-05, 0.00049106514510766032,
       -0.00073659771766149053, 0.00049106514510766043,  -0.0024553257255383017},
      {0.415731029288337,       -0.27715401952555802,    1.38577009762779,
       -48.715301375549252,     32.476867583699502,      -162.38433791849752,
       32.476867583699502,      -21.651245055799674,     108.25622527899836,
       -162.38433791849752,     108.25622527899836,      -541.2811263949917,
       -31.165738012660515,     20.77715867510701,       -103.88579337553506,
       20.77715867510701,       -13.851439116738009,     69.257195583690034,
       -103.88579337553504,     69.257195583690034,      -346.28597791845016,
       -8.5876275069237518e-05, 5.725085004615835e-05,   -0.00028625425023079176,
       5.7250850046158343e-05,  -3.8167233364105569e-05, 0.00019083616682052782,
       -0.00028625425023079171, 0.00019083616682052782,  -0.00095418083410263907},
  };
  const plugin::Registry registry = registry_with({"hunt_crossley"});
  std::size_t n = 0;
  for (const ocp::ContactFrame& frame : {z_axis, xyz_axes}) {
    const auto model = create(registry, "hunt_crossley",
                              "stiffness = [2e4]\ndamping = [50.0]\nsmoothing = 1e-3\n"
                              "exponent = 1.7\nnormal = [0.3, -0.2, 1.0]\n",
                              frame);
    ASSERT_TRUE(model);
    for (const ContactKinematics& k : pinned_points()) expect_law(*model, k, expected[n++]);
  }
}

}  // namespace
}  // namespace ffmpc::mpc
