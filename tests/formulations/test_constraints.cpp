// [controller.constraints] on the formulations and the constrained solver on the study's contact
// phase: torque limits and the normal-force bound active, against the dense QP of the same
// linearisation; a friction cone on a 3D force; the config errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ffmpc/mpc/constraints.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/solver/csqp.hpp"
#include "ffmpc_test/contact_ocp.hpp"
#include "ffmpc_test/dense_qp.hpp"
#include "fixture.hpp"

namespace ffmpc::test {
namespace {

using Eigen::VectorXd;

std::string soft_contact(const std::string& axes) {
  const std::string k = axes == "z" ? "[1000.0]" : "[1000.0, 1000.0, 1000.0]";
  const std::string b = axes == "z" ? "[100.0]" : "[100.0, 100.0, 100.0]";
  return "[controller.contact]\naxes = \"" + axes + "\"\nstiffness = " + k + "\ndamping = " + b +
         "\n";
}

struct Made {
  std::unique_ptr<mpc::Formulation> formulation;
  Result<ocp::NodeConstraints> constraints;
};

// A formulation and its constraints from one [controller] text.
Made make_with_constraints(const std::string& name, const std::string& toml) {
  auto config = Config::parse(toml, "test.toml");
  EXPECT_TRUE(config.has_value());
  auto controller = config->root().table("controller");
  Robot& r = robot();
  mpc::FormulationContext context{r.model, r.contact, 0.003, 500.0, std::cref(r.registry)};
  auto f = r.registry.create<mpc::Formulation>(name, context, *controller);
  EXPECT_TRUE(f.has_value()) << (f ? "" : f.error().to_string());
  auto constraints = mpc::read_constraints(*controller, **f);
  Made out{std::move(*f), std::move(constraints)};
  if (out.constraints) {
    auto unknown = config->check_unknown_keys();
    EXPECT_TRUE(unknown.has_value()) << (unknown ? "" : unknown.error().to_string());
  }
  return out;
}

void set_everywhere(ocp::Problem& problem, const ocp::NodeConstraints& c) {
  for (int k = 0; k <= problem.horizon(); ++k) {
    ocp::Action& a = k < problem.horizon() ? problem.running(k) : problem.terminal();
    ASSERT_TRUE(a.set_constraints(c).has_value());
  }
}

solver::CsqpOptions tight_qp() {
  solver::CsqpOptions qp;
  qp.qp_tolerance_abs = 1e-11;
  qp.qp_tolerance_rel = 1e-11;
  qp.qp_max_iterations = 20000;
  return qp;
}

TEST(Constraints, TorqueLimitsDefaultToTheUrdfEffortLimits) {
  Made m = make_with_constraints("force_feedback",
                                 soft_contact("z") + "[controller.constraints]\ntorque = true\n");
  ASSERT_TRUE(m.constraints.has_value()) << m.constraints.error().to_string();
  ASSERT_EQ(m.constraints->bounds.size(), 1u);
  const ocp::SignalBound& b = m.constraints->bounds[0];
  EXPECT_EQ(b.signal, ocp::Signal::tau);
  VectorXd expected(6);
  expected << 320, 320, 176, 176, 110, 40;
  EXPECT_EQ(b.upper, expected);
  EXPECT_EQ(b.lower, -expected);
}

TEST(Constraints, TorqueFeedbackBoundsTheTorqueStateAndItsControl) {
  Made m = make_with_constraints(
      "torque_feedback",
      "[controller.contact]\naxes = \"z\"\n[controller.actuation]\ncutoff_hz = 50.0\n"
      "[controller.constraints]\ntorque = true\n");
  ASSERT_TRUE(m.constraints.has_value()) << m.constraints.error().to_string();
  ASSERT_EQ(m.constraints->bounds.size(), 2u);
  EXPECT_EQ(m.constraints->bounds[0].signal, ocp::Signal::tau);
  EXPECT_EQ(m.constraints->bounds[1].signal, ocp::Signal::w);
}

TEST(Constraints, NormalForceBoundIsOnTheZComponent) {
  Made m = make_with_constraints(
      "force_feedback", soft_contact("xyz") + "[controller.constraints]\nnormal_force = true\n");
  ASSERT_TRUE(m.constraints.has_value()) << m.constraints.error().to_string();
  ASSERT_EQ(m.constraints->bounds.size(), 1u);
  const ocp::SignalBound& b = m.constraints->bounds[0];
  EXPECT_EQ(b.signal, ocp::Signal::lambda);
  EXPECT_EQ(b.lower[2], 0.0);
  EXPECT_TRUE(std::isinf(b.lower[0]) && std::isinf(b.upper[2]));
}

TEST(Constraints, BadConfigsAreRefusedAtTheirKey) {
  const auto error_of = [](const std::string& name, const std::string& toml) {
    Made m = make_with_constraints(name, toml);
    return m.constraints ? std::string() : m.constraints.error().to_string();
  };
  EXPECT_NE(error_of("classical",
                     "[controller.contact]\naxes = \"z\"\n"
                     "[controller.constraints]\nnormal_force = true\n")
                .find("normal_force"),
            std::string::npos);
  EXPECT_NE(error_of("force_feedback",
                     soft_contact("z") + "[controller.constraints]\nfriction_cone = 0.5\n")
                .find("friction"),
            std::string::npos);
  EXPECT_NE(error_of("force_feedback",
                     soft_contact("z") + "[controller.constraints]\ntorque_limit = [1.0, 2.0]\n")
                .find("torque_limit"),
            std::string::npos);
}

// The contact phase (hold 50 N) with a torque limit below the hold torque of the most loaded
// joint and lambda_z >= 55 N: one CSQP iteration from the static-torque guess is the dense QP's
// solution of the same linearisation, and the solve converges with both bounds active.
TEST(Constraints, ForceFeedbackContactQpMatchesTheDenseQp) {
  // The torques with the force bound alone, to put a torque limit below them.
  const std::string force_bound = "normal_force = true\nnormal_force_min = 55.0\n";
  Made pressing = make_with_constraints(
      "force_feedback", soft_contact("z") + "[controller.constraints]\n" + force_bound);
  ASSERT_TRUE(pressing.constraints.has_value()) << pressing.constraints.error().to_string();
  auto ocp = make_contact_ocp(*pressing.formulation, robot().model, study_q0(), 5, 50.0);
  set_everywhere(*ocp.problem, *pressing.constraints);
  solver::SqpOptions options;
  options.max_iterations = 100;
  options.kkt_tolerance = 1e-6;
  solver::CsqpSolver sqp(*ocp.problem, options);
  sqp.set_initial_guess(ocp.xs, ocp.us);
  ASSERT_TRUE(sqp.solve().converged);
  Eigen::Index joint = 0;
  sqp.us()[1].cwiseAbs().maxCoeff(&joint);
  std::string limits = "torque_limit = [";
  for (Eigen::Index j = 0; j < 6; ++j) {
    const double hold = std::abs(sqp.us()[1][j]);
    limits += std::to_string(j == joint ? 0.9 * hold : 300.0) + (j < 5 ? ", " : "]\n");
  }
  Made m = make_with_constraints(
      "force_feedback", soft_contact("z") + "[controller.constraints]\ntorque = true\n" + limits +
                            "normal_force = true\nnormal_force_min = 55.0\n");
  ASSERT_TRUE(m.constraints.has_value()) << m.constraints.error().to_string();
  auto bounded = make_contact_ocp(*m.formulation, robot().model, study_q0(), 5, 50.0);
  set_everywhere(*bounded.problem, *m.constraints);

  // One iteration from the force-bounded solution (projected onto the torque limit): the QP
  // step, accepted whole.
  std::vector<VectorXd> xs = sqp.xs(), us = sqp.us();
  {
    solver::SqpOptions one = options;
    one.max_iterations = 0;
    solver::CsqpSolver projector(*bounded.problem, one, tight_qp());
    projector.set_initial_guess(xs, us);
    projector.solve();
    xs = projector.xs();
    us = projector.us();
  }
  const DenseQp qp = make_dense_qp(*bounded.problem, xs, us);
  const DenseQpSolution dense = solve_dense_qp(qp);
  ASSERT_TRUE(dense.converged);
  ASSERT_GT(dense.active, 0);
  // Without regularisation: mu = 1e-9 on Q_uu is not negligible against the 3e-7 of the torque
  // regularisation here.
  solver::SqpOptions one = options;
  one.max_iterations = 1;
  one.reg_init = one.reg_min = 0.0;
  solver::CsqpSolver csqp(*bounded.problem, one, tight_qp());
  csqp.set_initial_guess(xs, us);
  const solver::SolveReport first = csqp.solve();
  ASSERT_EQ(first.step_lengths.size(), 1u);
  ASSERT_EQ(first.step_lengths[0], 1.0);
  const ocp::Problem& p = *bounded.problem;
  for (int k = 0; k <= p.horizon(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const VectorXd x = xs[i] + dense.z.segment(dense_x_offset(p, k), p.ndx());
    EXPECT_LT((csqp.xs()[i] - x).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, x.norm()))
        << "x node " << k;
    if (k == p.horizon()) continue;
    const VectorXd u = us[i] + dense.z.segment(dense_u_offset(p, k), p.nu());
    EXPECT_LT((csqp.us()[i] - u).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, u.norm()))
        << "u node " << k;
  }

