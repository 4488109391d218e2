// The Bullet plant against our own multibody algorithms, and its contact sensing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "bullet_plant.hpp"
#include "ffmpc/core/config.hpp"
#include "ffmpc/multibody/aba.hpp"
#include "ffmpc/multibody/crba.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/rnea.hpp"
#include "ffmpc/multibody/urdf.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"
#include "ffmpc/plugin/loader.hpp"
#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::sim_bullet {
namespace {

using multibody::Data;
using multibody::Model;

// The study's robot: the iiwa with A7 locked at 0, and its initial configuration.
plant::PlantSetup iiwa() {
  auto model = multibody::load_urdf("robots/iiwa14_ft_shell.urdf", {{"A7", 0.0}});
  EXPECT_TRUE(model) << model.error().to_string();
  auto shared = std::make_shared<const Model>(std::move(*model));
  auto contact = shared->frame_id("contact");
  EXPECT_TRUE(contact) << contact.error().to_string();
  return {shared, *contact};
}

Eigen::VectorXd study_q0() {
  Eigen::VectorXd q(6);
  q << 0.0, 1.0471975511965976, 0.0, -1.1344640137963142, 0.2, 0.7853981633974483;
  return q;
}

std::unique_ptr<BulletPlant> make(const plant::PlantSetup& setup,
                                  const BulletPlantSettings& settings) {
  auto plant = BulletPlant::create(setup, settings);
  EXPECT_TRUE(plant) << plant.error().to_string();
  return std::move(*plant);
}

// Far below the robot: no contact.
BulletPlantSettings without_table() {
  BulletPlantSettings s;
  s.table.position = Eigen::Vector3d(0.0, 0.0, -10.0);
  return s;
}

// The contact frame's position at q.
Eigen::Vector3d contact_position(const plant::PlantSetup& setup, const Eigen::VectorXd& q) {
  Data data(*setup.model);
  multibody::forward_kinematics(*setup.model, data, q);
  return multibody::update_frame_placement(*setup.model, data, setup.contact_frame).translation;
}

TEST(SimBullet, FreeFallMatchesOurAba) {
  const auto setup = iiwa();
  BulletPlantSettings settings = without_table();
  settings.link_damping = 0.0;  // our ABA has no body damping
  auto plant = make(setup, settings);
  const Eigen::VectorXd q0 = study_q0();
  ASSERT_TRUE(plant->reset(q0, Eigen::VectorXd::Zero(6)));

  // Bullet integrates semi-implicitly: v += a dt, then q += v dt. Do the same with our ABA.
  const Model& model = *setup.model;
  Data data(model);
  const double dt = 1.0 / settings.rate_hz;
  Eigen::VectorXd q = q0, v = Eigen::VectorXd::Zero(6);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  double max_dv = 0.0, max_v = 0.0;
  for (int k = 0; k < 20; ++k) {
    v += dt * multibody::aba(model, data, q, v, zero);
    q += dt * v;
    plant->step(zero);
    max_dv = std::max(max_dv, (plant->state().v - v).cwiseAbs().maxCoeff());
    max_v = std::max(max_v, v.cwiseAbs().maxCoeff());
  }
  // After 10 ms of free fall the robot moves at ~0.1 rad/s; a frame, axis or inertia mistake
  // changes the velocities by a fraction of that.
  EXPECT_GT(max_v, 1e-2);
  EXPECT_LT(max_dv, 1e-6 * std::max(1.0, max_v)) << "max |v_bullet - v_aba| = " << max_dv;
  EXPECT_LT((plant->state().q - q).cwiseAbs().maxCoeff(), 1e-8);
  // Bullet's contact-frame position is our forward kinematics at Bullet's q.
  EXPECT_LT((plant->state().contact_position - contact_position(setup, plant->state().q)).norm(),
            1e-12);
  std::printf("free fall: max |v| %.3e, max |v_bullet - v_aba| %.3e, max |q_bullet - q_aba| %.3e\n",
              max_v, max_dv, (plant->state().q - q).cwiseAbs().maxCoeff());
}

// A push changes the first step's accelerations by M(q)^-1 J(q)^T [f; tau] (J of the pushed
// frame's origin, world axes), the robot at rest with no body damping: Bullet integrates v += a dt.
TEST(SimBullet, APushAcceleratesTheArmByMinvJtF) {
  const auto setup = iiwa();
  const Model& model = *setup.model;
  BulletPlantSettings settings = without_table();
  settings.link_damping = 0.0;
  auto plant = make(setup, settings);
  const Eigen::VectorXd q0 = study_q0();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(6);
  const double dt = 1.0 / settings.rate_hz;
  Data data(model);
  for (const char* name : {"contact", "L4"}) {
    const auto frame = model.frame_id(name);
    ASSERT_TRUE(frame);
    ASSERT_TRUE(plant->check_external_wrench(*frame));
    ASSERT_TRUE(plant->reset(q0, zero));
    plant->step(zero);
    const Eigen::VectorXd v_free = plant->state().v;

    Eigen::Matrix<double, 6, 1> wrench;
    wrench << 3.0, 20.0, -8.0, 0.5, -1.0, 2.0;  // N, N·m in world axes
    ASSERT_TRUE(plant->reset(q0, zero));
    plant->apply_external_wrench(*frame, wrench.head<3>(), wrench.tail<3>());
    plant->step(zero);
    const Eigen::VectorXd a_push = (plant->state().v - v_free) / dt;

    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, 6);
    multibody::compute_joint_jacobians(model, data, q0);
    multibody::frame_jacobian(model, data, *frame, multibody::ReferenceFrame::local_world_aligned,
                              J);
    Eigen::MatrixXd M = multibody::crba(model, data, q0);
    const Eigen::VectorXd expected = M.ldlt().solve(J.transpose() * wrench);
    EXPECT_GT(expected.norm(), 1.0) << name;
    EXPECT_LT((a_push - expected).cwiseAbs().maxCoeff(), 1e-6 * expected.cwiseAbs().maxCoeff())
        << name << ": Bullet " << a_push.transpose() << ", M^-1 J^T f " << expected.transpose();
    std::printf("push on %s: |a| %.3e rad/s^2, max |a_bullet - M^-1 J^T f| %.3e\n", name,
                expected.norm(), (a_push - expected).cwiseAbs().maxCoeff());
    // The push lasts one step: the next one without it is a free step from the pushed state.
    const Eigen::VectorXd v1 = plant->state().v;
    plant->step(zero);
    EXPECT_LT(((plant->state().v - v1) / dt - (v_free / dt)).norm(), 0.05 * expected.norm());
  }
  // The fixed base cannot be pushed.
  const auto world = model.frame_id("world");
  if (world && model.frame(*world).parent.value == 0) {
    EXPECT_FALSE(plant->check_external_wrench(*world));
  }
}

