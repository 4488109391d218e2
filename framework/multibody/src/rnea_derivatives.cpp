#include "ffmpc/multibody/rnea_derivatives.hpp"

#include <cassert>

#include "joint_ops.hpp"
#include "rnea_derivatives_impl.hpp"
#include "rnea_impl.hpp"

namespace ffmpc::multibody {

namespace detail {

// Derivatives of RNEA in the world frame (after Carpentier & Mansard, RSS 2018), derived as
// follows. F_i = Σ_{m ⪰ i} f_m is the force through joint i and τ_i = S_iᵀ F_i. A change of q_k
// moves the subtree of k rigidly with the twist S_k, plus terms that depend on k only:
//   ∂v_m/∂q_k = S_k × v_m + ψ_k,            ψ_k = v_λ(k) × S_k,
//   ∂a_m/∂q_k = S_k × a_m + φ_k + ψ_k × v_m,  φ_k = a_λ(k) × S_k - ψ_k × v_λ(k),
// so ∂f_m/∂q_k = S_k ×* f_m + Y_m φ_k + B_m ψ_k with B_m ψ = Y_m (ψ × v_m) + ψ ×* (Y_m v_m)
// + v_m ×* (Y_m ψ). Summing over the subtree with the composite Ycrb_i and Bcrb_i and using
// (S_k × S_i)·F + S_i·(S_k ×* F) = 0:
//   k ⪯ i: ∂τ_i/∂q_k = S_iᵀ (Ycrb_i φ_k + Bcrb_i ψ_k),   ∂τ_i/∂v_k = S_iᵀ (2 Ycrb_i ψ_k + Bcrb_i
//   S_k) k ≻ i: ∂τ_i/∂q_k = S_iᵀ (S_k ×* F_k + Ycrb_k φ_k + Bcrb_k ψ_k),
//          ∂τ_i/∂v_k = S_iᵀ (2 Ycrb_k ψ_k + Bcrb_k S_k),
// and ∂τ_i/∂a_k = S_iᵀ Ycrb_max(i,k) S_k = M. A force held fixed in LOCAL_WORLD_ALIGNED does not
// turn with the body: it adds S_iᵀ X_p* [ω_k × λ] for i, k ⪯ the contact body.
// Flattened as compute_aba_derivatives (g++ leaves the fixed-size Eigen kernels out of line).
[[gnu::flatten]] void rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                       const ConstVectorRef* v, const ConstVectorRef* a,
                                       const ExternalForce* force, bool kinematics_done) {
  assert(q.size() == model.nq);
  const std::size_t n = model.njoints();
  if (!model.is_chain) {
    data.dtau_dq.setZero();  // entries of unrelated branches stay zero
    data.dtau_dv.setZero();
    data.M.setZero();
  }
  data.oa_gf[0].head<3>() = -model.gravity;
  data.oa_gf[0].tail<3>().setZero();
  for (std::size_t k = 1; k < n; ++k) {
    const auto ck = static_cast<Eigen::Index>(k - 1);
    if (!kinematics_done) {
      joint_placement(model, data, k, q[k - 1]);
      data.J.col(ck) = world_motion_subspace(model, data, k);
    }
    const Motion s = data.J.col(ck);
    const std::size_t p = model.joints[k].parent.value;
    const Motion& a_p = data.oa_gf[p];
    const double vk = v != nullptr ? (*v)[ck] : 0.0;
    Motion psi = Motion::Zero();
    if (v != nullptr) {
      const Motion& v_p = data.ov[p];
      if (!kinematics_done) data.ov[k] = v_p + s * vk;
      psi = xm(v_p, s);
      data.phi.col(ck) = xm(a_p, s) - xm(psi, v_p);
    } else {
      data.phi.col(ck) = xm(a_p, s);
    }
    data.psi.col(ck) = psi;
    data.dJ.col(ck) = psi;  // v_k × S_k = v_λ(k) × S_k
    data.oa_gf[k] = a_p + psi * vk;
    if (a != nullptr) data.oa_gf[k] += s * (*a)[ck];
    data.oa[k] = data.oa_gf[k] - data.oa_gf[0];

    Matrix6& Y = data.oYcrb[k];
    const WorldInertia w = world_inertia(model.inertias[k], data.oMi[k], Y);
    data.of[k].noalias() = Y * data.oa_gf[k];
    Matrix6& B = data.oB[k];
    if (v != nullptr) {
      const Motion& vm = data.ov[k];
      const Force h = Y * vm;
      data.of[k] += xf(vm, h);
      b_right_half(w, vm, h, B);
    } else {
      B.rightCols<3>().setZero();
    }
  }
  if (force != nullptr) {
    const std::size_t contact = model.frames[force->frame.value].parent.value;
    data.of[contact] -= world_wrench(model, data, force->frame, force->reference, force->wrench);
  }
  rnea_derivatives_backward(model, data, true);
  if (force != nullptr && force->reference == ReferenceFrame::local_world_aligned) {
    add_lwa_force_term(model, data, *force);
  }
}

}  // namespace detail

void compute_rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                              const ConstVectorRef& v, const ConstVectorRef& a) {
  detail::rnea_derivatives(model, data, q, &v, &a, nullptr, false);
}

void compute_rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                              const ConstVectorRef& v, const ConstVectorRef& a,
                              const ExternalForce& force) {
  detail::rnea_derivatives(model, data, q, &v, &a, &force, false);
}

}  // namespace ffmpc::multibody
