// Torque-feedback MPC (section IV): x = (q, v, τ), u = w. The actuation is the low-pass filter
// τ̇ = ω_c (w - τ) (eq. 9), discretised as τ' = α τ + (1 - α) w, α = exp(-ω_c Δt) (eq. 13); the
// (q, v) block is the rigid-contact (or free) dynamics driven by the state's τ, semi-implicit
// Euler (eq. 14); λʳ(x) depends on the state only (eq. 10b). The command is the interpolation
// τ̃ = τ̂ + ε (τ₁* - τ̂), ε = (1 / MPC rate) / Δt (eq. 15).
// Its keys (declared below; docs/config.md): [controller.contact], [controller.actuation].
#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <utility>

#include "ffmpc/mpc/rigid_dynamics.hpp"
#include "ffmpc/mpc/second_order.hpp"
#include "ffmpc/multibody/contact_dynamics.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace ffmpc::formulations {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp::Signal;

struct TorqueFeedbackData final : mpc::SecondOrderData {
  TorqueFeedbackData(const ocp::Dynamics& dynamics, const multibody::Model& model,
                     const multibody::RigidContact& contact)
      : SecondOrderData(dynamics, model),
        rigid(model, contact),
        ddq_du(MatrixXd::Zero(model.nv, dynamics.nu())) {}
  multibody::RigidContactData rigid;
  MatrixXd ddq_du;  // zero: w acts through τ' only
};

class TorqueFeedbackDynamics final : public mpc::SecondOrderDynamics {
 public:
  TorqueFeedbackDynamics(std::shared_ptr<const multibody::Model> model,
                         const multibody::RigidContact& contact, const ocp::ContactFrame& frame,
                         double dt, double alpha)
      : SecondOrderDynamics(std::move(model), mpc::StateBlock::torque, frame,
                            {{Signal::lambda, /*depends_on_u=*/false}}, dt),  // eq. 10b
        contact_(contact),
        alpha_(alpha) {}

 protected:
  [[nodiscard]] std::unique_ptr<mpc::SecondOrderData> create_data() const override {
    return std::make_unique<TorqueFeedbackData>(*this, model(), contact_);
  }

  [[nodiscard]] const VectorXd& step(mpc::SecondOrderData& data, const ocp::ContactMode& mode,
                                     const VectorRef& q, const VectorRef& v, const VectorRef& tau,
                                     const VectorRef& w,
                                     Eigen::Ref<VectorXd> tau_next) const override {
    auto& d = static_cast<TorqueFeedbackData&>(data);
    tau_next = alpha_ * tau + (1.0 - alpha_) * w;  // eq. 13
    return mpc::rigid_dynamics(model(), contact_, mode, d.robot, d.rigid, q, v, tau,
                               d.signals.value(Signal::lambda));
  }

  [[nodiscard]] mpc::AccelerationDerivatives acceleration_derivatives(
      mpc::SecondOrderData& data, const ocp::ContactMode& mode, const VectorRef& q,
      const VectorRef& v, const VectorRef& tau, const VectorRef& /*w*/,
      Eigen::Ref<MatrixXd> ddq_dtau) const override {
    auto& d = static_cast<TorqueFeedbackData&>(data);
    const mpc::RigidDynamicsDerivatives D =
        mpc::rigid_dynamics_derivatives(model(), contact_, mode, d.robot, d.rigid, q, v, tau);
    ddq_dtau = D.ddq_dtau;
    mpc::rigid_force_jacobian(D, d.signals.jacobian(Signal::lambda));  // columns x = (q, v, τ)
    return {D.ddq_dq, D.ddq_dv, d.ddq_du};
  }

  void state_block_derivatives(mpc::SecondOrderData& data, const ocp::ContactMode& /*mode*/,
                               const VectorRef& /*x*/, const VectorRef& /*u*/) const override {
    const int nv = state().nv();
    data.Fx.bottomRows(nv).setZero();
    data.Fx.bottomRightCorner(nv, nv).diagonal().setConstant(alpha_);
    data.Fu.bottomRows(nv).setZero();
    data.Fu.bottomRows(nv).diagonal().setConstant(1.0 - alpha_);
  }

 private:
  multibody::RigidContact contact_;
  double alpha_;
};

// Eq. 15: the command τ̃ = τ̂ + ε (τ₁* - τ̂).
class TorqueFeedback final : public mpc::SecondOrderFormulation {
 public:
  TorqueFeedback(const mpc::FormulationContext& context,
                 std::shared_ptr<const TorqueFeedbackDynamics> dyn)
      : SecondOrderFormulation(context, std::move(dyn), "torque_feedback"),
        epsilon_((1.0 / context.mpc_rate_hz) / context.dt) {}

  void command(mpc::FormulationData& /*data*/, std::span<const VectorXd> xs,
               std::span<const VectorXd> /*us*/, const mpc::Measurement& measurement,
               Eigen::Ref<VectorXd> tau) const override {
    const int nv = state()->nv();
    tau = measurement.tau + epsilon_ * (xs[1].tail(nv) - measurement.tau);
  }

 private:
  double epsilon_;
};

// [controller.actuation]: f_c is bounded by the Nyquist frequency 1 / (2 Δt) (section IV-C);
// infinity means α = 0.
struct ActuationKeys {
  double cutoff_hz = 0.0;
  static void declare(Declaration<ActuationKeys>& d) {
    Bounds cutoff = positive();
    cutoff.infinity_allowed = true;
    d.key("cutoff_hz", &ActuationKeys::cutoff_hz)
        .required()
        .bounds(cutoff)
        .unit("Hz")
        .doc("f_c of the torque filter (eq. 14), α = exp(-2π f_c Δt); inf: no filter");
  }
};
struct ActuationTable {
  ActuationKeys actuation;
  static void declare(Declaration<ActuationTable>& d) {
    d.key("actuation", &ActuationTable::actuation).required().doc("the actuation model");
  }
};

KeyList torque_feedback_keys() {
  KeyList out = mpc::rigid_contact_formulation_keys();
  for (KeyInfo& k : keys<ActuationTable>()) out.push_back(std::move(k));
  return out;
}

Result<std::unique_ptr<mpc::Formulation>> make_torque_feedback(
    const mpc::FormulationContext& context, const ConfigView& controller) {
  auto rigid = mpc::read_controller_rigid_contact(controller, context.contact_frame);
  if (!rigid) return std::unexpected(std::move(rigid.error()));
  auto actuation = controller.table("actuation");
  if (!actuation) return std::unexpected(std::move(actuation.error()));
  const ActuationKeys keys = FFMPC_TRY(parse<ActuationKeys>(*actuation));
  FFMPC_TRY(actuation->finish());
  const double alpha = std::exp(-2.0 * std::numbers::pi * keys.cutoff_hz * context.dt);
  ocp::ContactFrame frame{context.contact_frame, rigid->naxes, rigid->axes};
  auto dynamics = std::make_shared<const TorqueFeedbackDynamics>(context.model, *rigid, frame,
                                                                 context.dt, alpha);
  return std::make_unique<TorqueFeedback>(context, std::move(dynamics));
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Formulation>("torque_feedback", make_torque_feedback, torque_feedback_keys());
}

}  // namespace
}  // namespace ffmpc::formulations

FFMPC_PLUGIN("1.0.0", ffmpc::formulations::register_factories)
