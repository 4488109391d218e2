// Every standard cost term's residual Jacobian against central finite differences, through the
// signals of formulations of each shape (selection and dense lambda, w, lambda_rate).
#include <gtest/gtest.h>

#include <cmath>

#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/kinematics_derivatives.hpp"
#include "ffmpc/multibody/static_torque.hpp"
#include "ffmpc/ocp/costs/frame_costs.hpp"
#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/costs/static_torque_regularisation.hpp"
#include "ffmpc/testing/derivatives.hpp"
#include "ffmpc_test/free_dynamics.hpp"

namespace ffmpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp::Signal;

// Signals of a formulation-like dynamics with a contact force: x = (q, v[, lambda]), u = tau.
// lambda is either part of the state (force_feedback shape) or a smooth function of (x, u)
// (classical shape, lambda = tanh(B z)); lambda_rate = sin(C z) is dense; w = u. The next state
// is irrelevant here. Kinematics as a formulation computes them.
class ContactSignalsDynamics final : public ocp::Dynamics {
 public:
  ContactSignalsDynamics(std::shared_ptr<const multibody::Model> model, multibody::FrameId frame,
                         std::vector<int> axes, bool lambda_in_state)
      : Dynamics(state_of(*model, axes, lambda_in_state), model->nv, 0.01,
                 layout_of(*model, frame, axes, lambda_in_state)),
        model_(std::move(model)) {
    const int nz = signal_layout().nz();
    const int nc = static_cast<int>(axes.size());
    B = 0.3 * MatrixXd::Random(nc, nz);
    C = 0.3 * MatrixXd::Random(nc, nz);
    lambda_in_state_ = lambda_in_state;
  }

  struct Data final : ocp::DynamicsData {
    Data(const ContactSignalsDynamics& d, const multibody::Model& model)
        : DynamicsData(d), data(model), z(VectorXd::Zero(d.signal_layout().nz())) {
      signals.model = &model;
      signals.kinematics = &data;
    }
    multibody::Data data;
    VectorXd z;
  };

  std::unique_ptr<ocp::DynamicsData> make_data() const override {
    return std::make_unique<Data>(*this, *model_);
  }
  void calc(ocp::DynamicsData& d, const ocp::ContactMode&, const Eigen::Ref<const VectorXd>& x,
            const Eigen::Ref<const VectorXd>& u) const override {
    auto& cd = static_cast<Data&>(d);
    const int n = nu();
    cd.z << x, u;
    multibody::forward_kinematics(*model_, cd.data, x.head(n), x.segment(n, n));
    d.xnext = x;
    d.signals.value(Signal::q) = x.head(n);
    d.signals.value(Signal::v) = x.segment(n, n);
    d.signals.value(Signal::tau) = u;
    d.signals.value(Signal::w) = u;
    if (lambda_in_state_) {
      d.signals.value(Signal::lambda) = x.tail(B.rows());
    } else {
      d.signals.value(Signal::lambda) = (B * cd.z).array().tanh().matrix();
    }
    d.signals.value(Signal::lambda_rate) = (C * cd.z).array().sin().matrix();
  }
  void calc_diff(ocp::DynamicsData& d, const ocp::ContactMode&, const Eigen::Ref<const VectorXd>& x,
                 const Eigen::Ref<const VectorXd>&) const override {
    auto& cd = static_cast<Data&>(d);
    const int n = nu();
    multibody::compute_kinematics_derivatives(*model_, cd.data, x.head(n), x.segment(n, n),
                                              VectorXd::Zero(n));
    if (!lambda_in_state_) {
      const VectorXd t = (B * cd.z).array().tanh().matrix();
      d.signals.jacobian(Signal::lambda) = (1.0 - t.array().square()).matrix().asDiagonal() * B;
    }
    d.signals.jacobian(Signal::lambda_rate) = (C * cd.z).array().cos().matrix().asDiagonal() * C;
  }