  // The whole solve: converged at the tolerance, both bounds active, none violated.
  solver::CsqpSolver full(*bounded.problem, options);
  full.set_initial_guess(bounded.xs, bounded.us);
  const solver::SolveReport& report = full.solve();
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt << " after " << report.iterations;
  EXPECT_LE(full.constraint_violation(full.xs(), full.us()), 1e-9);
  const int nl = p.ndx() - 1;
  const double limit = m.constraints->bounds[0].upper[joint];
  bool torque_active = false, force_active = false;
  for (int k = 0; k <= p.horizon(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k > 0) force_active |= full.xs()[i][nl] < 55.0 + 1e-6;
    if (k < p.horizon()) torque_active |= std::abs(full.us()[i][joint]) > limit - 1e-6;
  }
  EXPECT_TRUE(torque_active);
  EXPECT_TRUE(force_active);
}

// 3D soft contact with a lateral translation target: the unconstrained solution pulls sideways
// harder than mu = 0.02 allows; the constrained one stays in the cone and converges.
TEST(Constraints, FrictionConeHoldsOnA3dForce) {
  const std::string toml = soft_contact("xyz") + "[controller.constraints]\nfriction_cone = 0.02\n";
  Made m = make_with_constraints("force_feedback", toml);
  ASSERT_TRUE(m.constraints.has_value()) << m.constraints.error().to_string();
  auto ocp = make_contact_ocp(*m.formulation, robot().model, study_q0(), 5, 50.0);
  auto lateral = [&](ocp::Problem& problem) {
    for (int k = 0; k <= problem.horizon(); ++k) {
      ocp::Action& a = k < problem.horizon() ? problem.running(k) : problem.terminal();
      ocp::Cost* c = a.find_cost("translation");
      ASSERT_NE(c, nullptr);
      VectorXd p = c->reference();
      p[0] += 0.05;
      c->set_reference(p);
    }
  };
  lateral(*ocp.problem);
  solver::SqpOptions options;
  options.max_iterations = 100;
  options.kkt_tolerance = 1e-6;
  solver::SqpSolver sqp(*ocp.problem, options);
  sqp.set_initial_guess(ocp.xs, ocp.us);
  ASSERT_TRUE(sqp.solve().converged);
  const int lo = ocp.problem->ndx() - 3;
  double worst_free = 0.0;
  for (std::size_t k = 1; k < sqp.xs().size(); ++k) {
    const VectorXd& x = sqp.xs()[k];
    worst_free = std::max(worst_free, std::hypot(x[lo], x[lo + 1]) - 0.02 * x[lo + 2]);
  }
  ASSERT_GT(worst_free, 1e-3) << "the cone must bind for the test to mean anything";

  set_everywhere(*ocp.problem, *m.constraints);
  // The study's tolerance: along the cone's surface the force is weakly determined (its costs
  // are small), and the SQP's regularisation slows the last digits there.
  options.kkt_tolerance = 1e-4;
  solver::CsqpOptions qp;
  qp.qp_max_iterations = 1000;
  qp.qp_tolerance_abs = qp.qp_tolerance_rel = 1e-8;
  solver::CsqpSolver csqp(*ocp.problem, options, qp);
  csqp.set_initial_guess(ocp.xs, ocp.us);
  const solver::SolveReport& report = csqp.solve();
  EXPECT_TRUE(report.converged) << "kkt " << report.kkt << " after " << report.iterations;
  for (std::size_t k = 1; k < csqp.xs().size(); ++k) {
    const VectorXd& x = csqp.xs()[k];
    EXPECT_LE(std::hypot(x[lo], x[lo + 1]) - 0.02 * x[lo + 2], 1e-9) << "node " << k;
  }
}

}  // namespace
}  // namespace ffmpc::test
