#include "ffmpc/multibody/contact_dynamics.hpp"

#include <cassert>

#include "ffmpc/multibody/aba_derivatives.hpp"
#include "ffmpc/multibody/crba.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/frames.hpp"
#include "ffmpc/multibody/jacobian.hpp"
#include "ffmpc/multibody/kinematics_derivatives.hpp"
#include "ffmpc/multibody/rnea.hpp"
#include "ffmpc/multibody/rnea_derivatives.hpp"

namespace ffmpc::multibody {

RigidContactData::RigidContactData(const Model& model, const RigidContact& contact) {
  const auto nv = model.nv;
  const Eigen::Index m = contact.naxes;
  assert(m == 1 || m == 3);
  ddq = Eigen::VectorXd::Zero(nv);
  lambda = Eigen::VectorXd::Zero(m);
  Jc = Eigen::MatrixXd::Zero(m, nv);
  ddq_dq = Eigen::MatrixXd::Zero(nv, nv);
  ddq_dv = Eigen::MatrixXd::Zero(nv, nv);
  ddq_dtau = Eigen::MatrixXd::Zero(nv, nv);
  dlambda_dq = Eigen::MatrixXd::Zero(m, nv);
  dlambda_dv = Eigen::MatrixXd::Zero(m, nv);
  dlambda_dtau = Eigen::MatrixXd::Zero(m, nv);
  M_llt = Eigen::LLT<Eigen::MatrixXd>(nv);
  A_llt = Eigen::LLT<Eigen::MatrixXd>(m);
  J6 = Eigen::MatrixXd::Zero(6, nv);
  MinvJt = Eigen::MatrixXd::Zero(nv, m);
  A = Eigen::MatrixXd::Zero(m, m);
  JMinv = Eigen::MatrixXd::Zero(m, nv);
  dacc_dq = Eigen::MatrixXd::Zero(3, nv);
  dacc_dv = Eigen::MatrixXd::Zero(3, nv);
  dacc_da = Eigen::MatrixXd::Zero(3, nv);
  dvel_dq = Eigen::MatrixXd::Zero(6, nv);
  dvel_dv = Eigen::MatrixXd::Zero(6, nv);
  dacc6_dq = Eigen::MatrixXd::Zero(6, nv);
  dacc6_dv = Eigen::MatrixXd::Zero(6, nv);
  dacc6_da = Eigen::MatrixXd::Zero(6, nv);
  dres_dq = Eigen::MatrixXd::Zero(m, nv);
  dres_dv = Eigen::MatrixXd::Zero(m, nv);
  rhs = Eigen::VectorXd::Zero(nv);
  drift = Eigen::VectorXd::Zero(m);
}

namespace {

int axis(const RigidContact& contact, Eigen::Index i) {
  return contact.axes[static_cast<std::size_t>(i)];
}

}  // namespace

void contact_dynamics(const Model& model, Data& data, RigidContactData& c,
                      const RigidContact& contact, const ConstVectorRef& q, const ConstVectorRef& v,
                      const ConstVectorRef& tau, const Vector3& anchor) {
  const Eigen::Index m = contact.naxes;
  // h(q, v) and M(q); nonlinear_effects leaves the kinematics at (q, v, 0) (oMi, ov, oa, J), which
  // give p, ṗ and the drift γ (the classical acceleration of the contact point at q̈ = 0).
  nonlinear_effects(model, data, q, v);
  crba(model, data, q);
  c.M_llt.compute(data.M);
  frame_jacobian(model, data, contact.frame, ReferenceFrame::local_world_aligned, c.J6);
  c.position = update_frame_placement(model, data, contact.frame).translation;
  c.velocity =
      frame_velocity(model, data, contact.frame, ReferenceFrame::local_world_aligned).head<3>();
  const Vector3 gamma =
      frame_classical_acceleration(model, data, contact.frame, ReferenceFrame::local_world_aligned);
  for (Eigen::Index i = 0; i < m; ++i) {
    const int a = axis(contact, i);
    c.Jc.row(i) = c.J6.row(a);
    // Baumgarte: a_ref - γ.
    c.drift[i] = -contact.kp * (c.position[a] - anchor[a]) - contact.kd * c.velocity[a] - gamma[a];
  }
  // Free acceleration q̈_f = M⁻¹ (τ - h), then the multiplier.
  c.ddq = tau - data.nle;
  c.M_llt.solveInPlace(c.ddq);
  c.MinvJt = c.Jc.transpose();
  c.M_llt.solveInPlace(c.MinvJt);
  c.A.noalias() = c.Jc * c.MinvJt;
  c.A_llt.compute(c.A);
  c.lambda.noalias() = -c.Jc * c.ddq;
  c.lambda += c.drift;
  c.A_llt.solveInPlace(c.lambda);
  c.ddq.noalias() += c.MinvJt * c.lambda;
}

void compute_contact_dynamics_derivatives(const Model& model, Data& data, RigidContactData& c,
                                          const RigidContact& contact, const ConstVectorRef& q,
                                          const ConstVectorRef& v, const ConstVectorRef& tau,
                                          const Vector3& /*anchor*/) {
  const Eigen::Index m = contact.naxes;
  // With λ held fixed in world axes, q̈ = ABA(q, v, τ, λ) is the KKT solution, and its derivatives
  // are -M⁻¹ ∂τ_ID/∂x at (q, v, q̈) with τ_ID = RNEA(q, v, q̈) - Jᵀλ; the same sweeps give M⁻¹
  // and M⁻¹Jᵀ (no factorisation or triangular solve of M here).
  ExternalForce force{contact.frame, ReferenceFrame::local_world_aligned, Force::Zero()};
  for (Eigen::Index i = 0; i < m; ++i) force.wrench[axis(contact, i)] = c.lambda[i];
  compute_aba_derivatives(model, data, q, v, tau, force);
  for (Eigen::Index i = 0; i < m; ++i) c.MinvJt.col(i) = data.ddq_dforce.col(axis(contact, i));
  // ∂p̈/∂(q, v) at fixed q̈ and ∂ṗ/∂q for the Baumgarte term.
  frame_point_derivatives(model, data, contact.frame, c.dvel_dq.topRows(3), c.dacc_dq, c.dacc_dv);
  for (Eigen::Index i = 0; i < m; ++i) {
    const int a = axis(contact, i);
    // r = p̈ - a_ref, a_ref = -K_p (p - p_anchor) - K_d ṗ; ∂p/∂q = J.
    c.dres_dq.row(i) = c.dacc_dq.row(a) + contact.kp * c.Jc.row(i) + contact.kd * c.dvel_dq.row(a);
    c.dres_dv.row(i) = c.dacc_dv.row(a) + contact.kd * c.Jc.row(i);
  }
  // J M⁻¹ = (M⁻¹ Jᵀ)ᵀ (M symmetric).
  c.JMinv = c.MinvJt.transpose();
  // ∂λ/∂x = A⁻¹ (J M⁻¹ ∂τ_ID/∂x - ∂r/∂x) = -A⁻¹ (J ∂q̈_λ/∂x + ∂r/∂x), ∂q̈_λ/∂x = data.ddq_dx.
  c.dlambda_dq.noalias() = -c.Jc * data.ddq_dq;
  c.dlambda_dq -= c.dres_dq;
  c.A_llt.solveInPlace(c.dlambda_dq);
  c.dlambda_dv.noalias() = -c.Jc * data.ddq_dv;
  c.dlambda_dv -= c.dres_dv;
  c.A_llt.solveInPlace(c.dlambda_dv);
  c.dlambda_dtau = -c.JMinv;
  c.A_llt.solveInPlace(c.dlambda_dtau);
  // ∂q̈/∂x = M⁻¹ (Jᵀ ∂λ/∂x - ∂τ_ID/∂x) = M⁻¹Jᵀ ∂λ/∂x + ∂q̈_λ/∂x; ∂q̈/∂τ = M⁻¹ + M⁻¹Jᵀ ∂λ/∂τ.
  c.ddq_dq = data.ddq_dq;
  c.ddq_dq.noalias() += c.MinvJt * c.dlambda_dq;
  c.ddq_dv = data.ddq_dv;
  c.ddq_dv.noalias() += c.MinvJt * c.dlambda_dv;
  c.ddq_dtau = data.Minv;
  c.ddq_dtau.noalias() += c.MinvJt * c.dlambda_dtau;
}

}  // namespace ffmpc::multibody