TEST(SimBullet, GravityCompensatedRobotStaysStill) {
  const auto setup = iiwa();
  auto plant = make(setup, without_table());
  const Model& model = *setup.model;
  Data data(model);
  const Eigen::VectorXd q0 = study_q0();
  ASSERT_TRUE(plant->reset(q0, Eigen::VectorXd::Zero(6)));
  for (int k = 0; k < 2000; ++k) {
    plant->step(multibody::compute_generalized_gravity(model, data, plant->state().q));
  }
  EXPECT_LT((plant->state().q - q0).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(plant->state().v.cwiseAbs().maxCoeff(), 1e-6);
  std::printf("gravity compensation, 1 s: max |q - q0| %.3e\n",
              (plant->state().q - q0).cwiseAbs().maxCoeff());
  EXPECT_EQ(plant->contact_points(), 0);
  EXPECT_EQ(plant->state().contact_force, Eigen::Vector3d::Zero());
}

// Pushes the sphere on the table with the force `push` (the table's force on the robot, world
// axes) by τ = g(q) - Jᵀ push - D v for `seconds`, and returns the mean measured force of the
// last 0.2 s.
Eigen::Vector3d press(BulletPlant& plant, const plant::PlantSetup& setup,
                      const Eigen::Vector3d& push, double seconds) {
  const Model& model = *setup.model;
  Data data(model);
  Eigen::MatrixXd J(6, model.nv);
  Eigen::VectorXd tau(model.nv);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int steps = static_cast<int>(seconds * plant.rate_hz());
  const int averaged = static_cast<int>(0.2 * plant.rate_hz());
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd& q = plant.state().q;
    multibody::compute_joint_jacobians(model, data, q);
    J.setZero();
    multibody::frame_jacobian(model, data, setup.contact_frame,
                              multibody::ReferenceFrame::local_world_aligned, J);
    tau = multibody::compute_generalized_gravity(model, data, q);
    tau -= J.topRows<3>().transpose() * push;
    tau -= 2.0 * plant.state().v;
    plant.step(tau);
    if (k >= steps - averaged) mean += plant.state().contact_force / averaged;
  }
  return mean;
}

