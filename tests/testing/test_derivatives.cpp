// The derivative checker: right derivatives pass, and one wrong entry fails naming its block and
// entry, for a contact model, a dynamics, a cost term and a whole node.
#include <gtest/gtest.h>

#include <memory>

#include "ffmpc/testing/derivatives.hpp"
#include "ffmpc_test/iiwa_reach.hpp"

namespace ffmpc {
namespace {

using Eigen::VectorXd;

// λ̇ = -k ṗ - b p̈ + c Δp² - d λ on the z axis; `wrong` adds an error to one derivative entry.
class Quadratic final : public mpc::ContactModel {
 public:
  Quadratic(const ocp::ContactFrame& contact, double wrong)
      : ContactModel(contact), wrong_(wrong) {}
  void calc_law(mpc::ContactModelData& d, const mpc::ContactKinematics& k,
                const Eigen::Vector3d& lambda) const override {
    d.law.rate.z() = -1e3 * k.velocity.z() - 1e2 * k.acceleration.z() +
                     5.0 * k.deflection.squaredNorm() - 3.0 * lambda.z();
  }
  void calc_law_diff(mpc::ContactModelData& d, const mpc::ContactKinematics& k,
                     const Eigen::Vector3d&) const override {
    d.law.drate_ddeflection.row(2) = 10.0 * k.deflection.transpose();
    d.law.drate_dvelocity.row(2) << 0.0, wrong_, -1e3;
    d.law.drate_dacceleration.row(2) << 0.0, 0.0, -1e2;
    d.law.drate_dlambda(2, 2) = -3.0;
  }

 private:
  double wrong_;
};

ocp::ContactFrame z_contact() {
  return {multibody::FrameId{0}, 1, {2, 0, 0}};
}

TEST(DerivativeCheck, PassesARightContactModelAndNamesTheWrongEntry) {
  const auto points =
      testing::random_contact_points(1, {}, Eigen::Vector3d(0.01, 0.1, 1.0), 50.0, 5, 3);
  const auto right = testing::check_contact_model(Quadratic(z_contact(), 0.0), points);
  EXPECT_TRUE(right.passes(1e-8)) << right.to_string(1e-8);
  ASSERT_EQ(right.blocks().size(), 4u);

  const auto wrong = testing::check_contact_model(Quadratic(z_contact(), 0.01), points);
  const auto failed = wrong.over(1e-6);
  ASSERT_EQ(failed.size(), 1u) << wrong.to_string(1e-6);
  EXPECT_EQ(failed[0].block, "d(rate)/d(velocity)");
  EXPECT_EQ(failed[0].row, 0);
  EXPECT_EQ(failed[0].col, 1);
  EXPECT_NEAR(failed[0].analytic - failed[0].numeric, 0.01, 1e-6);
  EXPECT_NE(
      wrong.to_string(1e-6).find(
          "FAIL d(rate)/d(velocity): error 1.00e-05 at entry (0, 1) of point 0: analytic 0.01, "
          "central differences 0"),
      std::string::npos)
      << wrong.to_string(1e-6);
}

// A Dynamics whose F_u has one wrong entry.
class WrongFu final : public ocp::Dynamics {
 public:
  explicit WrongFu(std::shared_ptr<const ocp::Dynamics> inner)
      : Dynamics(inner->state_ptr(), inner->nu(), inner->dt(), inner->signal_layout()),
        inner_(std::move(inner)) {}
  [[nodiscard]] std::unique_ptr<ocp::DynamicsData> make_data() const override {
    return inner_->make_data();
  }
  void calc(ocp::DynamicsData& d, const ocp::ContactMode& c, const Eigen::Ref<const VectorXd>& x,
            const Eigen::Ref<const VectorXd>& u) const override {
    inner_->calc(d, c, x, u);
  }
  void calc_diff(ocp::DynamicsData& d, const ocp::ContactMode& c,
                 const Eigen::Ref<const VectorXd>& x,
                 const Eigen::Ref<const VectorXd>& u) const override {
    inner_->calc_diff(d, c, x, u);
    d.Fu(9, 4) += 0.5;
  }

