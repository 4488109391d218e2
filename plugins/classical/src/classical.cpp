// Classical MPC (section III-C): x = (q, v), u = τ. In contact the dynamics are the rigid
// contact's KKT solution (eq. 4, Baumgarte-stabilised) and the contact force λʳ(x, u) is a dense
// signal (eq. 5b, 8b); out of contact the free dynamics. Semi-implicit Euler (eq. 8). Command u₀*.
// Keys: [controller.contact] axes, baumgarte (mpc::read_rigid_contact).
#include <memory>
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

ocp::SignalLayout classical_layout(int nq, int nv, int nc, const ocp::ContactFrame& contact) {
  ocp::SignalLayout layout;
  layout.ndx = nq + nv;
  layout.nu = nv;
  layout[Signal::q] = SignalShape::selection(nq, 0);
  layout[Signal::v] = SignalShape::selection(nv, nq);
  layout[Signal::tau] = SignalShape::selection(nv, nq + nv);
  layout[Signal::lambda] = SignalShape::dense(nc, 0, layout.nz());
  layout.contact = contact;
  return layout;
}

struct ClassicalData final : ocp::DynamicsData {
  ClassicalData(const ocp::Dynamics& dynamics, const multibody::Model& model,
                const multibody::RigidContact& contact)
      : DynamicsData(dynamics),
        rigid(model, contact),
        ddq_dx(MatrixXd::Zero(model.nv, dynamics.ndx())) {}
  mpc::RigidDynamicsData rigid;
  MatrixXd ddq_dx;  // [∂q̈/∂q, ∂q̈/∂v]
};

class ClassicalDynamics final : public ocp::Dynamics {
 public:
  ClassicalDynamics(std::shared_ptr<const multibody::Model> model,
                    const multibody::RigidContact& contact, const ocp::ContactFrame& frame,
                    double dt)
      : Dynamics(std::make_shared<ocp::State>(ocp::StateLayout{model->nq, model->nv, 0, 0}),
                 model->nv, dt, classical_layout(model->nq, model->nv, contact.naxes, frame)),
        model_(std::move(model)),
        contact_(contact) {}

  [[nodiscard]] std::unique_ptr<ocp::DynamicsData> make_data() const override {
    auto d = std::make_unique<ClassicalData>(*this, *model_, contact_);
    d->signals.model = model_.get();
    d->signals.kinematics = &d->rigid.robot;
    return d;
  }

  void calc(ocp::DynamicsData& data, const ocp::ContactMode& mode,
            const Eigen::Ref<const VectorXd>& x,
            const Eigen::Ref<const VectorXd>& u) const override {
    auto& d = static_cast<ClassicalData&>(data);
    const int nq = state().nq();
    const int nv = state().nv();
    const auto q = x.head(nq);
    const auto v = x.segment(nq, nv);
    const VectorXd& ddq = mpc::rigid_dynamics(*model_, contact_, mode, d.rigid, q, v, u,
                                              d.signals.value(Signal::lambda));
    mpc::semi_implicit_euler(dt(), q, v, ddq, d.xnext.head(nq), d.xnext.segment(nq, nv));
    d.signals.value(Signal::q) = q;
    d.signals.value(Signal::v) = v;
    d.signals.value(Signal::tau) = u;
  }

  void calc_diff(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                 const Eigen::Ref<const VectorXd>& x,
                 const Eigen::Ref<const VectorXd>& u) const override {
    auto& d = static_cast<ClassicalData&>(data);
    const int nq = state().nq();
    const int nv = state().nv();
    const auto q = x.head(nq);
    const auto v = x.segment(nq, nv);
    const mpc::RigidDynamicsDerivatives D =
        mpc::rigid_dynamics_derivatives(*model_, contact_, mode, d.rigid, q, v, u);
    d.ddq_dx.leftCols(nq) = D.ddq_dq;
    d.ddq_dx.rightCols(nv) = D.ddq_dv;
    mpc::semi_implicit_euler_derivatives(dt(), d.ddq_dx, D.ddq_dtau, d.Fx, d.Fu);
    mpc::rigid_force_jacobian(D, d.signals.jacobian(Signal::lambda));  // columns (q, v, u = τ)
  }

  // The terminal node (ocp/dynamics.hpp): the dynamics derivatives only for the Jacobian of the
  // force λʳ, otherwise the joint Jacobians the frame costs read (mpc/rigid_dynamics.hpp).
  void calc_diff_terminal(ocp::DynamicsData& data, const ocp::ContactMode& mode,
                          const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& u,
                          const ocp::DerivativeNeeds& needs) const override {
    mpc::rigid_dynamics_terminal(*this, *model_, mode, data,
                                 static_cast<ClassicalData&>(data).rigid, x, u, needs);
  }

 private:
  std::shared_ptr<const multibody::Model> model_;
  multibody::RigidContact contact_;
};

class Classical final : public mpc::Formulation {
 public:
  Classical(const mpc::FormulationContext& context, std::shared_ptr<const ClassicalDynamics> dyn)
      : Formulation(context, dyn->state_ptr(), dyn) {}

  [[nodiscard]] std::string_view name() const override { return "classical"; }

  void measurement_to_state(mpc::FormulationData& /*data*/, const mpc::Measurement& m,
                            const ocp::ContactMode& /*contact*/,
                            Eigen::Ref<VectorXd> x0) const override {
    x0.head(state()->nq()) = m.q;
    x0.tail(state()->nv()) = m.v;
  }

  void initial_control(mpc::FormulationData& data, const Eigen::Ref<const VectorXd>& x,
                       const ocp::ContactMode& contact, const Eigen::Vector3d& force,
                       Eigen::Ref<VectorXd> u) const override {
    mpc::rigid_initial_control(*this, data, x, contact, force, u);
  }

  void command(mpc::FormulationData& /*data*/, std::span<const VectorXd> /*xs*/,
               std::span<const VectorXd> us, const mpc::Measurement& /*measurement*/,
               Eigen::Ref<VectorXd> tau) const override {
    tau = us.front();
  }
};

Result<std::unique_ptr<mpc::Formulation>> make_classical(const mpc::FormulationContext& context,
                                                         const ConfigView& controller) {
  auto rigid = mpc::read_controller_rigid_contact(controller, context.contact_frame);
  if (!rigid) return std::unexpected(std::move(rigid.error()));
  ocp::ContactFrame frame{context.contact_frame, rigid->naxes, rigid->axes};
  auto dynamics =
      std::make_shared<const ClassicalDynamics>(context.model, *rigid, frame, context.dt);
  return std::make_unique<Classical>(context, std::move(dynamics));
}

void register_factories(plugin::Registry& registry) {
  registry.add<mpc::Formulation>("classical", make_classical);
}

}  // namespace
}  // namespace ffmpc::formulations

FFMPC_PLUGIN("1.0.0", ffmpc::formulations::register_factories)
