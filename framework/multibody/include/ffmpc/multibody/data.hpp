#pragma once
// Data: the workspace of the algorithms for one Model, allocated once by the constructor. Every
// algorithm writes its results here (as Pinocchio's Data) and allocates nothing. One Data per
// thread. All per-body kinematic quantities are in the WORLD frame (at the world origin).

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ffmpc/multibody/model.hpp"
#include "ffmpc/multibody/spatial.hpp"

namespace ffmpc::multibody {

struct Data {
  explicit Data(const Model& model);

  // --- Kinematics (forward_kinematics, update_frame_placements) -------------------------------
  std::vector<SE3> liMi;   // parentMi at the current q, per joint (liMi[0] = identity)
  std::vector<SE3> oMi;    // worldMi, per joint
  std::vector<SE3> oMf;    // worldMframe, per frame (update_frame_placements)
  std::vector<Motion> ov;  // world twist of each body (forward_kinematics with v)
  std::vector<Motion> oa;  // world spatial acceleration of each body, no gravity (with a)
  // --- Jacobians (compute_joint_jacobians, also filled by the dynamics derivatives) -----------
  Matrix6X J;   // 6 x nv: column i-1 = world motion subspace of joint i (the joint Jacobian)
  Matrix6X dJ;  // 6 x nv: its time derivative ov_i × J_i (compute_joint_jacobians_time_variation)
  // --- Dynamics --------------------------------------------------------------------------------
  Eigen::VectorXd tau;   // rnea, static_torque
  Eigen::VectorXd g;     // compute_generalized_gravity
  Eigen::VectorXd nle;   // nonlinear_effects h(q, v) = C(q, v) v + g(q)
  Eigen::VectorXd ddq;   // aba
  Eigen::MatrixXd M;     // crba (both triangles filled)
  Eigen::MatrixXd Minv;  // compute_minverse, compute_aba_derivatives (both triangles)
  // --- Derivatives -----------------------------------------------------------------------------
  Eigen::MatrixXd dtau_dq;     // nv x nv: ∂τ/∂q (compute_rnea_derivatives, static torque)
  Eigen::MatrixXd dtau_dv;     // nv x nv: ∂τ/∂v
  Eigen::MatrixXd ddq_dq;      // nv x nv: ∂q̈/∂q (compute_aba_derivatives)
  Eigen::MatrixXd ddq_dv;      // nv x nv: ∂q̈/∂v; ∂q̈/∂τ is Minv
  Eigen::MatrixXd ddq_dforce;  // nv x 6: ∂q̈/∂λ = M⁻¹ Jᵀ (eq. 22), λ in the force's frame

  // --- Workspace (internal to the algorithms; sized by the constructor) -----------------------
  std::vector<Motion> oa_gf;   // ov-space accelerations including the gravity offset
  std::vector<Matrix6> oYcrb;  // world composite inertia of each subtree
  std::vector<Matrix6> oYb;    // world inertia of each body alone (aba, for the derivatives)
  std::vector<Matrix6> oB;     // world composite "velocity variation" matrices (derivatives)
  std::vector<Force> of;       // world force transmitted by each joint
  std::vector<Force> pA;       // ABA bias forces
  std::vector<Matrix6> IA;     // ABA articulated inertias
  Matrix6X U;                  // ABA: IA_i S_i
  Eigen::VectorXd Dinv;        // ABA: 1 / (S_iᵀ IA_i S_i)
  Eigen::VectorXd u;           // ABA: τ_i - S_iᵀ pA_i
  Matrix6X psi;                // derivatives: ov_parent × S_i
  Matrix6X phi;                // derivatives: a_parent × S_i - psi_i × ov_parent
  std::vector<Matrix6X> Fcrb;  // Minv: per-joint force sets (6 x nv)
  Matrix6X dF;                 // derivatives: column set for the upper triangle
  Matrix6X dFv;
  Eigen::LLT<Eigen::MatrixXd> llt;  // factor of M used by compute_aba_derivatives
  Eigen::MatrixXd tmp_nv;           // nv x nv scratch
};

}  // namespace ffmpc::multibody
