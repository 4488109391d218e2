// The 7-DoF iiwa end-effector reach in free space (N = 50, dt = 10 ms) converges to KKT 1e-6,
// re-solves warm-started after a small change of x0 in fewer iterations, and allocates nothing.
#include <gtest/gtest.h>

#include "ffmpc/multibody/frames.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc_test/allocation_counter.hpp"
#include "ffmpc_test/iiwa_reach.hpp"

namespace ffmpc {
namespace {

solver::SqpOptions reach_options() {
  solver::SqpOptions options;
  options.kkt_tolerance = 1e-6;
  options.max_iterations = 200;
  return options;
}

TEST(IiwaReach, ConvergesToKkt1e6AndReachesTheTarget) {
  auto model = test::load_iiwa();
  ocp::Problem problem = test::make_iiwa_reach(model, 50, 0.01);
  solver::SqpSolver sqp(problem, reach_options());
  const solver::SolveReport& report = sqp.solve();
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt << " after " << report.iterations;
  EXPECT_LE(report.kkt, 1e-6);
  EXPECT_LT(report.gap_norm, 1e-6);
  EXPECT_FALSE(report.failed);

  multibody::Data data(*model);
  multibody::forward_kinematics(*model, data, sqp.xs().back().head(7));
  const auto frame = model->frame_id("contact");
  ASSERT_TRUE(frame.has_value());
  const Eigen::Vector3d p = multibody::update_frame_placement(*model, data, *frame).translation;
  EXPECT_LT((p - Eigen::Vector3d(0.65, 0.0, 0.01)).norm(), 0.02) << p.transpose();
}

TEST(IiwaReach, WarmStartAfterASmallChangeOfX0ConvergesInFewerIterations) {
  auto model = test::load_iiwa();
  ocp::Problem problem = test::make_iiwa_reach(model, 50, 0.01);
  solver::SqpSolver warm(problem, reach_options());
  ASSERT_TRUE(warm.solve().converged);

  Eigen::VectorXd x0 = problem.x0();
  x0.head(7) += 0.01 * Eigen::VectorXd::Ones(7);
  x0.tail(7) += 0.05 * Eigen::VectorXd::Ones(7);
  problem.set_x0(x0);
  test::reset_allocation_count();
  warm.solve();
  EXPECT_EQ(test::allocation_count(), 0u);
  const solver::SolveReport warm_report = warm.report();
  ASSERT_TRUE(warm_report.converged);

  ocp::Problem cold_problem = test::make_iiwa_reach(model, 50, 0.01);
  cold_problem.set_x0(x0);
  solver::SqpSolver cold(cold_problem, reach_options());
  const solver::SolveReport cold_report = cold.solve();
  ASSERT_TRUE(cold_report.converged) << cold_report.iterations << " kkt " << cold_report.kkt;
  EXPECT_LT(warm_report.iterations, cold_report.iterations);
  EXPECT_LT((warm.us()[0] - cold.us()[0]).lpNorm<Eigen::Infinity>(), 1e-3);
}

}  // namespace
}  // namespace ffmpc
