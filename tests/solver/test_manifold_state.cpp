// The solvers on a state space whose tangent size differs from its coordinate size: an angle
// stored as (cos θ, sin θ) (nx = 2, ndx = 1), driven by its rate u. The solvers reach it only
// through State::integrate and State::difference; the optimum is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/numdiff.hpp"
#include "ffmpc/ocp/problem.hpp"
#include "ffmpc/solver/csqp.hpp"
#include "ffmpc/solver/sqp.hpp"

namespace ffmpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// S¹ as the unit vector (cos θ, sin θ); the tangent is the angle increment.
class CircleState final : public ocp::State {
 public:
  CircleState() : State(ocp::StateLayout{2, 0, 0, 0}, 1) {}

  void integrate(const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& dx,
                 Eigen::Ref<VectorXd> out) const override {
    const double c = std::cos(dx[0]), s = std::sin(dx[0]);
    const double x0 = x[0], x1 = x[1];
    out[0] = c * x0 - s * x1;
    out[1] = s * x0 + c * x1;
  }
  void difference(const Eigen::Ref<const VectorXd>& x0, const Eigen::Ref<const VectorXd>& x1,
                  Eigen::Ref<VectorXd> out) const override {
    out[0] = std::atan2(x0[0] * x1[1] - x0[1] * x1[0], x0[0] * x1[0] + x0[1] * x1[1]);
  }
  // S¹ is abelian: the Jacobians in tangent coordinates are constant.
  void integrate_jacobian(const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&,
                          Eigen::Ref<MatrixXd> J, ocp::Argument) const override {
    J(0, 0) = 1.0;
  }
  void difference_jacobian(const Eigen::Ref<const VectorXd>&, const Eigen::Ref<const VectorXd>&,
                           Eigen::Ref<MatrixXd> J, ocp::Argument wrt) const override {
    J(0, 0) = wrt == ocp::Argument::first ? -1.0 : 1.0;
  }
};

VectorXd on_circle(double theta) {
  return VectorXd{{std::cos(theta), std::sin(theta)}};
}

double angle(const VectorXd& x) {
  return std::atan2(x[1], x[0]);
}

// θ+ = θ + dt u; signals q = θ (selection of dx), tau = u.
class RotationDynamics final : public ocp::Dynamics {
 public:
  explicit RotationDynamics(double dt)
      : Dynamics(std::make_shared<CircleState>(), 1, dt, layout()) {}

  void calc(ocp::DynamicsData& d, const ocp::ContactMode&, const Eigen::Ref<const VectorXd>& x,
            const Eigen::Ref<const VectorXd>& u) const override {
    const Eigen::Matrix<double, 1, 1> step(dt() * u[0]);
    state().integrate(x, step, d.xnext);
    d.signals.value(ocp::Signal::q)[0] = std::atan2(x[1], x[0]);
    d.signals.value(ocp::Signal::tau) = u;
  }
  void calc_diff(ocp::DynamicsData& d, const ocp::ContactMode&, const Eigen::Ref<const VectorXd>&,
                 const Eigen::Ref<const VectorXd>&) const override {
    d.Fx(0, 0) = 1.0;
    d.Fu(0, 0) = dt();
  }

 private:
  static ocp::SignalLayout layout() {
    ocp::SignalLayout l;
    l.ndx = 1;
    l.nu = 1;
    l[ocp::Signal::q] = ocp::SignalShape::selection(1, 0);
    l[ocp::Signal::tau] = ocp::SignalShape::selection(1, 1);
    return l;
  }
};

constexpr int kN = 20;
constexpr double kDt = 0.05, kTheta0 = -1.0, kTarget = 2.0, kWu = 1.0, kWq = 10.0;

