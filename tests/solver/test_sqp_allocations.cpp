// A full solve allocates nothing on the heap after the first (docs/architecture.md: the
// real-time loop allocates nothing).
#include <gtest/gtest.h>

#include <numbers>

#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc_test/allocation_counter.hpp"
#include "ffmpc_test/linear_dynamics.hpp"

namespace ffmpc {
namespace {

TEST(SqpAllocations, SolvesAfterTheFirstAllocateNothing) {
  auto dynamics = std::make_shared<test::PendulumDynamics>(0.02);
  ocp::Action running(dynamics, false);
  auto tau = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::tau, 1);
  tau->set_weight(1e-2);
  ASSERT_TRUE(running.add_cost("tau", std::move(tau)).has_value());
  auto terminal = std::make_unique<ocp::Action>(dynamics, true);
  auto q = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::q, 1);
  q->set_weight(1e3);
  q->set_reference(Eigen::VectorXd::Constant(1, std::numbers::pi));
  ASSERT_TRUE(terminal->add_cost("q", std::move(q)).has_value());
  auto problem = ocp::Problem::make(Eigen::VectorXd::Zero(2), running, 50, std::move(terminal));
  ASSERT_TRUE(problem.has_value());
  solver::SqpOptions options;
  options.max_iterations = 8;
  options.filter_size = 4;
  solver::SqpSolver sqp(*problem, options);
  sqp.solve();

  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd reference = Eigen::VectorXd::Constant(1, 3.0);
  test::reset_allocation_count();
  for (int cycle = 0; cycle < 20; ++cycle) {
    // One MPC cycle: new measurement, new reference, shift, solve, read the first control.
    x0[0] = 0.01 * cycle;
    problem->set_x0(x0);
    reference[0] = 3.0 + 0.001 * cycle;
    problem->terminal().find_cost("q")->set_reference(reference);
    problem->running(cycle % 50).find_cost("tau")->set_active(cycle % 2 == 0);
    sqp.shift();
    const solver::SolveReport& report = sqp.solve();
    EXPECT_GT(report.iterations, 0);
    EXPECT_EQ(sqp.K0().cols(), 2);
  }
  EXPECT_EQ(test::allocation_count(), 0u);
}

TEST(SqpAllocations, TheCounterSeesAllocations) {
  test::reset_allocation_count();
  auto p = std::make_unique<int>(1);
  EXPECT_EQ(test::allocation_count(), 1u);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(100);  // Eigen allocates with malloc
  EXPECT_EQ(test::allocation_count(), 2u);
  EXPECT_EQ(v.size() + *p, 101);
}

}  // namespace
}  // namespace ffmpc
