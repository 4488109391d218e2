// The SQP on problems with known solutions: an LQ problem against a dense KKT solve, a pendulum
// swing-up, and warm starts.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc_test/linear_dynamics.hpp"

namespace ffmpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kN = 6;
constexpr double kDt = 0.1;

struct LqSetup {
  int nx = 4, nu = 2, nr = 3;  // state, control and residual sizes
  std::shared_ptr<test::LinearDynamics> dynamics;
  std::vector<test::AffineSignalCost> running;  // one per node
  test::AffineSignalCost terminal{MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1), VectorXd::Zero(1)};
  VectorXd running_w, terminal_w, tau_w;
  double c = 2.0, c_tau = 0.5, c_terminal = 3.0;
  VectorXd x0;
};

LqSetup make_lq(int nx = 4, int nu = 2, int nr = 3) {
  std::srand(7);
  LqSetup s;
  s.nx = nx;
  s.nu = nu;
  s.nr = nr;
  const MatrixXd A = MatrixXd::Identity(s.nx, s.nx) + 0.1 * MatrixXd::Random(s.nx, s.nx);
  s.dynamics = std::make_shared<test::LinearDynamics>(A, MatrixXd::Random(s.nx, s.nu),
                                                      VectorXd::Random(s.nx), kDt);
  for (int k = 0; k < kN; ++k) {
    s.running.emplace_back(MatrixXd::Random(s.nr, s.nx), MatrixXd::Random(s.nr, s.nu),
                           VectorXd::Random(s.nr));
  }
  s.terminal = test::AffineSignalCost(MatrixXd::Random(s.nx, s.nx), MatrixXd::Zero(s.nx, s.nu),
                                      VectorXd::Random(s.nx));
  s.running_w = VectorXd::Random(s.nr).cwiseAbs() + VectorXd::Constant(s.nr, 0.5);
  s.terminal_w = VectorXd::Random(s.nx).cwiseAbs() + VectorXd::Constant(s.nx, 0.5);
  s.tau_w = VectorXd::Constant(s.nu, 1.0);
  s.x0 = VectorXd::Random(s.nx);
  return s;
}

ocp::Problem make_lq_problem(const LqSetup& s) {
  std::vector<std::unique_ptr<ocp::Action>> nodes;
  for (int k = 0; k < kN; ++k) {
    auto a = std::make_unique<ocp::Action>(s.dynamics, false);
    auto cost = s.running[static_cast<std::size_t>(k)].clone();
    cost->set_weight(s.c);
    cost->set_axes_weights(s.running_w);
    EXPECT_TRUE(a->add_cost("affine", std::move(cost)).has_value());
    auto reg = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::tau, s.nu);
    reg->set_weight(s.c_tau);
    EXPECT_TRUE(a->add_cost("tau", std::move(reg)).has_value());
    nodes.push_back(std::move(a));
  }
  auto terminal = std::make_unique<ocp::Action>(s.dynamics, true);
  auto cost = s.terminal.clone();
  cost->set_weight(s.c_terminal);
  cost->set_axes_weights(s.terminal_w);
  EXPECT_TRUE(terminal->add_cost("affine", std::move(cost)).has_value());
  auto problem = ocp::Problem::make(s.x0, std::move(nodes), std::move(terminal));
  EXPECT_TRUE(problem.has_value());
  return std::move(*problem);
}

// The same LQ problem as one dense equality-constrained QP over
// z = (x_0, u_0, x_1, u_1, ..., x_N), solved through its KKT system.
struct DenseSolution {
  std::vector<VectorXd> xs, us;
};

