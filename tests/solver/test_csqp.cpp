// The constrained SQP (CsqpSolver): LQ problems with active bounds against a dense QP solution,
// bounds never violated, a nonlinear problem with an active torque limit converging to the KKT
// tolerance, and no change when there are no constraints.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>

#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/csqp.hpp"
#include "ffmpc_test/dense_qp.hpp"
#include "ffmpc_test/linear_dynamics.hpp"
#include "ffmpc_test/pendulum_swing_up.hpp"

namespace ffmpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kNx = 4, kNu = 2, kNr = 3, kN = 8;
constexpr double kInf = std::numeric_limits<double>::infinity();

// x+ = A x + B u + c with random affine residual costs on (q = x, tau = u), a terminal one on q.
ocp::Problem make_lq_problem(const ocp::NodeConstraints& running_constraints,
                             const ocp::NodeConstraints& terminal_constraints) {
  std::srand(11);
  const MatrixXd A = MatrixXd::Identity(kNx, kNx) + 0.1 * MatrixXd::Random(kNx, kNx);
  auto dynamics = std::make_shared<test::LinearDynamics>(A, MatrixXd::Random(kNx, kNu),
                                                         VectorXd::Random(kNx), 0.1);
  std::vector<std::unique_ptr<ocp::Action>> nodes;
  for (int k = 0; k < kN; ++k) {
    auto a = std::make_unique<ocp::Action>(dynamics, false);
    auto cost = std::make_unique<test::AffineSignalCost>(
        MatrixXd::Random(kNr, kNx), MatrixXd::Random(kNr, kNu), 3.0 * VectorXd::Random(kNr));
    cost->set_weight(2.0);
    EXPECT_TRUE(a->add_cost("affine", std::move(cost)).has_value());
    auto reg = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::tau, kNu);
    reg->set_weight(0.5);
    EXPECT_TRUE(a->add_cost("tau", std::move(reg)).has_value());
    EXPECT_TRUE(a->set_constraints(running_constraints).has_value());
    nodes.push_back(std::move(a));
  }
  auto terminal = std::make_unique<ocp::Action>(dynamics, true);
  auto cost = std::make_unique<test::AffineSignalCost>(
      MatrixXd::Random(kNx, kNx), MatrixXd::Zero(kNx, kNu), 3.0 * VectorXd::Random(kNx));
  cost->set_weight(3.0);
  EXPECT_TRUE(terminal->add_cost("affine", std::move(cost)).has_value());
  EXPECT_TRUE(terminal->set_constraints(terminal_constraints).has_value());
  auto problem = ocp::Problem::make(VectorXd::Random(kNx), std::move(nodes), std::move(terminal));
  EXPECT_TRUE(problem.has_value());
  return std::move(*problem);
}

ocp::SignalBound bound(ocp::Signal s, VectorXd lower, VectorXd upper) {
  return {s, std::move(lower), std::move(upper)};
}

solver::SqpOptions exact_options() {
  solver::SqpOptions o;
  o.reg_init = 0.0;
  o.reg_min = 0.0;
  o.kkt_tolerance = 1e-10;
  o.max_iterations = 20;
  return o;
}

solver::CsqpOptions tight_qp() {
  solver::CsqpOptions qp;
  qp.qp_tolerance_abs = 1e-12;
  qp.qp_tolerance_rel = 1e-12;
  qp.qp_max_iterations = 5000;
  return qp;
}

// Boxes on u at every node and on x at nodes 1..N, tight enough that many are active.
struct BoxedLq {
  ocp::NodeConstraints running, terminal;
  BoxedLq() {
    running.bounds.push_back(
        bound(ocp::Signal::tau, VectorXd::Constant(kNu, -0.6), VectorXd::Constant(kNu, 0.5)));
    VectorXd upper = VectorXd::Constant(kNx, kInf);
    upper[1] = 0.3;
    VectorXd lower = VectorXd::Constant(kNx, -kInf);
    lower[2] = -0.2;
    running.bounds.push_back(bound(ocp::Signal::q, lower, upper));
    terminal.bounds.push_back(bound(ocp::Signal::q, lower, upper));
  }
};

