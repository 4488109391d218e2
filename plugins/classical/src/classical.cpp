// Classical MPC (section III-C): x = (q, v), u = τ. In contact the dynamics are the rigid
// contact's KKT solution (eq. 4, Baumgarte-stabilised) and the contact force λʳ(x, u) is a dense
// signal (eq. 5b, 8b); out of contact the free dynamics. Semi-implicit Euler (eq. 8). Command u₀*.
// Its keys: [controller.contact] (mpc::RigidContactKeys, listed in docs/config.md).
#include <memory>
#include <utility>

#include "ffmpc/mpc/rigid_dynamics.hpp"
#include "ffmpc/mpc/second_order.hpp"
#include "ffmpc/multibody/contact_dynamics.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace ffmpc::formulations {
namespace {

using Eigen::VectorXd;
using ocp::Signal;

struct ClassicalData final : mpc::SecondOrderData {
  ClassicalData(const ocp::Dynamics& dynamics, const multibody::Model& model,
                const multibody::RigidContact& contact)
      : SecondOrderData(dynamics, model), rigid(model, contact) {}
  multibody::RigidContactData rigid;
};

class ClassicalDynamics final : public mpc::SecondOrderDynamics {
 public:
  ClassicalDynamics(std::shared_ptr<const multibody::Model> model,
                    const multibody::RigidContact& contact, const ocp::ContactFrame& frame,
                    double dt)
      : SecondOrderDynamics(std::move(model), mpc::StateBlock::none, frame,
                            {{Signal::lambda, /*depends_on_u=*/true}}, dt),
        contact_(contact) {}

 protected:
  [[nodiscard]] std::unique_ptr<mpc::SecondOrderData> create_data() const override {
    return std::make_unique<ClassicalData>(*this, model(), contact_);
  }

  [[nodiscard]] const VectorXd& step(mpc::SecondOrderData& data, const ocp::ContactMode& mode,
                                     const VectorRef& q, const VectorRef& v, const VectorRef& /*s*/,
                                     const VectorRef& u,
                                     Eigen::Ref<VectorXd> /*s_next*/) const override {
    auto& d = static_cast<ClassicalData&>(data);
    return mpc::rigid_dynamics(model(), contact_, mode, d.robot, d.rigid, q, v, u,
                               d.signals.value(Signal::lambda));
  }

  [[nodiscard]] mpc::AccelerationDerivatives acceleration_derivatives(
      mpc::SecondOrderData& data, const ocp::ContactMode& mode, const VectorRef& q,
      const VectorRef& v, const VectorRef& /*s*/, const VectorRef& u,
      Eigen::Ref<Eigen::MatrixXd> /*ddq_ds*/) const override {
    auto& d = static_cast<ClassicalData&>(data);
    const mpc::RigidDynamicsDerivatives D =
        mpc::rigid_dynamics_derivatives(model(), contact_, mode, d.robot, d.rigid, q, v, u);
    mpc::rigid_force_jacobian(D, d.signals.jacobian(Signal::lambda));  // columns (q, v, u = τ)
    return {D.ddq_dq, D.ddq_dv, D.ddq_dtau};
  }

 private:
  multibody::RigidContact contact_;
};

Result<std::unique_ptr<mpc::Formulation>> make_classical(const mpc::FormulationContext& context,
                                                         const ConfigView& controller) {
  auto rigid = mpc::read_controller_rigid_contact(controller, context.contact_frame);
  if (!rigid) return std::unexpected(std::move(rigid.error()));
  ocp::ContactFrame frame{context.contact_frame, rigid->naxes, rigid->axes};
  auto dynamics =
      std::make_shared<const ClassicalDynamics>(context.model, *rigid, frame, context.dt);
  return std::make_unique<mpc::SecondOrderFormulation>(context, std::move(dynamics), "classical");
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Formulation>("classical", make_classical,
                                 mpc::rigid_contact_formulation_keys());
}

}  // namespace
}  // namespace ffmpc::formulations

FFMPC_PLUGIN("1.0.0", ffmpc::formulations::register_factories)