 private:
  static std::shared_ptr<const ocp::State> state_of(const multibody::Model& m,
                                                    const std::vector<int>& axes, bool in_state) {
    const int n = m.nv;
    return std::make_shared<ocp::State>(
        ocp::StateLayout{n, n, 0, in_state ? static_cast<int>(axes.size()) : 0});
  }
  static ocp::SignalLayout layout_of(const multibody::Model& m, multibody::FrameId frame,
                                     const std::vector<int>& axes, bool in_state) {
    const int n = m.nv;
    const int nc = static_cast<int>(axes.size());
    ocp::SignalLayout l;
    l.ndx = 2 * n + (in_state ? nc : 0);
    l.nu = n;
    l[Signal::q] = ocp::SignalShape::selection(n, 0);
    l[Signal::v] = ocp::SignalShape::selection(n, n);
    l[Signal::tau] = ocp::SignalShape::selection(n, l.ndx);
    l[Signal::w] = ocp::SignalShape::selection(n, l.ndx);
    l[Signal::lambda] =
        in_state ? ocp::SignalShape::selection(nc, 2 * n) : ocp::SignalShape::dense(nc, 0, l.nz());
    l[Signal::lambda_rate] = ocp::SignalShape::dense(nc, 0, l.nz());
    l.contact.frame = frame;
    l.contact.naxes = nc;
    for (int j = 0; j < nc; ++j) l.contact.axes[static_cast<std::size_t>(j)] = axes[j];
    return l;
  }

  std::shared_ptr<const multibody::Model> model_;
  MatrixXd B, C;
  bool lambda_in_state_ = false;
};

// The analytic R: its declared structure, and against central differences of the residual over
// z = (dx, du) (the public checker).
void expect_jacobian_matches_finite_differences(const ocp::Dynamics& dynamics,
                                                const ocp::Cost& cost, const VectorXd& x,
                                                const VectorXd& u, double tolerance = 1e-6) {
  ASSERT_TRUE(cost.check(dynamics.signal_layout()).has_value());
  const ocp::SignalLayout& layout = dynamics.signal_layout();
  auto dd = dynamics.make_data();
  auto cd = cost.make_data(layout);
  const ocp::ContactMode contact;
  dynamics.calc(*dd, contact, x, u);
  cost.calc(*cd, dd->signals);
  dynamics.calc_diff(*dd, contact, x, u);
  cost.calc_diff(*cd, dd->signals);
  const MatrixXd R = cd->R;
  const VectorXd r0 = cd->r;
  ASSERT_TRUE(R.allFinite());
  // A data that last held another point's R gives the same R (the terms that assign their blocks
  // in place, on disjoint selections, leave nothing stale).
  {
    auto cd2 = cost.make_data(layout);
    const VectorXd x2 = x + VectorXd::Constant(x.size(), 0.1);
    const VectorXd u2 = u + VectorXd::Constant(u.size(), 1.0);
    dynamics.calc(*dd, contact, x2, u2);
    cost.calc(*cd2, dd->signals);
    dynamics.calc_diff(*dd, contact, x2, u2);
    cost.calc_diff(*cd2, dd->signals);
    dynamics.calc(*dd, contact, x, u);
    cost.calc(*cd2, dd->signals);
    dynamics.calc_diff(*dd, contact, x, u);
    cost.calc_diff(*cd2, dd->signals);
    EXPECT_EQ((cd2->R - R).lpNorm<Eigen::Infinity>(), 0.0);
  }
  // Columns outside the declared span must be zero.
  for (int j = 0; j < layout.nz(); ++j) {
    if (j < cd->col_begin || j >= cd->col_end) {
      EXPECT_EQ(R.col(j).lpNorm<Eigen::Infinity>(), 0.0) << "column " << j;
    }
  }
  // The optional structure (cost.hpp), when declared, must be exact: the identity block is the
  // identity, the dense spans are ascending and disjoint from it, and every other column is zero.
  if (cd->columns_declared()) {
    const int ic = cd->identity_col();
    if (ic >= 0) {
      EXPECT_EQ((R.middleCols(ic, cost.nr()) - MatrixXd::Identity(cost.nr(), cost.nr())).norm(),
                0.0);
    }
    int previous_end = -1;
    for (const auto& span : cd->dense_spans()) {
      EXPECT_LT(previous_end, span.begin);
      EXPECT_LT(span.begin, span.end);
      previous_end = span.end;
    }
    for (int j = 0; j < layout.nz(); ++j) {
      const bool identity = ic >= 0 && j >= ic && j < ic + cost.nr();
      bool dense = false;
      for (const auto& span : cd->dense_spans()) dense = dense || (j >= span.begin && j < span.end);
      EXPECT_FALSE(identity && dense) << "column " << j;
      if (!identity && !dense) {
        EXPECT_EQ(R.col(j).lpNorm<Eigen::Infinity>(), 0.0) << "column " << j;
      }
    }
  }
  const std::vector<testing::NodePoint> points{{x, u, contact}};
  const testing::DerivativeReport report = testing::check_cost(cost, dynamics, points);
  EXPECT_TRUE(report.passes(tolerance)) << report.to_string(tolerance);
  EXPECT_GT(r0.norm(), 0.0);  // a nonzero residual: the test point is not trivial
}