DenseSolution dense_solve(const LqSetup& s, const VectorXd& x0) {
  const int nz = (kN + 1) * s.nx + kN * s.nu;
  auto xi = [&](int k) { return k * (s.nx + s.nu); };
  auto ui = [&](int k) { return k * (s.nx + s.nu) + s.nx; };
  MatrixXd H = MatrixXd::Zero(nz, nz);
  VectorXd g = VectorXd::Zero(nz);
  auto add_residual = [&](const MatrixXd& Jr, const VectorXd& r0, const VectorXd& w, double c) {
    const MatrixXd W = w.array().square().matrix().asDiagonal();
    H += c * Jr.transpose() * W * Jr;
    g += c * Jr.transpose() * W * r0;
  };
  for (int k = 0; k < kN; ++k) {
    const auto& cost = s.running[static_cast<std::size_t>(k)];
    MatrixXd Jr = MatrixXd::Zero(s.nr, nz);
    Jr.middleCols(xi(k), s.nx) = cost.Aq;
    Jr.middleCols(ui(k), s.nu) = cost.Atau;
    add_residual(Jr, cost.b, s.running_w, kDt * s.c);
    MatrixXd Ju = MatrixXd::Zero(s.nu, nz);
    Ju.middleCols(ui(k), s.nu).setIdentity();
    add_residual(Ju, VectorXd::Zero(s.nu), s.tau_w, kDt * s.c_tau);
  }
  MatrixXd JT = MatrixXd::Zero(s.nx, nz);
  JT.middleCols(xi(kN), s.nx) = s.terminal.Aq;
  add_residual(JT, s.terminal.b, s.terminal_w, s.c_terminal);

  const int nc = (kN + 1) * s.nx;
  MatrixXd C = MatrixXd::Zero(nc, nz);
  VectorXd d = VectorXd::Zero(nc);
  C.block(0, xi(0), s.nx, s.nx).setIdentity();
  d.head(s.nx) = x0;
  for (int k = 0; k < kN; ++k) {
    const int row = (k + 1) * s.nx;
    C.block(row, xi(k + 1), s.nx, s.nx).setIdentity();
    C.block(row, xi(k), s.nx, s.nx) = -s.dynamics->A;
    C.block(row, ui(k), s.nx, s.nu) = -s.dynamics->B;
    d.segment(row, s.nx) = s.dynamics->c;
  }
  MatrixXd KKT = MatrixXd::Zero(nz + nc, nz + nc);
  KKT.topLeftCorner(nz, nz) = H;
  KKT.topRightCorner(nz, nc) = C.transpose();
  KKT.bottomLeftCorner(nc, nz) = C;
  VectorXd rhs(nz + nc);
  rhs << -g, d;
  const VectorXd sol = KKT.fullPivLu().solve(rhs);
  DenseSolution out;
  for (int k = 0; k <= kN; ++k) out.xs.push_back(sol.segment(xi(k), s.nx));
  for (int k = 0; k < kN; ++k) out.us.push_back(sol.segment(ui(k), s.nu));
  return out;
}

solver::SqpOptions no_regularisation() {
  solver::SqpOptions options;
  options.reg_init = 0.0;
  options.reg_min = 0.0;
  options.kkt_tolerance = 1e-9;
  return options;
}

// At every size of sqp's fixed-size Riccati kernels (riccati.hpp) as well as at dynamic ones.
TEST(Sqp, LqProblemIsSolvedInOneIterationAndMatchesADenseKktSolve) {
  for (const auto& [nx, nu] :
       {std::pair{4, 2}, std::pair{14, 7}, std::pair{21, 7}, std::pair{12, 6}, std::pair{13, 6},
        std::pair{15, 6}, std::pair{18, 6}, std::pair{15, 7}}) {
    SCOPED_TRACE(testing::Message() << "nx " << nx << ", nu " << nu);
    const LqSetup setup = make_lq(nx, nu, 5);
    ocp::Problem problem = make_lq_problem(setup);
    solver::SqpSolver sqp(problem, no_regularisation());
    const solver::SolveReport& report = sqp.solve();
    EXPECT_TRUE(report.converged);
    EXPECT_EQ(report.iterations, 1);
    ASSERT_EQ(report.step_lengths.size(), 1u);
    EXPECT_EQ(report.step_lengths[0], 1.0);
    EXPECT_LT(report.kkt, 1e-9);
    EXPECT_LT(report.gap_norm, 1e-10);

    const DenseSolution dense = dense_solve(setup, setup.x0);
    for (int k = 0; k <= kN; ++k) {
      EXPECT_LT((sqp.xs()[static_cast<std::size_t>(k)] - dense.xs[static_cast<std::size_t>(k)])
                    .lpNorm<Eigen::Infinity>(),
                1e-10)
          << "node " << k;
    }
    for (int k = 0; k < kN; ++k) {
      EXPECT_LT((sqp.us()[static_cast<std::size_t>(k)] - dense.us[static_cast<std::size_t>(k)])
                    .lpNorm<Eigen::Infinity>(),
                1e-10)
          << "node " << k;
    }
  }
}

