#include "ffmpc/mpc/rigid_dynamics.hpp"

#include "ffmpc/multibody/aba.hpp"
#include "ffmpc/multibody/aba_derivatives.hpp"

namespace ffmpc::mpc {

const Eigen::VectorXd& rigid_dynamics(
    const multibody::Model& model, const multibody::RigidContact& contact,
    const ocp::ContactMode& mode, multibody::Data& robot, multibody::RigidContactData& rigid,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
    const Eigen::Ref<const Eigen::VectorXd>& tau, Eigen::Ref<Eigen::VectorXd> lambda) {
  if (mode.active) {
    multibody::contact_dynamics(model, robot, rigid, contact, q, v, tau, mode.anchor);
    lambda = rigid.lambda;
    return rigid.ddq;
  }
  lambda.setZero();
  return multibody::aba(model, robot, q, v, tau);
}

RigidDynamicsDerivatives rigid_dynamics_derivatives(
    const multibody::Model& model, const multibody::RigidContact& contact,
    const ocp::ContactMode& mode, multibody::Data& robot, multibody::RigidContactData& rigid,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
    const Eigen::Ref<const Eigen::VectorXd>& tau) {
  if (mode.active) {
    multibody::compute_contact_dynamics_derivatives(model, robot, rigid, contact, q, v, tau,
                                                    mode.anchor);
    return {rigid.ddq_dq,      rigid.ddq_dv,      rigid.ddq_dtau,
            &rigid.dlambda_dq, &rigid.dlambda_dv, &rigid.dlambda_dtau};
  }
  multibody::compute_aba_derivatives_after_aba(model, robot);
  return {robot.ddq_dq, robot.ddq_dv, robot.Minv};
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

}  // namespace ffmpc::mpc
