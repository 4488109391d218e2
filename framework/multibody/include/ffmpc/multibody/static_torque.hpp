#pragma once
// Static torque under a contact force (eq. 25.3): τ_g(q, λ) = g(q) - J(q)ᵀ λ.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

// data.tau = τ_g(q, λ).
const Eigen::VectorXd& static_torque(const Model& model, Data& data, const ConstVectorRef& q,
                                     const ExternalForce& force);
// data.tau = τ_g, data.dtau_dq = ∂τ_g/∂q (with λ held fixed in force.reference, so the
// LOCAL_WORLD_ALIGNED case includes the rotation of λ into the body); ∂τ_g/∂λ = -J_frameᵀ
// (frame_jacobian in force.reference).
void compute_static_torque_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                       const ExternalForce& force);

}  // namespace ffmpc::multibody