class CostJacobians : public ::testing::Test {
 protected:
  void SetUp() override {
    std::srand(3);
    model = test::load_iiwa();
    auto frame = model->frame_id("contact");
    ASSERT_TRUE(frame.has_value());
    contact = *frame;
    n = model->nv;
    free = std::make_shared<test::FreeDynamics>(model, 0.01);
    soft3 =
        std::make_shared<ContactSignalsDynamics>(model, contact, std::vector<int>{0, 1, 2}, true);
    soft1 = std::make_shared<ContactSignalsDynamics>(model, contact, std::vector<int>{2}, true);
    rigid1 = std::make_shared<ContactSignalsDynamics>(model, contact, std::vector<int>{2}, false);
  }
  VectorXd random_x(const ocp::Dynamics& d) const {
    VectorXd x = VectorXd::Random(d.nx());
    x.tail(d.nx() - n) *= 2.0;
    return x;
  }
  VectorXd random_u() const { return 20.0 * VectorXd::Random(n); }

  void check_everywhere(const ocp::Cost& cost) {
    for (const ocp::Dynamics* d : {static_cast<const ocp::Dynamics*>(free.get()),
                                   static_cast<const ocp::Dynamics*>(soft3.get()),
                                   static_cast<const ocp::Dynamics*>(rigid1.get())}) {
      if (!cost.check(d->signal_layout())) continue;
      for (int trial = 0; trial < 3; ++trial) {
        expect_jacobian_matches_finite_differences(*d, cost, random_x(*d), random_u());
      }
    }
  }

  std::shared_ptr<const multibody::Model> model;
  multibody::FrameId contact;
  int n = 0;
  std::shared_ptr<test::FreeDynamics> free;
  std::shared_ptr<ContactSignalsDynamics> soft3, soft1, rigid1;
};

TEST_F(CostJacobians, JointConfiguration) {
  ocp::SignalRegularisation cost(Signal::q, n);
  cost.set_reference(VectorXd::Random(n));
  check_everywhere(cost);
}

TEST_F(CostJacobians, JointVelocity) {
  ocp::SignalRegularisation cost(Signal::v, n);
  check_everywhere(cost);
}

TEST_F(CostJacobians, TorqueAroundStaticTorque) {
  ocp::StaticTorqueRegularisation cost(model, Signal::tau);
  check_everywhere(cost);
  expect_jacobian_matches_finite_differences(*soft1, cost, random_x(*soft1), random_u());
  // With the force in the state after (q, v), R's q and λ columns are two dense spans apart (the
  // v columns between them are zero) beside the identity on τ.
  const ocp::SignalLayout& layout = soft1->signal_layout();
  auto dd = soft1->make_data();
  auto cd = cost.make_data(layout);
  const VectorXd x = random_x(*soft1), u = random_u();
  soft1->calc(*dd, {}, x, u);
  cost.calc(*cd, dd->signals);
  soft1->calc_diff(*dd, {}, x, u);
  cost.calc_diff(*cd, dd->signals);
  ASSERT_EQ(cd->dense_spans().size(), 2u);
  EXPECT_EQ(cd->dense_spans()[0].begin, 0);
  EXPECT_EQ(cd->dense_spans()[0].end, n);
  EXPECT_EQ(cd->dense_spans()[1].begin, 2 * n);
  EXPECT_EQ(cd->dense_spans()[1].end, 2 * n + 1);
  EXPECT_EQ(cd->identity_col(), layout.ndx);
}