TEST(SimBullet, PressingGivesTheForceBackWithItsFrictionPart) {
  const auto setup = iiwa();
  const Eigen::VectorXd q0 = study_q0();
  BulletPlantSettings settings;
  // The table top touches the sphere's lowest point at q0.
  settings.table.position = contact_position(setup, q0) - Eigen::Vector3d(0.0, 0.0, 0.015);
  auto plant = make(setup, settings);
  EXPECT_DOUBLE_EQ(plant->effective_contact_stiffness(), 1e4);
  EXPECT_DOUBLE_EQ(plant->effective_contact_damping(), 1e2);
  ASSERT_TRUE(plant->reset(q0, Eigen::VectorXd::Zero(6)));
  // 30 N down and a 3 N shear, inside the friction cone (μ = 0.5 · 0.5).
  const Eigen::Vector3d push(3.0, 0.0, 30.0);
  const Eigen::Vector3d measured = press(*plant, setup, push, 2.0);
  EXPECT_NEAR(measured.z(), push.z(), 0.01 * push.z()) << measured.transpose();
  // The sphere can roll on the table, so the robot creeps and its joint damping takes a little of
  // the shear; a wrong friction sign would read -3 N.
  EXPECT_NEAR(measured.x(), push.x(), 0.2) << measured.transpose();
  std::printf("pressing (3, 0, 30) N: measured (%.4f, %.4f, %.4f) N, |v| %.2e\n", measured.x(),
              measured.y(), measured.z(), plant->state().v.norm());
  EXPECT_NEAR(measured.y(), 0.0, 0.05) << measured.transpose();
  EXPECT_NEAR(plant->state().normal_force, plant->state().contact_force.z(), 1e-12);
  EXPECT_GE(plant->contact_points(), 1);
  // The spring of stiffness 1e4 N/m carries the load: the sphere sinks by about F / k.
  const double sink = settings.table.position.z() - (plant->state().contact_position.z() - 0.015);
  EXPECT_NEAR(sink, push.z() / 1e4, 0.2 * push.z() / 1e4);
}