 private:
  std::shared_ptr<const ocp::Dynamics> inner_;
};

std::vector<testing::NodePoint> iiwa_points(const ocp::Problem& problem) {
  const VectorXd x0 = problem.x0();
  const std::vector<ocp::ContactMode> modes{ocp::ContactMode{}};
  return testing::random_points(x0, VectorXd::Constant(problem.nu(), 2.0), modes, {3, 7, 0.3});
}

TEST(DerivativeCheck, PassesTheIiwaNodesAndNamesAWrongDynamicsEntry) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 2, 0.01);
  const auto points = iiwa_points(problem);
  const ocp::Dynamics& dynamics = problem.running(0).dynamics();
  const auto right = testing::check_dynamics(dynamics, points);
  EXPECT_TRUE(right.passes(1e-6)) << right.to_string(1e-6);
  for (std::size_t i = 0; i < problem.running(0).cost_count(); ++i) {
    const auto cost = testing::check_cost(problem.running(0).cost(i), dynamics, points);
    EXPECT_TRUE(cost.passes(1e-6)) << problem.running(0).cost_name(i) << "\n"
                                   << cost.to_string(1e-6);
  }
  for (ocp::Action* node : {&problem.running(0), &problem.terminal()}) {
    const auto action = testing::check_action(*node, points);
    EXPECT_TRUE(action.passes(1e-6)) << action.to_string(1e-6);
  }

  const WrongFu wrong(problem.running(0).dynamics_ptr());
  const auto failed = testing::check_dynamics(wrong, points).over(1e-6);
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].block, "Fu");
  EXPECT_EQ(failed[0].row, 9);
  EXPECT_EQ(failed[0].col, 4);
  // The same wrong entry seen through a whole node: F_u only (the cost gradient is its own).
  ocp::Action node(std::make_shared<const WrongFu>(problem.running(0).dynamics_ptr()), false);
  const auto node_failed = testing::check_action(node, points).over(1e-6);
  ASSERT_EQ(node_failed.size(), 1u);
  EXPECT_EQ(node_failed[0].block, "Fu");
}

// r = τ with a wrong dr/dτ entry.
class WrongTorqueCost final : public ocp::Cost {
 public:
  explicit WrongTorqueCost(int nv) : Cost(nv, 0) {}
  [[nodiscard]] Status check(const ocp::SignalLayout& layout) const override {
    return ocp::require_signal(layout, ocp::Signal::tau, "wrong_torque");
  }
  void calc(ocp::CostData& d, const ocp::Signals& s) const override {
    d.r = s.value(ocp::Signal::tau);
  }
  void calc_diff(ocp::CostData& d, const ocp::Signals& s) const override {
    d.R.setZero();
    s.chain_identity(ocp::Signal::tau, 1.0, d.R);
    d.R(2, s.col_begin(ocp::Signal::tau) + 2) = 1.25;
    d.col_begin = s.col_begin(ocp::Signal::tau);
    d.col_end = s.col_end(ocp::Signal::tau);
  }
  [[nodiscard]] std::unique_ptr<Cost> clone() const override {
    return std::make_unique<WrongTorqueCost>(*this);
  }
};

TEST(DerivativeCheck, NamesAWrongCostEntryAndTheNodeGradient) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 2, 0.01);
  const auto points = iiwa_points(problem);
  const WrongTorqueCost cost(problem.nu());
  const auto failed = testing::check_cost(cost, problem.running(0).dynamics(), points).over(1e-6);
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].block, "dr/dz");
  EXPECT_EQ(failed[0].row, 2);
  EXPECT_EQ(failed[0].col, problem.ndx() + 2);
  EXPECT_NEAR(failed[0].analytic, 1.25, 1e-12);
  EXPECT_NEAR(failed[0].numeric, 1.0, 1e-6);

  ocp::Action node(problem.running(0).dynamics_ptr(), false);
  ASSERT_TRUE(node.add_cost("wrong", std::make_unique<WrongTorqueCost>(problem.nu())));
  const auto node_failed = testing::check_action(node, points).over(1e-6);
  ASSERT_EQ(node_failed.size(), 1u);
  EXPECT_EQ(node_failed[0].block, "Lz");
  EXPECT_EQ(node_failed[0].col, problem.ndx() + 2);
}

}  // namespace
}  // namespace ffmpc
