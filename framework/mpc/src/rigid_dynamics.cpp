#include "ffmpc/mpc/rigid_dynamics.hpp"

#include "ffmpc/multibody/aba.hpp"
#include "ffmpc/multibody/aba_derivatives.hpp"
#include "ffmpc/multibody/jacobian.hpp"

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
