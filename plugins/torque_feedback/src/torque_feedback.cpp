// Torque-feedback MPC (section IV): x = (q, v, τ), u = w. The actuation is the low-pass filter
// τ̇ = ω_c (w - τ) (eq. 9), discretised as τ' = α τ + (1 - α) w, α = exp(-ω_c Δt) (eq. 13); the
// (q, v) block is the rigid-contact (or free) dynamics driven by the state's τ, semi-implicit
// Euler (eq. 14); λʳ(x) depends on the state only (eq. 10b). The command is the interpolation
// τ̃ = τ̂ + ε (τ₁* - τ̂), ε = (1 / MPC rate) / Δt (eq. 15).
// Keys: [controller.contact] axes, baumgarte (mpc::read_rigid_contact); [controller.actuation]
// cutoff_hz = 50.0, f_c of the low-pass actuation (eq. 9, 13).
#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <string_view>
#include <utility>

#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/mpc/rigid_dynamics.hpp"
#include "ffmpc/mpc/semi_implicit_euler.hpp"
#include "ffmpc/multibody/contact_dynamics.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace ffmpc::formulations {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp::Signal;
using ocp::SignalShape;

ocp::SignalLayout torque_feedback_layout(int nq, int nv, int nc, const ocp::ContactFrame& contact) {
  ocp::SignalLayout layout;
  layout.ndx = nq + 2 * nv;
  layout.nu = nv;
  layout[Signal::q] = SignalShape::selection(nq, 0);
  layout[Signal::v] = SignalShape::selection(nv, nq);
  layout[Signal::tau] = SignalShape::selection(nv, nq + nv);
  layout[Signal::lambda] = SignalShape::dense(nc, 0, layout.ndx);  // x only (eq. 10b)
  layout[Signal::w] = SignalShape::selection(nv, layout.ndx);
  layout.contact = contact;
  return layout;
}

struct TorqueFeedbackData final : ocp::DynamicsData {
  TorqueFeedbackData(const ocp::Dynamics& dynamics, const multibody::Model& model,
                     const multibody::RigidContact& contact)
      : DynamicsData(dynamics),
        rigid(model, contact),
        ddq_dx(MatrixXd::Zero(model.nv, dynamics.ndx())),
        ddq_du(MatrixXd::Zero(model.nv, dynamics.nu())) {}
  mpc::RigidDynamicsData rigid;
  MatrixXd ddq_dx;  // [∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂τ]
  MatrixXd ddq_du;  // zero: w acts through τ' only
};

class TorqueFeedbackDynamics final : public ocp::Dynamics {
 public:
  TorqueFeedbackDynamics(std::shared_ptr<const multibody::Model> model,
                         const multibody::RigidContact& contact, const ocp::ContactFrame& frame,
                         double dt, double alpha)
      : Dynamics(std::make_shared<ocp::State>(ocp::StateLayout{model->nq, model->nv, model->nv, 0}),
                 model->nv, dt, torque_feedback_layout(model->nq, model->nv, contact.naxes, frame)),
        model_(std::move(model)),
        contact_(contact),
        alpha_(alpha) {}

  [[nodiscard]] double alpha() const { return alpha_; }

  [[nodiscard]] std::unique_ptr<ocp::DynamicsData> make_data() const override {
    auto d = std::make_unique<TorqueFeedbackData>(*this, *model_, contact_);
    d->signals.model = model_.get();
    d->signals.kinematics = &d->rigid.robot;
    return d;
  }

  void calc(ocp::DynamicsData& data, const ocp::ContactMode& mode,
            const Eigen::Ref<const VectorXd>& x,
            const Eigen::Ref<const VectorXd>& u) const override {
    auto& d = static_cast<TorqueFeedbackData&>(data);
    const int nq = state().nq();
    const int nv = state().nv();
    const auto q = x.head(nq);
    const auto v = x.segment(nq, nv);
    const auto tau = x.segment(nq + nv, nv);
    const VectorXd& ddq = mpc::rigid_dynamics(*model_, contact_, mode, d.rigid, q, v, tau,
                                              d.signals.value(Signal::lambda));
    mpc::semi_implicit_euler(dt(), q, v, ddq, d.xnext.head(nq), d.xnext.segment(nq, nv));
    d.xnext.tail(nv) = alpha_ * tau + (1.0 - alpha_) * u;  // eq. 13
    d.signals.value(Signal::q) = q;
    d.signals.value(Signal::v) = v;
    d.signals.value(Signal::tau) = tau;
    d.signals.value(Signal::w) = u;
  }

