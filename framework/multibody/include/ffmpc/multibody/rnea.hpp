#pragma once
// Recursive Newton-Euler: τ = M(q) a + C(q, v) v + g(q) - J(q)ᵀ λ. Rigid-body terms only (URDF
// damping and friction are not included).

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

// data.tau; also fills data.oMi, data.ov and data.J (world joint Jacobians), and data.oa (the
// accelerations at a, without gravity): the kinematics of (q, v, a), as forward_kinematics.
// nonlinear_effects leaves those of (q, v, 0).
const Eigen::VectorXd& rnea(const Model& model, Data& data, const ConstVectorRef& q,
                            const ConstVectorRef& v, const ConstVectorRef& a);
// With an external force (λ) at a frame: τ = RNEA(q, v, a) - J_frameᵀ λ.
const Eigen::VectorXd& rnea(const Model& model, Data& data, const ConstVectorRef& q,
                            const ConstVectorRef& v, const ConstVectorRef& a,
                            const ExternalForce& force);
// data.g = g(q).
const Eigen::VectorXd& compute_generalized_gravity(const Model& model, Data& data,
                                                   const ConstVectorRef& q);
// data.nle = h(q, v) = C(q, v) v + g(q).
const Eigen::VectorXd& nonlinear_effects(const Model& model, Data& data, const ConstVectorRef& q,
                                         const ConstVectorRef& v);

}  // namespace ffmpc::multibody