// min sum_k dt wu/2 u_k² + wq/2 (θ_N - θ_ref)²  s.t. θ_{k+1} = θ_k + dt u_k: every u_k has the
// same stationarity condition dt wu u_k + wq dt (θ_N - θ_ref) = 0, so u_k = u* with
// u* = wq (θ_ref - θ_0) / (wu + wq N dt); under u <= u_max < u*, u_k = u_max (the gradient pushes
// every u_k against the bound).
double optimal_rate() {
  return kWq * (kTarget - kTheta0) / (kWu + kWq * kN * kDt);
}

ocp::Problem make_problem(const ocp::NodeConstraints& running_constraints) {
  auto dynamics = std::make_shared<RotationDynamics>(kDt);
  ocp::Action running(dynamics, false);
  auto u = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::tau, 1);
  u->set_weight(kWu);
  EXPECT_TRUE(running.add_cost("u", std::move(u)).has_value());
  EXPECT_TRUE(running.set_constraints(running_constraints).has_value());
  auto terminal = std::make_unique<ocp::Action>(dynamics, true);
  auto q = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::q, 1);
  q->set_weight(kWq);
  q->set_reference(VectorXd::Constant(1, kTarget));
  EXPECT_TRUE(terminal->add_cost("q", std::move(q)).has_value());
  auto problem = ocp::Problem::make(on_circle(kTheta0), running, kN, std::move(terminal));
  EXPECT_TRUE(problem.has_value());
  return std::move(*problem);
}

solver::SqpOptions exact_options() {
  solver::SqpOptions o;
  o.reg_init = o.reg_min = 0.0;
  o.kkt_tolerance = 1e-10;
  o.max_iterations = 20;
  return o;
}

void expect_optimum(const solver::Plan& plan, double rate, double tolerance) {
  for (int k = 0; k < kN; ++k) {
    EXPECT_NEAR(plan.us[static_cast<std::size_t>(k)][0], rate, tolerance) << "node " << k;
  }
  for (int k = 0; k <= kN; ++k) {
    const VectorXd& x = plan.xs[static_cast<std::size_t>(k)];
    EXPECT_NEAR(angle(x), kTheta0 + k * kDt * rate, tolerance) << "node " << k;
    EXPECT_NEAR(x.norm(), 1.0, 1e-12) << "node " << k << " left the circle";
  }
}

TEST(ManifoldState, SqpReachesTheClosedFormOptimumOnTheCircle) {
  ocp::Problem problem = make_problem({});
  ASSERT_EQ(problem.nx(), 2);
  ASSERT_EQ(problem.ndx(), 1);
  solver::SqpSolver sqp(problem, exact_options());
  const solver::SolveReport& report = sqp.solve(0.0);
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt;
  expect_optimum(sqp.plan(), optimal_rate(), 1e-9);
  // θ_N passes through the plan's xs and the terminal cost: its value at the optimum.
  const double miss = kTheta0 + kN * kDt * optimal_rate() - kTarget;
  const double cost =
      kN * kDt * 0.5 * kWu * optimal_rate() * optimal_rate() + 0.5 * kWq * miss * miss;
  EXPECT_NEAR(report.cost, cost, 1e-9);
}

TEST(ManifoldState, CsqpReachesTheClampedOptimumOnTheCircle) {
  const double u_max = 2.0;
  ASSERT_LT(u_max, optimal_rate());
  ocp::NodeConstraints bounded;
  bounded.bounds.push_back({ocp::Signal::tau,
                            VectorXd::Constant(1, -std::numeric_limits<double>::infinity()),
                            VectorXd::Constant(1, u_max)});
  ocp::Problem problem = make_problem(bounded);
  solver::CsqpOptions qp;
  qp.qp_tolerance_abs = qp.qp_tolerance_rel = 1e-12;
  qp.qp_max_iterations = 1000;
  solver::CsqpSolver csqp(problem, exact_options(), qp);
  const solver::SolveReport& report = csqp.solve(0.0);
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt;
  expect_optimum(csqp.plan(), u_max, 1e-8);
}