  void calc_diff(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                 const Eigen::Ref<const VectorXd>& x,
                 const Eigen::Ref<const VectorXd>& /*u*/) const override {
    auto& d = static_cast<TorqueFeedbackData&>(data);
    const int nq = state().nq();
    const int nv = state().nv();
    const auto q = x.head(nq);
    const auto v = x.segment(nq, nv);
    const auto tau = x.segment(nq + nv, nv);
    const mpc::RigidDynamicsDerivatives D =
        mpc::rigid_dynamics_derivatives(*model_, contact_, mode, d.rigid, q, v, tau);
    d.ddq_dx.leftCols(nq) = D.ddq_dq;
    d.ddq_dx.middleCols(nq, nv) = D.ddq_dv;
    d.ddq_dx.rightCols(nv) = D.ddq_dtau;
    mpc::rigid_force_jacobian(D, d.signals.jacobian(Signal::lambda));  // columns x = (q, v, τ)
    mpc::semi_implicit_euler_derivatives(dt(), d.ddq_dx, d.ddq_du, d.Fx, d.Fu);
    d.Fx.bottomRows(nv).setZero();
    d.Fx.bottomRightCorner(nv, nv).diagonal().setConstant(alpha_);
    d.Fu.bottomRows(nv).setZero();
    d.Fu.bottomRows(nv).diagonal().setConstant(1.0 - alpha_);
  }

  // The terminal node (ocp/dynamics.hpp): the dynamics derivatives only for the Jacobian of the
  // force λʳ, otherwise the joint Jacobians the frame costs read (mpc/rigid_dynamics.hpp).
  void calc_diff_terminal(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                          const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& u,
                          const ocp::DerivativeNeeds& needs) const override {
    mpc::rigid_dynamics_terminal(*this, *model_, mode, data,
                                 static_cast<TorqueFeedbackData&>(data).rigid, x, u, needs);
  }

 private:
  std::shared_ptr<const multibody::Model> model_;
  multibody::RigidContact contact_;
  double alpha_;
};

class TorqueFeedback final : public mpc::Formulation {
 public:
  TorqueFeedback(const mpc::FormulationContext& context,
                 std::shared_ptr<const TorqueFeedbackDynamics> dyn)
      : Formulation(context, dyn->state_ptr(), dyn),
        epsilon_((1.0 / context.mpc_rate_hz) / context.dt) {}

  [[nodiscard]] std::string_view name() const override { return "torque_feedback"; }

  void measurement_to_state(mpc::FormulationData& /*data*/, const mpc::Measurement& m,
                            const ocp::ContactMode& /*contact*/,
                            Eigen::Ref<VectorXd> x0) const override {
    const int nq = state()->nq();
    const int nv = state()->nv();
    x0.head(nq) = m.q;
    x0.segment(nq, nv) = m.v;
    x0.tail(nv) = m.tau;
  }

  void initial_control(mpc::FormulationData& data, const Eigen::Ref<const VectorXd>& x,
                       const ocp::ContactMode& contact, const Eigen::Vector3d& force,
                       Eigen::Ref<VectorXd> u) const override {
    mpc::rigid_initial_control(*this, data, x, contact, force, u);
  }

  // Eq. 15: τ̃ = τ̂ + ε (τ₁* - τ̂).
  void command(mpc::FormulationData& /*data*/, std::span<const VectorXd> xs,
               std::span<const VectorXd> /*us*/, const mpc::Measurement& measurement,
               Eigen::Ref<VectorXd> tau) const override {
    const int nv = state()->nv();
    tau = measurement.tau + epsilon_ * (xs[1].tail(nv) - measurement.tau);
  }

  [[nodiscard]] double epsilon() const { return epsilon_; }

 private:
  double epsilon_;
};

Result<std::unique_ptr<mpc::Formulation>> make_torque_feedback(
    const mpc::FormulationContext& context, const ConfigView& controller) {
  auto rigid = mpc::read_controller_rigid_contact(controller, context.contact_frame);
  if (!rigid) return std::unexpected(std::move(rigid.error()));
  auto actuation = controller.table("actuation");
  if (!actuation) return std::unexpected(std::move(actuation.error()));
  // f_c is bounded by the Nyquist frequency 1 / (2 Δt) (section IV-C); infinity means α = 0.
  Bounds cutoff_bounds = positive();
  cutoff_bounds.infinity_allowed = true;
  auto cutoff = actuation->get_double("cutoff_hz", cutoff_bounds);
  if (!cutoff) return std::unexpected(std::move(cutoff.error()));
  if (auto done = actuation->finish(); !done) return std::unexpected(std::move(done.error()));
  const double alpha = std::exp(-2.0 * std::numbers::pi * *cutoff * context.dt);
  ocp::ContactFrame frame{context.contact_frame, rigid->naxes, rigid->axes};
  auto dynamics = std::make_shared<const TorqueFeedbackDynamics>(context.model, *rigid, frame,
                                                                 context.dt, alpha);
  return std::make_unique<TorqueFeedback>(context, std::move(dynamics));
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Formulation>("torque_feedback", make_torque_feedback);
}

}  // namespace
}  // namespace ffmpc::formulations

FFMPC_PLUGIN("1.0.0", ffmpc::formulations::register_factories)