void expect_matches_dense(const solver::CsqpSolver& csqp, const ocp::Problem& problem,
                          const test::DenseQpSolution& dense, double tolerance) {
  for (int k = 0; k <= kN; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_LT((csqp.xs()[i] - dense.z.segment(test::dense_x_offset(problem, k), kNx))
                  .lpNorm<Eigen::Infinity>(),
              tolerance)
        << "x node " << k;
    if (k == kN) continue;
    EXPECT_LT((csqp.us()[i] - dense.z.segment(test::dense_u_offset(problem, k), kNu))
                  .lpNorm<Eigen::Infinity>(),
              tolerance)
        << "u node " << k;
  }
}

TEST(DenseQp, InteriorPointMatchesAKnownBoxedSolution) {
  // min 1/2 |z - (2, -3)|^2 s.t. z_0 + z_1 = 0, -1 <= z <= 1: z = (1, -1), multipliers known.
  test::DenseQp qp;
  qp.H = MatrixXd::Identity(2, 2);
  qp.g = -Eigen::Vector2d(2.0, -3.0);
  qp.C = MatrixXd::Ones(1, 2);
  qp.d = VectorXd::Zero(1);
  qp.lower = VectorXd::Constant(2, -1.0);
  qp.upper = VectorXd::Constant(2, 1.0);
  const test::DenseQpSolution s = test::solve_dense_qp(qp);
  ASSERT_TRUE(s.converged);
  EXPECT_EQ(s.active, 2);
  EXPECT_NEAR(s.z[0], 1.0, 1e-12);
  EXPECT_NEAR(s.z[1], -1.0, 1e-12);
}

TEST(Csqp, LqProblemWithActiveBoundsMatchesTheDenseQpSolution) {
  const BoxedLq boxes;
  ocp::Problem problem = make_lq_problem(boxes.running, boxes.terminal);
  solver::CsqpSolver csqp(problem, exact_options(), tight_qp());
  EXPECT_EQ(csqp.constraint_count(), kN * kNu + kN * 2);

  // The dense QP of the same problem at the solver's initial iterate (zeros, x_0 = x0).
  std::vector<VectorXd> xs(kN + 1, VectorXd::Zero(kNx)), us(kN, VectorXd::Zero(kNu));
  for (VectorXd& x : xs) x = problem.x0();
  const test::DenseQp qp = test::make_dense_qp(problem, xs, us);
  test::DenseQpSolution dense = test::solve_dense_qp(qp);
  ASSERT_TRUE(dense.converged);
  ASSERT_GE(dense.active, 4) << "the bounds must be active for the test to mean anything";
  for (int k = 0; k <= kN; ++k) {
    dense.z.segment(test::dense_x_offset(problem, k), kNx) += xs[static_cast<std::size_t>(k)];
  }

  const solver::SolveReport& report = csqp.solve();
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt;
  EXPECT_LE(report.kkt, 1e-10);
  EXPECT_GT(report.qp_iterations, 1);
  EXPECT_LE(csqp.constraint_violation(csqp.xs(), csqp.us()), 1e-9);
  expect_matches_dense(csqp, problem, dense, 1e-8);
}

TEST(Csqp, UnconstrainedSolutionDiffersSoTheBoundsMatter) {
  const BoxedLq boxes;
  ocp::Problem bounded = make_lq_problem(boxes.running, boxes.terminal);
  ocp::Problem free = make_lq_problem({}, {});
  solver::CsqpSolver csqp(bounded, exact_options(), tight_qp());
  solver::SqpSolver sqp(free, exact_options());
  ASSERT_TRUE(csqp.solve().converged);
  ASSERT_TRUE(sqp.solve().converged);
  double difference = 0.0;
  for (std::size_t k = 0; k < sqp.us().size(); ++k) {
    difference = std::max(difference, (csqp.us()[k] - sqp.us()[k]).lpNorm<Eigen::Infinity>());
  }
  EXPECT_GT(difference, 1e-2);
  EXPECT_GT(csqp.constraint_violation(sqp.xs(), sqp.us()), 1e-2);
}

