#include "ffmpc/mpc/rigid_dynamics.hpp"

#include "ffmpc/multibody/aba.hpp"
#include "ffmpc/multibody/aba_derivatives.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/static_torque.hpp"

namespace ffmpc::mpc {

const Eigen::VectorXd& rigid_dynamics(const multibody::Model& model,
                                      const multibody::RigidContact& contact,
                                      const ocp::ContactMode& mode, RigidDynamicsData& data,
                                      const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& v,
                                      const Eigen::Ref<const Eigen::VectorXd>& tau,
                                      Eigen::Ref<Eigen::VectorXd> lambda) {
  if (mode.active) {
    multibody::contact_dynamics(model, data.robot, data.rigid, contact, q, v, tau, mode.anchor);
    lambda = data.rigid.lambda;
    return data.rigid.ddq;
  }
  lambda.setZero();
  return multibody::aba(model, data.robot, q, v, tau);
}

RigidDynamicsDerivatives rigid_dynamics_derivatives(const multibody::Model& model,
                                                    const multibody::RigidContact& contact,
                                                    const ocp::ContactMode& mode,
                                                    RigidDynamicsData& data,
                                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                                    const Eigen::Ref<const Eigen::VectorXd>& tau) {
  if (mode.active) {
    multibody::compute_contact_dynamics_derivatives(model, data.robot, data.rigid, contact, q, v,
                                                    tau, mode.anchor);
    const multibody::RigidContactData& r = data.rigid;
    return {r.ddq_dq, r.ddq_dv, r.ddq_dtau, &r.dlambda_dq, &r.dlambda_dv, &r.dlambda_dtau};
  }
  multibody::compute_aba_derivatives_after_aba(model, data.robot);
  return {data.robot.ddq_dq, data.robot.ddq_dv, data.robot.Minv};
}

void rigid_force_jacobian(const RigidDynamicsDerivatives& derivatives, Eigen::MatrixXd& dlambda) {
  if (derivatives.dlambda_dq == nullptr) {
    dlambda.setZero();
    return;
  }
  // λʳ(x, u): eq. 5b's dual, ∂λ/∂τ = -(J M⁻¹ Jᵀ)⁻¹ J M⁻¹ (IV-A erratum).
  const Eigen::Index nq = derivatives.dlambda_dq->cols();
  const Eigen::Index nv = derivatives.dlambda_dv->cols();
  dlambda.leftCols(nq) = *derivatives.dlambda_dq;
  dlambda.middleCols(nq, nv) = *derivatives.dlambda_dv;
  dlambda.middleCols(nq + nv, nv) = *derivatives.dlambda_dtau;
}

void rigid_initial_control(const Formulation& formulation, FormulationData& data,
                           const Eigen::Ref<const Eigen::VectorXd>& x,
                           const ocp::ContactMode& contact, const Eigen::Vector3d& force,
                           Eigen::Ref<Eigen::VectorXd> u) {
  const ocp::ContactFrame& frame = formulation.contact();
  multibody::ExternalForce f{frame.frame, multibody::ReferenceFrame::local_world_aligned,
                             multibody::Force::Zero()};
  if (contact.active) {
    for (int i = 0; i < frame.naxes; ++i) {
      const int a = frame.axes[static_cast<std::size_t>(i)];
      f.wrench[a] = force[a];
    }
  }
  u = multibody::static_torque(formulation.model(), data.robot, x.head(formulation.state()->nq()),
                               f);
}

void rigid_dynamics_terminal(const ocp::Dynamics& dynamics, const multibody::Model& model,
                             const ocp::ContactMode& mode, ocp::DynamicsData& data,
                             RigidDynamicsData& rigid, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& u,
                             const ocp::DerivativeNeeds& needs) {
  if (needs.dense_jacobian(dynamics.signal_layout())) {
    dynamics.calc_diff(data, mode, x, u);
  } else if (needs.kinematics) {
    multibody::compute_joint_jacobians(model, rigid.robot, x.head(dynamics.state().nq()));
  }
}

}  // namespace ffmpc::mpc