TEST(SimBullet, TiltRotatesTheNormal) {
  const auto setup = iiwa();
  const Eigen::VectorXd q0 = study_q0();
  const double tilt = 6.0 * std::numbers::pi / 180.0;
  const Eigen::Vector3d n(0.0, -std::sin(tilt), std::cos(tilt));
  BulletPlantSettings settings;
  settings.table.tilt_deg = 6.0;
  settings.table.position = contact_position(setup, q0) - 0.015 * n;
  settings.measured_force = MeasuredForce::table_normal;
  auto plant = make(setup, settings);
  EXPECT_LT((plant->table_normal() - n).norm(), 1e-15);
  ASSERT_TRUE(plant->reset(q0, Eigen::VectorXd::Zero(6)));
  const Eigen::Vector3d measured = press(*plant, setup, 30.0 * n, 2.0);
  ASSERT_TRUE(plant->contact_normal());
  EXPECT_LT((*plant->contact_normal() - n).norm(), 1e-9) << plant->contact_normal()->transpose();
  EXPECT_LT((measured - 30.0 * n).norm(), 0.3) << measured.transpose();
  EXPECT_EQ(plant->state().force_axis, plant->table_normal());
  EXPECT_NEAR(plant->state().normal_force, n.dot(plant->state().contact_force), 1e-12);
  EXPECT_NEAR(n.dot(measured), 30.0, 0.3);
  EXPECT_NEAR(measured.z(), 30.0 * std::cos(tilt), 0.3);
}

TEST(SimBullet, ResetRestoresTheStateAndReplaysBitForBit) {
  const auto setup = iiwa();
  const Eigen::VectorXd q0 = study_q0();
  BulletPlantSettings settings;
  settings.table.position = contact_position(setup, q0) - Eigen::Vector3d(0.0, 0.0, 0.02);
  auto plant = make(setup, settings);
  const Model& model = *setup.model;
  const auto run = [&] {
    EXPECT_TRUE(plant->reset(q0, Eigen::VectorXd::Zero(6)));
    EXPECT_EQ(plant->state().q, q0);
    EXPECT_EQ(plant->state().v, Eigen::VectorXd::Zero(6));
    EXPECT_EQ(plant->state().time, 0.0);
    EXPECT_EQ(plant->state().contact_force, Eigen::Vector3d::Zero());
    Data data(model);
    std::vector<double> trace;
    // Falls onto the table 5 mm below and bounces on it: contacts start and end.
    for (int k = 0; k < 1500; ++k) {
      Eigen::VectorXd tau = multibody::compute_generalized_gravity(model, data, plant->state().q);
      tau *= 0.9 + 0.1 * std::cos(0.01 * k);
      plant->step(tau);
      for (double x : plant->state().q) trace.push_back(x);
      for (double x : plant->state().v) trace.push_back(x);
      for (double x : plant->state().contact_force) trace.push_back(x);
    }
    return trace;
  };
  const auto first = run();
  const auto second = run();
  ASSERT_EQ(first.size(), second.size());
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(double)), 0);
  // The run did touch the table.
  double max_force = 0.0;
  for (std::size_t i = 14; i < first.size(); i += 15) max_force = std::max(max_force, first[i]);
  EXPECT_GT(max_force, 1.0);
}

// The whole low level of the study (imperfections, PID) over Bullet, holding the robot up with
// τ^d = g(q̂): the run is reproducible bit for bit for a seed, another seed differs, and the PID
// keeps the applied torque near the desired one despite the bias.
TEST(SimBullet, ImperfectRunReplaysForASeed) {
  const auto setup = iiwa();
  const Eigen::VectorXd q0 = study_q0();
  plant::ImperfectionSettings settings;
  settings.actuation.noise = plant::TorqueNoise{plant::reference_torque_noise()};
  settings.ocp_delay = plant::OcpDelay{};
  auto plant = plant::ImperfectPlant::create(make(setup, without_table()), settings);
  ASSERT_TRUE(plant) << plant.error().to_string();
  const Model& model = *setup.model;
  Data data(model);
  double max_torque_error = 0.0;
  const auto run = [&](std::uint64_t seed) {
    max_torque_error = 0.0;
    EXPECT_TRUE(plant->reset(q0, Eigen::VectorXd::Zero(6), seed));
    std::vector<double> trace;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::VectorXd tau_d =
          multibody::compute_generalized_gravity(model, data, plant->measurement().q);
      plant->step(tau_d);
      if (k > 1000) {
        max_torque_error = std::max(
            max_torque_error, (plant->applied_torque() - plant->delayed_desired_torque()).norm());
      }
      for (double x : plant->true_state().q) trace.push_back(x);
      for (double x : plant->measurement().q) trace.push_back(x);
      for (double x : plant->applied_torque()) trace.push_back(x);
    }
    return trace;
  };
  const auto first = run(19);
  const double error_19 = max_torque_error;
  const auto other = run(71);
  const auto second = run(19);
  ASSERT_EQ(first.size(), second.size());
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(double)), 0);
  EXPECT_NE(first, other);
  // Without the PID, the same run keeps the bias (b = 2 N·m on each joint) in τ̂ - τ^d.
  settings.pid.reset();
  plant = plant::ImperfectPlant::create(make(setup, without_table()), settings);
  ASSERT_TRUE(plant);
  run(19);
  const double open_loop_error = max_torque_error;
  std::printf("max |tau_hat - tau_d| over the last 0.5 s: PID %.3f N.m, open loop %.3f N.m\n",
              error_19, open_loop_error);
  EXPECT_LT(error_19, 0.5 * open_loop_error);
}