TEST(Csqp, WithoutConstraintsItIsTheSqp) {
  ocp::Problem a = make_lq_problem({}, {});
  ocp::Problem b = make_lq_problem({}, {});
  solver::CsqpSolver csqp(a, exact_options());
  solver::SqpSolver sqp(b, exact_options());
  EXPECT_EQ(csqp.constraint_count(), 0);
  const solver::SolveReport rc = csqp.solve();
  const solver::SolveReport rs = sqp.solve();
  EXPECT_EQ(rc.iterations, rs.iterations);
  EXPECT_EQ(rc.qp_iterations, 0);
  for (std::size_t k = 0; k < sqp.us().size(); ++k) EXPECT_EQ(csqp.us()[k], sqp.us()[k]);
}

TEST(Csqp, EveryReturnedIterateRespectsTheBounds) {
  // Loose QP tolerance and an iteration limit: whatever is returned is projected.
  const BoxedLq boxes;
  ocp::Problem problem = make_lq_problem(boxes.running, boxes.terminal);
  solver::CsqpOptions loose;
  loose.qp_max_iterations = 3;
  loose.qp_tolerance_abs = 1e-2;
  for (int iterations = 0; iterations <= 4; ++iterations) {
    solver::SqpOptions o = exact_options();
    o.max_iterations = iterations;
    solver::CsqpSolver csqp(problem, o, loose);
    csqp.solve();
    EXPECT_LE(csqp.constraint_violation(csqp.xs(), csqp.us()), 1e-9) << iterations;
  }
}

// A pendulum swing-up whose unconstrained torque exceeds the limit: the constrained solve stops
// at the KKT tolerance (the multipliers enter the test) with the limit active.
TEST(Csqp, PendulumWithAnActiveTorqueLimitConvergesToTheKktTolerance) {
  ocp::Problem free = test::make_pendulum_swing_up(VectorXd::Zero(2), kInf);
  solver::SqpOptions o;
  o.kkt_tolerance = 1e-6;
  o.max_iterations = 200;
  solver::SqpSolver sqp(free, o);
  ASSERT_TRUE(sqp.solve().converged);
  double peak = 0.0;
  for (const VectorXd& u : sqp.us()) peak = std::max(peak, std::abs(u[0]));
  const double limit = 0.7 * peak;

  ocp::Problem problem = test::make_pendulum_swing_up(VectorXd::Zero(2), limit);
  solver::CsqpOptions qp;
  qp.qp_tolerance_abs = 1e-8;
  qp.qp_tolerance_rel = 1e-8;
  qp.qp_max_iterations = 2000;
  solver::CsqpSolver csqp(problem, o, qp);
  const solver::SolveReport& report = csqp.solve();
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt << " after " << report.iterations;
  EXPECT_LE(report.kkt, 1e-6);
  int active = 0;
  for (const VectorXd& u : csqp.us()) {
    EXPECT_LE(std::abs(u[0]), limit + 1e-9);
    if (std::abs(u[0]) > limit - 1e-6) ++active;
  }
  EXPECT_GT(active, 0);
  EXPECT_NEAR(csqp.xs().back()[0], std::numbers::pi, 0.1);
}

TEST(NodeConstraints, RefuseBoundsThatDoNotFitTheLayout) {
  auto dynamics = std::make_shared<test::PendulumDynamics>(0.02);
  ocp::Action a(dynamics, false);
  ocp::NodeConstraints wrong_size;
  wrong_size.bounds.push_back(bound(ocp::Signal::tau, VectorXd::Zero(2), VectorXd::Zero(2)));
  EXPECT_FALSE(a.set_constraints(wrong_size).has_value());
  ocp::NodeConstraints absent;
  absent.bounds.push_back(bound(ocp::Signal::lambda, VectorXd::Zero(1), VectorXd::Zero(1)));
  EXPECT_FALSE(a.set_constraints(absent).has_value());
  ocp::NodeConstraints crossed;
  crossed.bounds.push_back(
      bound(ocp::Signal::tau, VectorXd::Constant(1, 1.0), VectorXd::Constant(1, -1.0)));
  EXPECT_FALSE(a.set_constraints(crossed).has_value());
  ocp::NodeConstraints cone;
  cone.friction_cone = ocp::FrictionCone{0.5};
  const auto refused = a.set_constraints(cone);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().to_string().find("friction cone"), std::string::npos);
}

}  // namespace
}  // namespace ffmpc
