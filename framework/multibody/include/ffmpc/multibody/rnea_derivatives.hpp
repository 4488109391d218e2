#pragma once
// Analytic derivatives of RNEA (Carpentier & Mansard, RSS 2018), in the world frame:
// data.tau, data.dtau_dq, data.dtau_dv, and ∂τ/∂a = data.M (both triangles). Also fills
// data.oMi, data.ov, data.oa, data.J like forward_kinematics + compute_joint_jacobians.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

void compute_rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                              const ConstVectorRef& v, const ConstVectorRef& a);
// τ = RNEA(q, v, a) - Jᵀλ with λ held fixed in force.reference while q varies.
void compute_rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                              const ConstVectorRef& v, const ConstVectorRef& a,
                              const ExternalForce& force);

}  // namespace ffmpc::multibody
