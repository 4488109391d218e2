#pragma once
// Rigid-contact forward dynamics through the KKT system (eq. 4), shared by the classical and the
// torque-feedback formulations:
//   [M  Jᵀ] [ q̈ ]   [τ - h    ]
//   [J  0 ] [-λ ] = [a_ref - γ]
// with J the contact Jacobian (the linear rows, in LOCAL_WORLD_ALIGNED axes, selected by the
// contact's axes: 1D normal z or 3D), γ = J̇q̇ + ω × ṗ the classical drift of the contact point
// and the Baumgarte reference a_ref = -K_p (p - p_anchor) - K_d ṗ (section III-B, stabilised).
// So M q̈ = τ - h + Jᵀλ: λ is the force the environment applies on the robot, in world axes.
// Solved by λ = (J M⁻¹ Jᵀ)⁻¹ (a_ref - γ - J q̈_f), q̈ = q̈_f + M⁻¹ Jᵀ λ.

#include <array>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

struct RigidContact {
  FrameId frame;
  int naxes = 1;                        // 1 (normal force along world z) or 3
  std::array<int, 3> axes = {2, 0, 0};  // world axes of λ's components
  double kp = 0.0;                      // Baumgarte gains [K_p, K_d]
  double kd = 0.0;
};

// Results and workspace of contact_dynamics and its derivatives, sized once.
struct RigidContactData {
  RigidContactData(const Model& model, const RigidContact& contact);

  Eigen::VectorXd ddq;                 // q̈ (nv)
  Eigen::VectorXd lambda;              // λ (naxes), world axes
  Eigen::MatrixXd Jc;                  // contact Jacobian (naxes x nv)
  Vector3 position = Vector3::Zero();  // p of the contact point
  Vector3 velocity = Vector3::Zero();  // ṗ
  // compute_contact_dynamics_derivatives:
  Eigen::MatrixXd ddq_dq, ddq_dv, ddq_dtau;              // nv x nv
  Eigen::MatrixXd dlambda_dq, dlambda_dv, dlambda_dtau;  // naxes x nv

  // Workspace.
  Eigen::LLT<Eigen::MatrixXd> M_llt;
  Eigen::LLT<Eigen::MatrixXd> A_llt;             // of J M⁻¹ Jᵀ
  Eigen::MatrixXd J6;                            // 6 x nv frame Jacobian (LOCAL_WORLD_ALIGNED)
  Eigen::MatrixXd MinvJt;                        // M⁻¹ Jᵀ (nv x naxes)
  Eigen::MatrixXd A;                             // J M⁻¹ Jᵀ
  Eigen::MatrixXd JMinv;                         // J M⁻¹ (naxes x nv)
  Eigen::MatrixXd dacc_dq, dacc_dv, dacc_da;     // 3 x nv classical acceleration derivatives
  Eigen::MatrixXd dvel_dq, dvel_dv;              // 6 x nv frame velocity derivatives
  Eigen::MatrixXd dacc6_dq, dacc6_dv, dacc6_da;  // 6 x nv (spatial, unused outputs)
  Eigen::MatrixXd dres_dq, dres_dv;              // naxes x nv: ∂(p̈ - a_ref)/∂x at fixed q̈
  Eigen::VectorXd rhs;                           // nv
  Eigen::VectorXd drift;                         // naxes
};

// data_c.ddq, data_c.lambda (and Jc, position, velocity) at (q, v, τ); uses `data` as workspace.
void contact_dynamics(const Model& model, Data& data, RigidContactData& data_c,
                      const RigidContact& contact, const ConstVectorRef& q, const ConstVectorRef& v,
                      const ConstVectorRef& tau, const Vector3& anchor);

// The derivatives of q̈ and λ w.r.t. q, v, τ, after contact_dynamics at the same arguments.
// From the KKT system differentiated at the solution: with the inverse dynamics
// τ = RNEA(q, v, q̈) - Jᵀλ (λ fixed in world axes) and the constraint residual
// r = p̈(q, v, q̈) - a_ref(q, v):
//   ∂λ/∂x = (J M⁻¹ Jᵀ)⁻¹ (J M⁻¹ ∂τ_ID/∂x - ∂r/∂x),   ∂λ/∂τ = -(J M⁻¹ Jᵀ)⁻¹ J M⁻¹ (IV-A erratum),
//   ∂q̈/∂x = M⁻¹ (Jᵀ ∂λ/∂x - ∂τ_ID/∂x),               ∂q̈/∂τ = M⁻¹ (I + Jᵀ ∂λ/∂τ).
// Computed through compute_aba_derivatives with λ fixed (so M⁻¹ comes from the ABA sweeps).
// Leaves `data` with the kinematics (oMi, ov, oa at q̈, J) of that inverse dynamics, its
// dtau_dq / dtau_dv, and data.Minv.
void compute_contact_dynamics_derivatives(const Model& model, Data& data, RigidContactData& data_c,
                                          const RigidContact& contact, const ConstVectorRef& q,
                                          const ConstVectorRef& v, const ConstVectorRef& tau,
                                          const Vector3& anchor);

}  // namespace ffmpc::multibody
