#pragma once
// Analytic derivatives of forward dynamics q̈ = ABA(q, v, τ[, λ]): data.ddq, data.ddq_dq,
// data.ddq_dv, ∂q̈/∂τ = data.Minv, and with a force ∂q̈/∂λ = data.ddq_dforce = M⁻¹ Jᵀ (eq. 22,
// J the frame Jacobian in force.reference). Through ∂q̈/∂x = -M⁻¹ ∂τ_RNEA/∂x at (q, v, q̈), with
// M⁻¹ from the same ABA recursion (M itself is not formed: data.M is left untouched).
// Also fills data.dtau_dq/dv (of that RNEA), data.oMi, data.ov, data.oa (at q̈), data.J, data.dJ.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

void compute_aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                             const ConstVectorRef& v, const ConstVectorRef& tau);
// λ held fixed in force.reference while q varies (LOCAL_WORLD_ALIGNED includes the q-derivative
// of the Jᵀλ term from the rotation of λ into the body: eq. 18-20 erratum).
void compute_aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                             const ConstVectorRef& v, const ConstVectorRef& tau,
                             const ExternalForce& force);

// The same outputs from the aba(model, data, q, v, τ[, force]) that ran last on `data`, at the
// point where the derivatives are wanted (the Dynamics contract of ocp/dynamics.hpp: calc_diff
// follows calc at the same (x, u)): it reuses that pass's kinematics, body inertias, articulated
// factors and q̈ instead of running the articulated-body recursion again. Precondition, not
// checked: no other algorithm wrote to `data` since that aba, and `force` is the one it was given
// (without a force here after an aba with one, or the reverse, the result is wrong). Calling it
// again without a new aba gives the same result.
void compute_aba_derivatives_after_aba(const Model& model, Data& data);
void compute_aba_derivatives_after_aba(const Model& model, Data& data, const ExternalForce& force);

}  // namespace ffmpc::multibody
