#pragma once
// Articulated-body algorithm (forward dynamics): data.ddq = M⁻¹ (τ + Jᵀλ - h(q, v)).
// Also leaves the kinematics of (q, v, q̈) in data (oMi, ov, oa, as forward_kinematics with
// a = q̈) and the joint Jacobians data.J: frame quantities can be read without another pass.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

const Eigen::VectorXd& aba(const Model& model, Data& data, const ConstVectorRef& q,
                           const ConstVectorRef& v, const ConstVectorRef& tau);
// With an external force λ at a frame (given in LOCAL or LOCAL_WORLD_ALIGNED).
const Eigen::VectorXd& aba(const Model& model, Data& data, const ConstVectorRef& q,
                           const ConstVectorRef& v, const ConstVectorRef& tau,
                           const ExternalForce& force);

}  // namespace ffmpc::multibody