TEST_F(CostJacobians, ControlAroundStaticTorque) {
  ocp::StaticTorqueRegularisation cost(model, Signal::w);
  EXPECT_FALSE(cost.check(free->signal_layout()).has_value());  // free dynamics have no w
  expect_jacobian_matches_finite_differences(*soft3, cost, random_x(*soft3), random_u());
  expect_jacobian_matches_finite_differences(*rigid1, cost, random_x(*rigid1), random_u());
}

// The cost's own gravity/contact recursion against the multibody library's RNEA route
// (static_torque, compute_static_torque_derivatives, frame_jacobian) to round-off.
TEST_F(CostJacobians, StaticTorqueMatchesTheMultibodyRnea) {
  ocp::StaticTorqueRegularisation cost(model, Signal::tau);
  for (const ContactSignalsDynamics* d : {soft3.get(), soft1.get()}) {
    const ocp::SignalLayout& layout = d->signal_layout();
    ASSERT_TRUE(cost.check(layout).has_value());
    auto dd = d->make_data();
    auto cd = cost.make_data(layout);
    multibody::Data reference(*model);
    for (int trial = 0; trial < 5; ++trial) {
      const VectorXd x = 3.0 * random_x(*d);
      const VectorXd u = random_u();
      d->calc(*dd, {}, x, u);
      cost.calc(*cd, dd->signals);
      const VectorXd r = cd->r;
      d->calc_diff(*dd, {}, x, u);
      cost.calc_diff(*cd, dd->signals);
      multibody::ExternalForce force;
      force.frame = contact;
      const VectorXd& lambda = dd->signals.value(Signal::lambda);
      for (int j = 0; j < layout.contact.naxes; ++j) {
        force.wrench[layout.contact.axes[static_cast<std::size_t>(j)]] = lambda[j];
      }
      const VectorXd q = x.head(n);
      const VectorXd tau_g = multibody::static_torque(*model, reference, q, force);
      EXPECT_LT((r - (u - tau_g)).lpNorm<Eigen::Infinity>(),
                1e-12 * tau_g.lpNorm<Eigen::Infinity>());
      EXPECT_LT((cd->r - r).lpNorm<Eigen::Infinity>(), 1e-12 * tau_g.lpNorm<Eigen::Infinity>());
      multibody::compute_static_torque_derivatives(*model, reference, q, force);
      const MatrixXd dr_dq = cd->R.leftCols(n);
      EXPECT_LT((dr_dq + reference.dtau_dq).lpNorm<Eigen::Infinity>(),
                1e-12 * reference.dtau_dq.lpNorm<Eigen::Infinity>());
      multibody::Matrix6X J = multibody::Matrix6X::Zero(6, n);
      multibody::frame_jacobian(*model, reference, contact,
                                multibody::ReferenceFrame::local_world_aligned, J);
      for (int j = 0; j < layout.contact.naxes; ++j) {
        const VectorXd expected =
            J.row(layout.contact.axes[static_cast<std::size_t>(j)]).transpose();
        EXPECT_LT((cd->R.col(2 * n + j) - expected).lpNorm<Eigen::Infinity>(), 1e-12);
      }
      EXPECT_EQ(cd->R.middleCols(n, n).lpNorm<Eigen::Infinity>(), 0.0);  // no v dependence
      EXPECT_EQ((cd->R.middleCols(layout.ndx, n) - MatrixXd::Identity(n, n)).norm(), 0.0);
    }
  }
}