// The Jacobians of integrate and difference against central differences in tangent
// coordinates: d(a ⊕ δ ...)/dδ read through ⊖ at the unperturbed value.
void expect_jacobians_match(const ocp::State& state, const VectorXd& x, const VectorXd& dx,
                            const VectorXd& y) {
  const int ndx = state.ndx();
  VectorXd a(state.nx()), b(state.nx()), ref(state.nx());
  VectorXd d_plus(ndx), d_minus(ndx), ref_d(ndx), e(ndx);
  MatrixXd J(ndx, ndx), numeric(ndx, ndx);
  const auto central = [&](auto&& value_at) {
    for (int j = 0; j < ndx; ++j) {
      const double h = ocp::central_difference_step(1.0);
      e.setZero();
      e[j] = h;
      value_at(e, d_plus);
      e[j] = -h;
      value_at(e, d_minus);
      numeric.col(j) = (d_plus - d_minus) / (2.0 * h);
    }
  };
  state.integrate(x, dx, ref);
  // x ⊕ dx against x: (x ⊕ e) ⊕ dx ⊖ (x ⊕ dx).
  central([&](const VectorXd& p, VectorXd& out) {
    state.integrate(x, p, a);
    state.integrate(a, dx, b);
    state.difference(ref, b, out);
  });
  state.integrate_jacobian(x, dx, J, ocp::Argument::first);
  EXPECT_LT((J - numeric).lpNorm<Eigen::Infinity>(), 1e-8) << "integrate, first";
  // x ⊕ dx against dx: x ⊕ (dx + e) ⊖ (x ⊕ dx).
  central([&](const VectorXd& p, VectorXd& out) {
    state.integrate(x, dx + p, b);
    state.difference(ref, b, out);
  });
  state.integrate_jacobian(x, dx, J, ocp::Argument::second);
  EXPECT_LT((J - numeric).lpNorm<Eigen::Infinity>(), 1e-8) << "integrate, second";
  // y ⊖ x against x: y ⊖ (x ⊕ e) - (y ⊖ x).
  state.difference(x, y, ref_d);
  central([&](const VectorXd& p, VectorXd& out) {
    state.integrate(x, p, a);
    state.difference(a, y, out);
    out -= ref_d;
  });
  state.difference_jacobian(x, y, J, ocp::Argument::first);
  EXPECT_LT((J - numeric).lpNorm<Eigen::Infinity>(), 1e-8) << "difference, first";
  // y ⊖ x against y: (y ⊕ e) ⊖ x - (y ⊖ x).
  central([&](const VectorXd& p, VectorXd& out) {
    state.integrate(y, p, a);
    state.difference(x, a, out);
    out -= ref_d;
  });
  state.difference_jacobian(x, y, J, ocp::Argument::second);
  EXPECT_LT((J - numeric).lpNorm<Eigen::Infinity>(), 1e-8) << "difference, second";
  // The two operations are inverse: x ⊕ (y ⊖ x) = y.
  state.integrate(x, ref_d, a);
  EXPECT_LT((a - y).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(ManifoldState, CircleJacobiansMatchFiniteDifferences) {
  const CircleState circle;
  expect_jacobians_match(circle, on_circle(2.9), VectorXd::Constant(1, 0.7), on_circle(-2.8));
}

TEST(ManifoldState, EuclideanJacobiansMatchFiniteDifferences) {
  const ocp::State euclidean(ocp::StateLayout{2, 2, 0, 1});
  ASSERT_EQ(euclidean.ndx(), euclidean.nx());
  expect_jacobians_match(euclidean, VectorXd{{0.3, -1.2, 2.0, 0.1, 5.0}},
                         VectorXd{{0.5, 0.2, -0.1, 1.0, -3.0}},
                         VectorXd{{-0.7, 0.4, 1.5, 2.0, 4.0}});
}

}  // namespace
}  // namespace ffmpc