TEST(SimBullet, RefusesBadResets) {
  const auto setup = iiwa();
  auto plant = make(setup, without_table());
  EXPECT_FALSE(plant->reset(Eigen::VectorXd::Zero(5), Eigen::VectorXd::Zero(6)));
  Eigen::VectorXd q = study_q0();
  q[2] = std::nan("");
  EXPECT_FALSE(plant->reset(q, Eigen::VectorXd::Zero(6)));
}

TEST(SimBullet, PluginRegistersAPlantThatReadsItsConfig) {
  plugin::Registry registry;
  auto info = plugin::load_plugin(FFMPC_SIM_BULLET_PLUGIN, registry);
  ASSERT_TRUE(info) << info.error().to_string();
  EXPECT_TRUE(registry.contains("plant", "sim_bullet"));

  auto config = Config::parse(R"([plant]
plugin = "sim_bullet"
rate_hz = 1000
measured_force = "table_normal"
[plant.table]
position = [0.6, 0, 0.0]
tilt_deg = -4
damping = 500
)",
                              "configs/x.toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto view = config->root().table("plant");
  ASSERT_TRUE(view);
  (void)view->get_string("plugin");
  const auto setup = iiwa();
  auto made = registry.create<plant::Plant>("sim_bullet", *view, setup);
  ASSERT_TRUE(made) << made.error().to_string();
  EXPECT_EQ((*made)->rate_hz(), 1000.0);
  EXPECT_EQ((*made)->nv(), 6);
  EXPECT_TRUE(config->check_unknown_keys()) << config->check_unknown_keys().error().to_string();
  // The same table read directly.
  auto settings = read_settings(*config->root().table("plant"));
  ASSERT_TRUE(settings) << settings.error().to_string();
  EXPECT_EQ(settings->table.damping, 500.0);
  EXPECT_EQ(settings->table.stiffness, 1e4);
  EXPECT_EQ(settings->table.tilt_deg, -4.0);
  EXPECT_EQ(settings->table.position, Eigen::Vector3d(0.6, 0.0, 0.0));
  EXPECT_EQ(settings->measured_force, MeasuredForce::table_normal);

  auto bad = Config::parse("[plant]\nmeasured_force = \"z\"\n", "configs/bad.toml");
  ASSERT_TRUE(bad);
  auto refused = registry.create<plant::Plant>("sim_bullet", *bad->root().table("plant"), setup);
  ASSERT_FALSE(refused);
  const std::string message = refused.error().to_string();
  EXPECT_NE(message.find("configs/bad.toml:2"), std::string::npos) << message;
  EXPECT_NE(message.find("measured_force"), std::string::npos) << message;
}

}  // namespace
}  // namespace ffmpc::sim_bullet