TEST_F(CostJacobians, FrameTranslation) {
  ocp::FrameTranslation cost(contact);
  cost.set_reference(Eigen::Vector3d(0.65, 0.0, 0.01));
  check_everywhere(cost);
}

TEST_F(CostJacobians, FrameRotation) {
  ocp::FrameRotation cost(contact);
  // Tool pointing down, rpy (pi, 0, pi) as in the study.
  const Eigen::Matrix3d down = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  cost.set_rotation_reference(down);
  check_everywhere(cost);
}

TEST_F(CostJacobians, FrameVelocityLocalWorldAlignedAndWorld) {
  ocp::FrameVelocity lwa(contact, multibody::ReferenceFrame::local_world_aligned);
  check_everywhere(lwa);
  ocp::FrameVelocity world(contact, multibody::ReferenceFrame::world);
  check_everywhere(world);
}

TEST_F(CostJacobians, ContactForceTracking) {
  ocp::SignalRegularisation cost3(Signal::lambda, 3);
  cost3.set_reference(Eigen::Vector3d(0.0, 0.0, 50.0));
  expect_jacobian_matches_finite_differences(*soft3, cost3, random_x(*soft3), random_u());
  ocp::SignalRegularisation cost1(Signal::lambda, 1);
  cost1.set_reference(VectorXd::Constant(1, 50.0));
  expect_jacobian_matches_finite_differences(*rigid1, cost1, random_x(*rigid1), random_u());
  EXPECT_FALSE(cost1.check(free->signal_layout()).has_value());
  EXPECT_FALSE(cost1.check(soft3->signal_layout()).has_value());  // wrong size
}

TEST_F(CostJacobians, ForceRate) {
  ocp::SignalRegularisation cost(Signal::lambda_rate, 3);
  expect_jacobian_matches_finite_differences(*soft3, cost, random_x(*soft3), random_u());
}

TEST(Signals, DisjointSelections) {
  ocp::SignalLayout l;
  l.ndx = 12;
  l.nu = 6;
  l[Signal::q] = ocp::SignalShape::selection(6, 0);
  l[Signal::v] = ocp::SignalShape::selection(6, 6);
  l[Signal::tau] = ocp::SignalShape::selection(6, 12);
  l[Signal::w] = ocp::SignalShape::selection(6, 12);  // aliases tau
  l[Signal::lambda] = ocp::SignalShape::dense(1, 0, 18);
  EXPECT_TRUE(ocp::disjoint_selections(l, {Signal::q, Signal::v, Signal::tau}));
  EXPECT_TRUE(ocp::disjoint_selections(l, {Signal::w, Signal::q}));
  EXPECT_FALSE(ocp::disjoint_selections(l, {Signal::tau, Signal::w}));
  EXPECT_FALSE(ocp::disjoint_selections(l, {Signal::q, Signal::lambda}));
  EXPECT_FALSE(ocp::disjoint_selections(l, {Signal::lambda_rate}));  // absent
}

TEST(Log3, InvertsTheExponentialIncludingNearPi) {
  for (double angle : {1e-8, 0.3, 2.0, M_PI - 1e-6, M_PI - 1e-3}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_LT((ocp::log3(R) - angle * axis).norm(), 1e-7 * std::max(1.0, angle)) << angle;
  }
}

TEST(Log3, JacobianMatchesFiniteDifferences) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(1.2, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d r = ocp::log3(R);
  Eigen::Matrix3d fd;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[j] = 1e-6;
    const Eigen::Matrix3d Rp = R * Eigen::AngleAxisd(e.norm(), e.normalized()).toRotationMatrix();
    const Eigen::Matrix3d Rm = R * Eigen::AngleAxisd(e.norm(), -e.normalized()).toRotationMatrix();
    fd.col(j) = (ocp::log3(Rp) - ocp::log3(Rm)) / 2e-6;
  }
  EXPECT_LT((ocp::jlog3(r) - fd).lpNorm<Eigen::Infinity>(), 1e-7);
}

}  // namespace
}  // namespace ffmpc
