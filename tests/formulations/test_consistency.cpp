// Consistency of the formulations with each other and with an independent KKT solve, and a
// short OCP of the study's contact phase per formulation.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ffmpc/solver/sqp.hpp"
#include "ffmpc_test/contact_ocp.hpp"
#include "fixture.hpp"

namespace ffmpc::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp::Signal;

std::unique_ptr<mpc::Formulation> make(const std::string& name, const std::string& toml) {
  auto f = make_formulation(name, toml);
  EXPECT_TRUE(f.has_value()) << (f ? "" : f.error().to_string());
  return f ? std::move(*f) : nullptr;
}

VectorXd posture(double dv) {
  VectorXd x = VectorXd::Zero(12);
  x.head(6) = study_q0();
  x.tail(6) << 0.3, -0.2, 0.1, 0.4, -0.5, 0.2;
  x.tail(6) *= dv;
  return x;
}

class ForAxes : public ::testing::TestWithParam<std::string> {};

// force_feedback with K = B = 0 and λ = 0 is the free dynamics (the classical one out of contact).
TEST_P(ForAxes, ForceFeedbackWithoutStiffnessIsFreeDynamics) {
  const std::string axes = GetParam();
  auto ff = make("force_feedback", "[controller.contact]\naxes = \"" + axes +
                                       "\"\nstiffness = [0.0]\ndamping = [0.0]\n");
  auto cl = make("classical", "[controller.contact]\naxes = \"" + axes + "\"\n");
  ASSERT_TRUE(ff && cl);
  const int nc = axes == "z" ? 1 : 3;
  VectorXd xc = posture(1.0), x(12 + nc);
  x << xc, VectorXd::Zero(nc);
  VectorXd u(6);
  u << 1.0, -40.0, 2.0, 15.0, -1.0, 0.5;
  ocp::ContactMode on{true, Eigen::Vector3d(0.7, 0.0, 0.1)}, off{};
  auto dff = ff->dynamics()->make_data();
  auto dcl = cl->dynamics()->make_data();
  ff->dynamics()->calc(*dff, on, x, u);
  ff->dynamics()->calc_diff(*dff, on, x, u);
  cl->dynamics()->calc(*dcl, off, xc, u);
  cl->dynamics()->calc_diff(*dcl, off, xc, u);
  EXPECT_LT((dff->xnext.head(12) - dcl->xnext).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(dff->xnext.tail(nc).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((dff->Fx.topLeftCorner(12, 12) - dcl->Fx).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((dff->Fu.topRows(12) - dcl->Fu).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(dff->signals.value(Signal::lambda_rate).cwiseAbs().maxCoeff(), 0.0);
}

// torque_feedback with α = 0 (f_c = ∞: τ' = w) is the classical MPC with the torque delayed by
// one node: starting from τ₀ = u₀ and applying w_k = u_{k+1}, the (q, v) trajectories coincide.
TEST_P(ForAxes, TorqueFeedbackWithoutFilterIsDelayedClassical) {
  const std::string axes = GetParam();
  const std::string contact = "[controller.contact]\naxes = \"" + axes + "\"\n";
  auto tf = make("torque_feedback", contact + "[controller.actuation]\ncutoff_hz = inf\n");
  auto cl = make("classical", contact);
  ASSERT_TRUE(tf && cl);
  auto data = cl->make_data();
  VectorXd xc = posture(0.5);
  ocp::ContactMode on{true, cl->contact_position(*data, xc) - Eigen::Vector3d(0, 0, 0.001)};
  std::vector<VectorXd> us(6, VectorXd(6));
  for (std::size_t k = 0; k < us.size(); ++k) {
    cl->initial_control(*data, xc, on, Eigen::Vector3d(0, 0, 40.0 + 2.0 * k), us[k]);
  }
  VectorXd xt(18);
  xt << xc, us[0];
  auto dcl = cl->dynamics()->make_data();
  auto dtf = tf->dynamics()->make_data();
  for (std::size_t k = 0; k + 1 < us.size(); ++k) {
    cl->dynamics()->calc(*dcl, on, xc, us[k]);
    tf->dynamics()->calc(*dtf, on, xt, us[k + 1]);
    EXPECT_LT((dcl->signals.value(Signal::lambda) - dtf->signals.value(Signal::lambda))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
    xc = dcl->xnext;
    xt = dtf->xnext;
    EXPECT_LT((xt.head(12) - xc).cwiseAbs().maxCoeff(), 1e-12) << "node " << k + 1;
    EXPECT_LT((xt.tail(6) - us[k + 1]).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Classical λʳ is the multiplier of an independent dense KKT solve of eq. 4, with M from CRBA,
// h from RNEA, the contact Jacobian, and the drift γ = d²p(q + t v)/dt² at t = 0 by finite
// differences of the forward kinematics.
TEST_P(ForAxes, ClassicalForceIsTheKktMultiplier) {
  const std::string axes = GetParam();
  auto cl = make("classical",
                 "[controller.contact]\naxes = \"" + axes + "\"\nbaumgarte = [20.0, 10.0]\n");
  ASSERT_TRUE(cl);
  const auto& model = cl->model();
  const auto& contact = cl->contact();
  const int m = contact.naxes;
  multibody::Data d(model);
  const VectorXd x = posture(1.0);
  const VectorXd q = x.head(6), v = x.tail(6);
  VectorXd tau(6);
  tau << 0.5, -60.0, -1.0, 20.0, -1.0, 0.2;
  auto position = [&](const VectorXd& qq) {
    multibody::forward_kinematics(model, d, qq);
    return multibody::update_frame_placement(model, d, contact.frame).translation;
  };
  const double h = 1e-4;
  const Eigen::Vector3d gamma =
      (position(q + h * v) - 2.0 * position(q) + position(q - h * v)) / (h * h);
  const Eigen::Vector3d p = position(q);
  MatrixXd J6 = MatrixXd::Zero(6, 6);
  multibody::compute_joint_jacobians(model, d, q);
  multibody::frame_jacobian(model, d, contact.frame, multibody::ReferenceFrame::local_world_aligned,
                            J6);
  const Eigen::Vector3d pdot = J6.topRows(3) * v;
  const MatrixXd M = multibody::crba(model, d, q);
  const VectorXd hq = multibody::nonlinear_effects(model, d, q, v);
  const Eigen::Vector3d anchor = p + Eigen::Vector3d(0.001, 0.002, 0.003);
  MatrixXd K = MatrixXd::Zero(6 + m, 6 + m);
  VectorXd rhs(6 + m);
  K.topLeftCorner(6, 6) = M;
  rhs.head(6) = tau - hq;
  for (int i = 0; i < m; ++i) {
    const int a = contact.axes[static_cast<std::size_t>(i)];
    K.block(6 + i, 0, 1, 6) = J6.row(a);
    K.block(0, 6 + i, 6, 1) = J6.row(a).transpose();
    rhs[6 + i] = -20.0 * (p[a] - anchor[a]) - 10.0 * pdot[a] - gamma[a];
  }
  const VectorXd sol = K.fullPivLu().solve(rhs);  // (q̈, -λ)
  auto dd = cl->dynamics()->make_data();
  cl->dynamics()->calc(*dd, ocp::ContactMode{true, anchor}, x, tau);
  const VectorXd lambda = -sol.tail(m);
  EXPECT_LT((dd->signals.value(Signal::lambda) - lambda).cwiseAbs().maxCoeff() /
                std::max(1.0, lambda.cwiseAbs().maxCoeff()),
            1e-6)
      << dd->signals.value(Signal::lambda).transpose() << " vs " << lambda.transpose();
  const VectorXd vnext = v + 0.003 * sol.head(6);
  EXPECT_LT((dd->xnext.tail(6) - vnext).cwiseAbs().maxCoeff(), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Axes, ForAxes, ::testing::Values("z", "xyz"));

class ContactPhase : public ::testing::TestWithParam<std::string> {};

// Hold 50 N on the table at the study's q0: N = 5, Δt = 3 ms, from the static-torque guess.
TEST_P(ContactPhase, OcpConverges) {
  const std::string name = GetParam();
  std::string toml = "[controller.contact]\naxes = \"z\"\n";
  if (name == "force_feedback") toml += "stiffness = [1000.0]\ndamping = [100.0]\n";
  if (name == "torque_feedback") toml += "[controller.actuation]\ncutoff_hz = 50.0\n";
  auto f = make(name, toml);
  ASSERT_TRUE(f);
  auto ocp = make_contact_ocp(*f, robot().model, study_q0(), 5, 50.0);
  solver::SqpOptions options;
  options.max_iterations = 100;
  options.kkt_tolerance = 1e-4;
  solver::SqpSolver sqp(*ocp.problem, options);
  sqp.set_initial_guess(ocp.xs, ocp.us);
  const auto& report = sqp.solve();
  EXPECT_TRUE(report.converged) << name << ": kkt " << report.kkt << " after " << report.iterations;
  EXPECT_FALSE(report.failed);
  // The force of the solution is near the reference.
  auto d = f->dynamics()->make_data();
  const ocp::ContactMode mode = ocp.problem->running(0).contact();
  f->dynamics()->calc(*d, mode, sqp.xs()[1], sqp.us()[1]);
  EXPECT_NEAR(d->signals.value(Signal::lambda)[0], 50.0, 5.0) << name;
}

INSTANTIATE_TEST_SUITE_P(Formulations, ContactPhase,
                         ::testing::Values("classical", "torque_feedback", "force_feedback"));

}  // namespace
}  // namespace ffmpc::test
