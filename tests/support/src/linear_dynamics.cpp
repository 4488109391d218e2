#include "ffmpc_test/linear_dynamics.hpp"

#include <cmath>

namespace ffmpc::test {

namespace {

ocp::SignalLayout q_tau_layout(int nq, int nv, int nu) {
  ocp::SignalLayout layout;
  layout.ndx = nq + nv;
  layout.nu = nu;
  layout[ocp::Signal::q] = ocp::SignalShape::selection(nq, 0);
  if (nv > 0) layout[ocp::Signal::v] = ocp::SignalShape::selection(nv, nq);
  layout[ocp::Signal::tau] = ocp::SignalShape::selection(nu, nq + nv);
  return layout;
}

}  // namespace

LinearDynamics::LinearDynamics(Eigen::MatrixXd A_, Eigen::MatrixXd B_, Eigen::VectorXd c_,
                               double dt)
    : Dynamics(std::make_shared<ocp::State>(ocp::StateLayout{static_cast<int>(A_.rows()), 0, 0, 0}),
               static_cast<int>(B_.cols()), dt,
               q_tau_layout(static_cast<int>(A_.rows()), 0, static_cast<int>(B_.cols()))),
      A(std::move(A_)),
      B(std::move(B_)),
      c(std::move(c_)) {}

void LinearDynamics::calc(ocp::DynamicsData& d, const ocp::ContactMode&,
                          const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& u) const {
  d.xnext = c;
  d.xnext.noalias() += A * x;
  d.xnext.noalias() += B * u;
  d.signals.value(ocp::Signal::q) = x;
  d.signals.value(ocp::Signal::tau) = u;
}

void LinearDynamics::calc_diff(ocp::DynamicsData& d, const ocp::ContactMode&,
                               const Eigen::Ref<const Eigen::VectorXd>&,
                               const Eigen::Ref<const Eigen::VectorXd>&) const {
  d.Fx = A;
  d.Fu = B;
}

PendulumDynamics::PendulumDynamics(double dt, double mass, double length, double damping)
    : Dynamics(std::make_shared<ocp::State>(ocp::StateLayout{1, 1, 0, 0}), 1, dt,
               q_tau_layout(1, 1, 1)),
      mass_(mass),
      length_(length),
      damping_(damping) {}

void PendulumDynamics::calc(ocp::DynamicsData& d, const ocp::ContactMode&,
                            const Eigen::Ref<const Eigen::VectorXd>& x,
                            const Eigen::Ref<const Eigen::VectorXd>& u) const {
  constexpr double g = 9.81;
  const double inertia = mass_ * length_ * length_;
  const double a = (u[0] - mass_ * g * length_ * std::sin(x[0]) - damping_ * x[1]) / inertia;
  const double v_next = x[1] + dt() * a;
  d.xnext[0] = x[0] + dt() * v_next;
  d.xnext[1] = v_next;
  d.signals.value(ocp::Signal::q) = x.head<1>();
  d.signals.value(ocp::Signal::v) = x.tail<1>();
  d.signals.value(ocp::Signal::tau) = u;
}

void PendulumDynamics::calc_diff(ocp::DynamicsData& d, const ocp::ContactMode&,
                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>&) const {
  constexpr double g = 9.81;
  const double inertia = mass_ * length_ * length_;
  const double da_dq = -mass_ * g * length_ * std::cos(x[0]) / inertia;
  const double da_dv = -damping_ / inertia;
  const double da_du = 1.0 / inertia;
  const double h = dt();
  // v+ = v + h a;  q+ = q + h v+.
  d.Fx(1, 0) = h * da_dq;
  d.Fx(1, 1) = 1.0 + h * da_dv;
  d.Fx(0, 0) = 1.0 + h * d.Fx(1, 0);
  d.Fx(0, 1) = h * d.Fx(1, 1);
  d.Fu(1, 0) = h * da_du;
  d.Fu(0, 0) = h * d.Fu(1, 0);
}

AffineSignalCost::AffineSignalCost(Eigen::MatrixXd Aq_, Eigen::MatrixXd Atau_, Eigen::VectorXd b_)
    : Cost(static_cast<int>(b_.size()), 0),
      Aq(std::move(Aq_)),
      Atau(std::move(Atau_)),
      b(std::move(b_)) {}

Status AffineSignalCost::check(const ocp::SignalLayout& layout) const {
  if (Status ok = require_signal(layout, ocp::Signal::q, "AffineSignalCost"); !ok) return ok;
  return require_signal(layout, ocp::Signal::tau, "AffineSignalCost");
}

void AffineSignalCost::calc(ocp::CostData& d, const ocp::Signals& s) const {
  d.r = b;
  d.r.noalias() += Aq * s.value(ocp::Signal::q);
  d.r.noalias() += Atau * s.value(ocp::Signal::tau);
}

void AffineSignalCost::calc_diff(ocp::CostData& d, const ocp::Signals& s) const {
  d.R.setZero();
  s.chain(ocp::Signal::q, Aq, d.R);
  s.chain(ocp::Signal::tau, Atau, d.R);
  d.col_begin = 0;
  d.col_end = s.layout().nz();
}

std::unique_ptr<ocp::Cost> AffineSignalCost::clone() const {
  return std::make_unique<AffineSignalCost>(*this);
}

}  // namespace ffmpc::test