TEST(Sqp, FeedbackGainIsTheDerivativeOfTheFirstOptimalControlWithRespectToX0) {
  // In an LQ problem u_0*(x0) is affine in x0 and K0 is its slope: u = u_0* + K0 (x - x_0*).
  const LqSetup setup = make_lq();
  ocp::Problem problem = make_lq_problem(setup);
  solver::SqpSolver sqp(problem, no_regularisation());
  sqp.solve();
  // The gain comes from the backward pass at the initial guess; in an LQ problem it does not
  // depend on the linearisation point.
  const DenseSolution base = dense_solve(setup, setup.x0);
  MatrixXd slope(setup.nu, setup.nx);
  for (int j = 0; j < setup.nx; ++j) {
    VectorXd x0 = setup.x0;
    x0[j] += 1.0;
    slope.col(j) = dense_solve(setup, x0).us[0] - base.us[0];
  }
  EXPECT_LT((sqp.K0() - slope).lpNorm<Eigen::Infinity>(), 1e-9);
}

TEST(Sqp, LqSolutionWithRegularisationOnStillConvergesToTheDenseSolution) {
  const LqSetup setup = make_lq();
  ocp::Problem problem = make_lq_problem(setup);
  solver::SqpOptions options;
  options.reg_init = 1e-3;
  options.reg_min = 1e-9;
  options.kkt_tolerance = 1e-9;
  solver::SqpSolver sqp(problem, options);
  const solver::SolveReport& report = sqp.solve();
  EXPECT_TRUE(report.converged);
  EXPECT_GT(report.iterations, 1);  // the regularised first step is not exact
  const DenseSolution dense = dense_solve(setup, setup.x0);
  EXPECT_LT((sqp.us()[0] - dense.us[0]).lpNorm<Eigen::Infinity>(), 1e-7);
}

struct Pendulum {
  std::shared_ptr<test::PendulumDynamics> dynamics = std::make_shared<test::PendulumDynamics>(0.02);
  static constexpr int N = 100;

  ocp::Problem make(const VectorXd& x0) const {
    ocp::Action running(dynamics, false);
    VectorXd upright(1);
    upright << std::numbers::pi;
    auto tau = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::tau, 1);
    tau->set_weight(1e-2);
    EXPECT_TRUE(running.add_cost("tau", std::move(tau)).has_value());
    auto q = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::q, 1);
    q->set_weight(1e-1);
    q->set_reference(upright);
    EXPECT_TRUE(running.add_cost("q", std::move(q)).has_value());
    auto terminal = std::make_unique<ocp::Action>(dynamics, true);
    auto qT = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::q, 1);
    qT->set_weight(1e3);
    qT->set_reference(upright);
    EXPECT_TRUE(terminal->add_cost("q", std::move(qT)).has_value());
    auto vT = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::v, 1);
    vT->set_weight(1e2);
    EXPECT_TRUE(terminal->add_cost("v", std::move(vT)).has_value());
    auto problem = ocp::Problem::make(x0, running, N, std::move(terminal));
    EXPECT_TRUE(problem.has_value());
    return std::move(*problem);
  }
};

