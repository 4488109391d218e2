#include "ffmpc/multibody/rnea_derivatives.hpp"

#include <cassert>

#include "joint_ops.hpp"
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
void rnea_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                      const ConstVectorRef* v, const ConstVectorRef* a, const ExternalForce* force,
                      bool kinematics_done) {
  assert(static_cast<std::size_t>(q.size()) == model.nq);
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
      psi = cross_motion(v_p, s);
      data.phi.col(ck) = cross_motion(a_p, s) - cross_motion(psi, v_p);
    } else {
      data.phi.col(ck) = cross_motion(a_p, s);
    }
    data.psi.col(ck) = psi;
    data.dJ.col(ck) = psi;  // v_k × S_k = v_λ(k) × S_k
    data.oa_gf[k] = a_p + psi * vk;
    if (a != nullptr) data.oa_gf[k] += s * (*a)[ck];
    data.oa[k] = data.oa_gf[k] - data.oa_gf[0];

    // World inertia: mass m, centre c, rotational inertia C about the world origin.
    const Inertia& yl = model.inertias[k];
    const double m = yl.mass;
    const SE3& o = data.oMi[k];
    const Vector3 c = o.rotation * yl.lever + o.translation;
    const Matrix3 Cx = skew(c);
    const Matrix3 Ic = o.rotation * yl.rotational * o.rotation.transpose();
    const Matrix3 C = Ic - m * Cx * Cx;
    Matrix6& Y = data.oYcrb[k];
    Y.topLeftCorner<3, 3>() = m * Matrix3::Identity();
    Y.topRightCorner<3, 3>() = -m * Cx;
    Y.bottomLeftCorner<3, 3>() = m * Cx;
    Y.bottomRightCorner<3, 3>() = C;
    data.of[k] = Y * data.oa_gf[k];
    Matrix6& B = data.oB[k];
    if (v != nullptr) {
      const Motion& vm = data.ov[k];
      const Force h = Y * vm;
      data.of[k] += cross_force(vm, h);
      // B = v×* Y - Y v× + (ψ ↦ ψ ×* h), by 3x3 blocks (the lower-left block vanishes).
      const Vector3 vl = vm.head<3>();
      const Vector3 w = vm.tail<3>();
      const Matrix3 W = skew(w);
      const Matrix3 VL = skew(vl);
      B.topLeftCorner<3, 3>().setZero();
      B.bottomLeftCorner<3, 3>().setZero();
      B.topRightCorner<3, 3>() = -2.0 * skew(h.head<3>());
      B.bottomRightCorner<3, 3>() =
          -m * (VL * Cx + Cx * VL) + W * C - C * W - skew(Vector3(h.tail<3>()));
    } else {
      B.setZero();
    }
  }
  std::size_t contact = 0;
  if (force != nullptr) {
    contact = model.frames[force->frame.value].parent.value;
    data.of[contact] -= world_wrench(model, data, force->frame, force->reference, force->wrench);
  }

  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const Motion s = data.J.col(ci);
    data.tau[ci] = s.dot(data.of[i]);
    const Force r1 = data.oYcrb[i] * s;
    const Force r2 = data.oB[i].transpose() * s;
    if (model.is_chain) {
      // Ancestors are joints 1..i: dense row blocks.
      const Eigen::Index w = ci + 1;
      data.dtau_dq.row(ci).head(w).noalias() =
          r1.transpose() * data.phi.leftCols(w) + r2.transpose() * data.psi.leftCols(w);
      data.dtau_dv.row(ci).head(w).noalias() =
          (2.0 * r1).transpose() * data.psi.leftCols(w) + r2.transpose() * data.J.leftCols(w);
      data.M.row(ci).head(w).noalias() = r1.transpose() * data.J.leftCols(w);
      data.M.col(ci).head(w) = data.M.row(ci).head(w).transpose();
    } else {
      for (std::size_t k = i; k > 0; k = model.joints[k].parent.value) {
        const auto ck = static_cast<Eigen::Index>(k - 1);
        data.dtau_dq(ci, ck) = r1.dot(data.phi.col(ck)) + r2.dot(data.psi.col(ck));
        data.dtau_dv(ci, ck) = 2.0 * r1.dot(data.psi.col(ck)) + r2.dot(data.J.col(ck));
        data.M(ci, ck) = data.M(ck, ci) = r1.dot(data.J.col(ck));
      }
    }
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) {
      const Force Di = cross_force(s, data.of[i]) + data.oYcrb[i] * data.phi.col(ci) +
                       data.oB[i] * data.psi.col(ci);
      const Force Ei = 2.0 * (data.oYcrb[i] * data.psi.col(ci)) + data.oB[i] * s;
      if (model.is_chain) {
        data.dtau_dq.col(ci).head(ci).noalias() = data.J.leftCols(ci).transpose() * Di;
        data.dtau_dv.col(ci).head(ci).noalias() = data.J.leftCols(ci).transpose() * Ei;
      } else {
        for (std::size_t k = p; k > 0; k = model.joints[k].parent.value) {
          const auto ck = static_cast<Eigen::Index>(k - 1);
          data.dtau_dq(ck, ci) = data.J.col(ck).dot(Di);
          data.dtau_dv(ck, ci) = data.J.col(ck).dot(Ei);
        }
      }
      data.oYcrb[p] += data.oYcrb[i];
      data.oB[p] += data.oB[i];
      data.of[p] += data.of[i];
    }
  }

  if (force != nullptr && force->reference == ReferenceFrame::local_world_aligned) {
    const Frame& fr = model.frames[force->frame.value];
    const Vector3 pos = data.oMi[fr.parent.value].act_point(fr.placement.translation);
    const Vector3 f = force->wrench.head<3>();
    const Vector3 t = force->wrench.tail<3>();
    for (std::size_t k = contact; k > 0; k = model.joints[k].parent.value) {
      const auto ck = static_cast<Eigen::Index>(k - 1);
      const Vector3 wk = data.J.col(ck).tail<3>();
      Force e;
      e.head<3>() = wk.cross(f);
      e.tail<3>() = wk.cross(t) + pos.cross(e.head<3>());
      for (std::size_t i = contact; i > 0; i = model.joints[i].parent.value) {
        const auto ci = static_cast<Eigen::Index>(i - 1);
        data.dtau_dq(ci, ck) += data.J.col(ci).dot(e);
      }
    }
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
