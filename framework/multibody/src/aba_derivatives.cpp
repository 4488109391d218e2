#include "ffmpc/multibody/aba_derivatives.hpp"

#include "ffmpc/multibody/jacobian.hpp"
#include "rnea_impl.hpp"

namespace ffmpc::multibody {
namespace {

// ∂q̈/∂x = -M⁻¹ ∂τ_RNEA(q, v, q̈)/∂x, with M from the same recursion.
void aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                     const ConstVectorRef& v, const ConstVectorRef& tau,
                     const ExternalForce* force) {
  detail::aba_into(model, data, q, v, tau, force);
  const ConstVectorRef ddq(data.ddq);
  detail::rnea_derivatives(model, data, q, &v, &ddq, force, true);
  data.llt.compute(data.M);
  data.Minv.setIdentity();
  data.llt.solveInPlace(data.Minv);
  data.ddq_dq.noalias() = -data.Minv * data.dtau_dq;
  data.ddq_dv.noalias() = -data.Minv * data.dtau_dv;
  if (force != nullptr) {
    // Eq. (22): ∂q̈/∂λ = M⁻¹ Jᵀ with J the frame Jacobian in the force's frame.
    frame_jacobian(model, data, force->frame, force->reference, data.dF);
    data.ddq_dforce.noalias() = data.Minv * data.dF.transpose();
  }
}

}  // namespace

void compute_aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                             const ConstVectorRef& v, const ConstVectorRef& tau) {
  aba_derivatives(model, data, q, v, tau, nullptr);
}

void compute_aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                             const ConstVectorRef& v, const ConstVectorRef& tau,
                             const ExternalForce& force) {
  aba_derivatives(model, data, q, v, tau, &force);
}

}  // namespace ffmpc::multibody