TEST(Sqp, PendulumSwingUpConvergesToKkt1e6) {
  const Pendulum pendulum;
  ocp::Problem problem = pendulum.make(VectorXd::Zero(2));
  solver::SqpOptions options;
  options.kkt_tolerance = 1e-6;
  solver::SqpSolver sqp(problem, options);
  const solver::SolveReport& report = sqp.solve();
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt;
  EXPECT_LE(report.kkt, 1e-6);
  EXPECT_GT(report.iterations, 1);
  EXPECT_LT(report.gap_norm, 1e-6);
  EXPECT_NEAR(sqp.xs().back()[0], std::numbers::pi, 0.05);
  EXPECT_NEAR(sqp.xs().back()[1], 0.0, 0.2);
}

TEST(Sqp, WarmStartedResolveAfterASmallChangeOfX0NeedsFewerIterations) {
  const Pendulum pendulum;
  ocp::Problem problem = pendulum.make(VectorXd::Zero(2));
  solver::SqpOptions options;
  options.kkt_tolerance = 1e-6;
  solver::SqpSolver warm(problem, options);
  ASSERT_TRUE(warm.solve().converged);

  VectorXd x0(2);
  x0 << 0.02, -0.05;
  problem.set_x0(x0);
  const solver::SolveReport warm_report = warm.solve();
  ASSERT_TRUE(warm_report.converged);

  ocp::Problem cold_problem = pendulum.make(x0);
  solver::SqpSolver cold(cold_problem, options);
  const solver::SolveReport cold_report = cold.solve();
  ASSERT_TRUE(cold_report.converged);
  EXPECT_LT(warm_report.iterations, cold_report.iterations);
  for (std::size_t k = 0; k < warm.us().size(); ++k) {
    EXPECT_NEAR(warm.us()[k][0], cold.us()[k][0], 1e-3);
  }
}

TEST(Sqp, ShiftMovesTheSolutionOneNodeEarlier) {
  const Pendulum pendulum;
  ocp::Problem problem = pendulum.make(VectorXd::Zero(2));
  solver::SqpSolver sqp(problem);
  sqp.solve();
  const std::vector<VectorXd> xs = sqp.xs();
  const std::vector<VectorXd> us = sqp.us();
  sqp.shift();
  for (int k = 0; k < Pendulum::N; ++k) {
    EXPECT_EQ(sqp.xs()[static_cast<std::size_t>(k)], xs[static_cast<std::size_t>(k) + 1]);
  }
  EXPECT_EQ(sqp.xs().back(), xs.back());
  for (int k = 0; k + 1 < Pendulum::N; ++k) {
    EXPECT_EQ(sqp.us()[static_cast<std::size_t>(k)], us[static_cast<std::size_t>(k) + 1]);
  }
  EXPECT_EQ(sqp.us().back(), us.back());
}

TEST(Sqp, ReportSplitsTheTimeAndStopsAtTheIterationLimit) {
  const Pendulum pendulum;
  ocp::Problem problem = pendulum.make(VectorXd::Zero(2));
  solver::SqpOptions options;
  options.max_iterations = 2;
  options.kkt_tolerance = 1e-12;
  solver::SqpSolver sqp(problem, options);
  const solver::SolveReport& report = sqp.solve();
  EXPECT_FALSE(report.converged);
  EXPECT_EQ(report.iterations, 2);
  EXPECT_EQ(report.step_lengths.size(), 2u);
  EXPECT_GT(report.time_derivatives, 0.0);
  EXPECT_GT(report.time_backward_pass, 0.0);
  EXPECT_GT(report.time_line_search, 0.0);
  EXPECT_GE(report.time_total,
            report.time_derivatives + report.time_backward_pass + report.time_line_search);
  EXPECT_GT(report.kkt, 0.0);
}

}  // namespace
}  // namespace ffmpc
