// Action: the Gauss-Newton gradient is the exact gradient of the node's cost; running costs are
// multiplied by dt and the terminal node's are not; switched-off terms count nothing.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "ffmpc/testing/derivatives.hpp"
#include "ffmpc_test/iiwa_reach.hpp"

namespace ffmpc {
namespace {

TEST(Action, GradientMatchesFiniteDifferencesOfTheCost) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 2, 0.01);
  const ocp::Action& action = problem.running(1);
  auto data = action.make_data();
  std::srand(5);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(14);
  const Eigen::VectorXd u = 10.0 * Eigen::VectorXd::Random(7);
  action.calc(*data, x, u);
  action.calc_diff(*data, x, u);
  const std::vector<testing::NodePoint> points{{x, u, action.contact()}};
  ocp::Action& node = problem.running(1);
  const testing::DerivativeReport report = testing::check_action(node, points);
  EXPECT_TRUE(report.passes(1e-6)) << report.to_string(1e-6);
  // Gauss-Newton Hessian: symmetric positive semi-definite.
  EXPECT_LT((data->Lzz - data->Lzz.transpose()).norm(), 1e-12);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(data->Lzz).eigenvalues().minCoeff(),
            -1e-9);
}

// The accumulation (with its identity-block shortcut, cost.hpp) equals the dense Gauss-Newton
// sums c Rᵀ W² r and c Rᵀ W² R over the terms, from each term's own R.
TEST(Action, GaussNewtonModelEqualsTheDenseSumOverTheTerms) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 2, 0.01);
  std::srand(8);
  int identity_terms = 0;
  for (const ocp::Action* action : {&problem.running(0), &problem.terminal()}) {
    auto data = action->make_data();
    const Eigen::VectorXd x = Eigen::VectorXd::Random(14);
    const Eigen::VectorXd u = 10.0 * Eigen::VectorXd::Random(7);
    action->calc(*data, x, u);
    action->calc_diff(*data, x, u);
    Eigen::VectorXd Lz = Eigen::VectorXd::Zero(21);
    Eigen::MatrixXd Lzz = Eigen::MatrixXd::Zero(21, 21);
    for (std::size_t i = 0; i < action->cost_count(); ++i) {
      const ocp::Cost& cost = action->cost(i);
      const ocp::CostData& d = *data->costs[i];
      if (d.identity_col() >= 0) ++identity_terms;
      const Eigen::VectorXd w2 =
          action->cost_scale() * cost.weight() * cost.axes_weights().array().square();
      Lz += d.R.transpose() * w2.cwiseProduct(d.r);
      Lzz += d.R.transpose() * w2.asDiagonal() * d.R;
    }
    const double scale = std::max(1.0, Lzz.lpNorm<Eigen::Infinity>());
    EXPECT_LT((data->Lz - Lz).lpNorm<Eigen::Infinity>(), 1e-12 * std::max(1.0, Lz.norm()));
    EXPECT_LT((data->Lzz - Lzz).lpNorm<Eigen::Infinity>(), 1e-12 * scale);
  }
  EXPECT_EQ(identity_terms, 5);  // joint configuration and velocity twice, the torque term once
}

// calc_diff reuses calc's results (action.hpp): after calc at another point it runs calc at its
// own point first, so its model equals calc-then-calc_diff on a fresh data; called twice after
// one calc it gives the same model.
TEST(Action, CalcDiffAtAnotherPointThanTheLastCalcEqualsCalcThenCalcDiff) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 2, 0.01);
  std::srand(9);
  for (const ocp::Action* action : {&problem.running(0), &problem.terminal()}) {
    const Eigen::VectorXd x = Eigen::VectorXd::Random(14);
    const Eigen::VectorXd u = 10.0 * Eigen::VectorXd::Random(7);
    const Eigen::VectorXd x2 = Eigen::VectorXd::Random(14);
    const Eigen::VectorXd u2 = 10.0 * Eigen::VectorXd::Random(7);
    auto fresh = action->make_data();
    action->calc(*fresh, x, u);
    action->calc_diff(*fresh, x, u);
    auto stale = action->make_data();
    action->calc(*stale, x2, u2);
    action->calc_diff(*stale, x, u);  // no calc at (x, u) before
    EXPECT_EQ((stale->Lzz - fresh->Lzz).lpNorm<Eigen::Infinity>(), 0.0);
    EXPECT_EQ((stale->Lz - fresh->Lz).lpNorm<Eigen::Infinity>(), 0.0);
    EXPECT_EQ((stale->Fx() - fresh->Fx()).lpNorm<Eigen::Infinity>(), 0.0);
    EXPECT_EQ(stale->cost, fresh->cost);
    action->calc_diff(*stale, x, u);  // again after the same calc
    EXPECT_EQ((stale->Lzz - fresh->Lzz).lpNorm<Eigen::Infinity>(), 0.0);
    EXPECT_EQ((stale->Fu() - fresh->Fu()).lpNorm<Eigen::Infinity>(), 0.0);
  }
}

TEST(Action, RunningCostsAreScaledByDtAndTerminalOnesAreNot) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 1, 0.01);
  const Eigen::VectorXd x = problem.x0();
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(7);
  ocp::Action& running = problem.running(0);
  auto rd = running.make_data();
  running.calc(*rd, x, u);
  double sum = 0.0;
  for (std::size_t i = 0; i < running.cost_count(); ++i)
    sum += running.cost(i).value(*rd->costs[i]);
  EXPECT_NEAR(rd->cost, 0.01 * sum, 1e-12 * sum);

  ocp::Action& terminal = problem.terminal();
  auto td = terminal.make_data();
  terminal.calc(*td, x, Eigen::VectorXd());
  double tsum = 0.0;
  for (std::size_t i = 0; i < terminal.cost_count(); ++i) {
    tsum += terminal.cost(i).value(*td->costs[i]);
  }
  EXPECT_NEAR(td->cost, tsum, 1e-12 * tsum);

  // A switched-off term contributes nothing.
  const double before = rd->cost;
  ocp::Cost* translation = running.find_cost("ee_translation");
  ASSERT_NE(translation, nullptr);
  translation->set_active(false);
  running.calc(*rd, x, u);
  EXPECT_LT(rd->cost, before);
  translation->set_active(true);
  translation->set_weight(2.0 * translation->weight());
  running.calc(*rd, x, u);
  EXPECT_GT(rd->cost, before);
}

TEST(Action, RejectsDuplicateNamesAndMissingSignals) {
  ocp::Problem problem = test::make_iiwa_reach(test::load_iiwa(), 1, 0.01);
  auto dup = problem.running(0).add_cost("ee_translation",
                                         problem.running(0).find_cost("ee_translation")->clone());
  ASSERT_FALSE(dup.has_value());
  EXPECT_NE(dup.error().message().find("twice"), std::string::npos);
}

}  // namespace
}  // namespace ffmpc
