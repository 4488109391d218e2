#pragma once
// The (q, v) dynamics of the classical and torque-feedback formulations, driven by the joint
// torque τ (the control of classical, the state's τ for torque-feedback): in a contact phase the
// rigid contact's KKT solution with its force λʳ (eq. 4-5, Baumgarte-stabilised towards the
// mode's anchor), out of contact the free dynamics (ABA) with λʳ = 0.
#include <Eigen/Core>

#include "ffmpc/multibody/contact_dynamics.hpp"
#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"
#include "ffmpc/ocp/dynamics.hpp"

namespace ffmpc::mpc {

// q̈ at (q, v, τ); `lambda` gets λʳ (zero out of contact). `robot` and `rigid` are the node's
// workspaces.
[[nodiscard]] const Eigen::VectorXd& rigid_dynamics(
    const multibody::Model& model, const multibody::RigidContact& contact,
    const ocp::ContactMode& mode, multibody::Data& robot, multibody::RigidContactData& rigid,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
    const Eigen::Ref<const Eigen::VectorXd>& tau, Eigen::Ref<Eigen::VectorXd> lambda);

// ∂q̈/∂(q, v, τ) and ∂λʳ/∂(q, v, τ), views into the data (the λ ones null out of contact, where
// λʳ = 0). Valid until the data's next use.
struct RigidDynamicsDerivatives {
  const Eigen::MatrixXd& ddq_dq;
  const Eigen::MatrixXd& ddq_dv;
  const Eigen::MatrixXd& ddq_dtau;
  const Eigen::MatrixXd* dlambda_dq = nullptr;
  const Eigen::MatrixXd* dlambda_dv = nullptr;
  const Eigen::MatrixXd* dlambda_dtau = nullptr;
};

// The derivatives at the point of the last rigid_dynamics on the same workspaces (out of contact
// they reuse its ABA, as the Dynamics contract allows: ocp/dynamics.hpp).
[[nodiscard]] RigidDynamicsDerivatives rigid_dynamics_derivatives(
    const multibody::Model& model, const multibody::RigidContact& contact,
    const ocp::ContactMode& mode, multibody::Data& robot, multibody::RigidContactData& rigid,
    const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
    const Eigen::Ref<const Eigen::VectorXd>& tau);

// ∂λʳ/∂(q, v, τ) side by side in `dlambda` (λʳ's Jacobian, whose first columns are those of q, v
// and τ in both formulations: z = (q, v, τ) for classical, x = (q, v, τ) for torque_feedback);
// zero out of contact.
void rigid_force_jacobian(const RigidDynamicsDerivatives& derivatives, Eigen::MatrixXd& dlambda);

}  // namespace ffmpc::mpc
