#pragma once
// Inline kernels of the RNEA-derivative recursion shared by compute_rnea_derivatives and the
// fused compute_aba_derivatives (internal header). See rnea_derivatives.cpp for the derivation.

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/external_force.hpp"
#include "ffmpc/multibody/model.hpp"
#include "joint_ops.hpp"

namespace ffmpc::multibody::detail {

// cross_motion and cross_force, forced inline in the hot loops (g++ 12 keeps the header's
// versions out of line there).
[[gnu::always_inline]] inline Motion xm(const Motion& v, const Motion& m) {
  Motion r;
  r.head<3>() = v.tail<3>().cross(m.head<3>()) + v.head<3>().cross(m.tail<3>());
  r.tail<3>() = v.tail<3>().cross(m.tail<3>());
  return r;
}
[[gnu::always_inline]] inline Force xf(const Motion& v, const Force& f) {
  Force r;
  r.head<3>() = v.tail<3>().cross(f.head<3>());
  r.tail<3>() = v.tail<3>().cross(f.tail<3>()) + v.head<3>().cross(f.head<3>());
  return r;
}

// Rotational inertia about the world origin and lever of body i in the world frame, and its 6x6
// spatial inertia Y (world frame). Uses [c]×[c]× = c cᵀ - (cᵀc) I.
struct WorldInertia {
  double m;
  Vector3 c;  // centre of mass
  Matrix3 C;  // rotational inertia about the world origin
};

[[gnu::always_inline]] inline WorldInertia world_inertia(const Inertia& local, const SE3& oMi,
                                                         Matrix6& Y) {
  WorldInertia w;
  w.m = local.mass;
  w.c.noalias() = oMi.rotation * local.lever;
  w.c += oMi.translation;
  Matrix3 RI;
  RI.noalias() = oMi.rotation * local.rotational;
  w.C.noalias() = RI * oMi.rotation.transpose();
  const double cc = w.c.squaredNorm();
  w.C.noalias() -= w.m * (w.c * w.c.transpose());
  w.C.diagonal().array() += w.m * cc;
  const Vector3 mc = w.m * w.c;
  Y.topLeftCorner<3, 3>() = w.m * Matrix3::Identity();
  Y.topRightCorner<3, 3>() = -skew(mc);
  Y.bottomLeftCorner<3, 3>() = skew(mc);
  Y.bottomRightCorner<3, 3>() = w.C;
  return w;
}

// The right half of B (its left half vanishes): B ψ = B.rightCols<3>() ψ_ω, with
// B = v×* Y - Y v× + (ψ ↦ ψ ×* h), h = Y v:
//   top-right    = -2 [h_l]×,
//   bottom-right = -m ([v_l]×[c]× + [c]×[v_l]×) + [ω]× C - C [ω]× - [h_ω]×,
// and [a]×[b]× + [b]×[a]× = a bᵀ + b aᵀ - 2 (aᵀb) I. Only the first moment mc = m c of the body
// and C enter, so B can also be formed from the 6x6 Y alone (b_right_half_of).
[[gnu::always_inline]] inline void b_right_half(const Vector3& mc, const Matrix3& C,
                                                const Motion& v, const Force& h, Matrix6& B) {
  const Vector3 vl = v.head<3>();
  const Vector3 om = v.tail<3>();
  const Vector3 hl = h.head<3>();
  const Vector3 ha = h.tail<3>();
  // top-right: -2 [h_l]×.
  B(0, 3) = 0.0;
  B(1, 4) = 0.0;
  B(2, 5) = 0.0;
  B(0, 4) = 2.0 * hl.z();
  B(0, 5) = -2.0 * hl.y();
  B(1, 3) = -2.0 * hl.z();
  B(1, 5) = 2.0 * hl.x();
  B(2, 3) = 2.0 * hl.y();
  B(2, 4) = -2.0 * hl.x();
  // bottom-right: WC + WCᵀ - (vl (mc)ᵀ + mc vlᵀ) + 2 (vl·mc) I - [h_ω]×, WC = [ω]× C.
  Matrix3 WC;
  for (int j = 0; j < 3; ++j) WC.col(j) = om.cross(C.col(j));
  const double d = 2.0 * vl.dot(mc);
  for (int j = 0; j < 3; ++j) {
    for (int r = 0; r < 3; ++r) {
      B(3 + r, 3 + j) = WC(r, j) + WC(j, r) - vl[r] * mc[j] - mc[r] * vl[j];
    }
    B(3 + j, 3 + j) += d;
  }
  B(3, 4) += ha.z();
  B(3, 5) -= ha.y();
  B(4, 3) -= ha.z();
  B(4, 5) += ha.x();
  B(5, 3) += ha.y();
  B(5, 4) -= ha.x();
}

[[gnu::always_inline]] inline void b_right_half(const WorldInertia& w, const Motion& v,
                                                const Force& h, Matrix6& B) {
  b_right_half(Vector3(w.m * w.c), w.C, v, h, B);
}

// The same from a world spatial inertia Y = [m I, -[mc]×; [mc]×, C] (world_inertia's layout).
[[gnu::always_inline]] inline void b_right_half_of(const Matrix6& Y, const Motion& v,
                                                   const Force& h, Matrix6& B) {
  const Vector3 mc(Y(5, 1), Y(3, 2), Y(4, 0));  // the lower-left block is [mc]×
  b_right_half(mc, Y.bottomRightCorner<3, 3>(), v, h, B);
}

// Backward pass of the RNEA derivatives: data.oYcrb[i] holds body i's world inertia, the right
// half of data.oB[i] its B, data.of[i] its world force (external force already subtracted),
// data.J, data.psi, data.phi the columns of the forward pass. Fills dtau_dq, dtau_dv (and M and
// tau when with_m) and accumulates the composites. Entries of unrelated branches are not written.
[[gnu::flatten]] inline void rnea_derivatives_backward(const Model& model, Data& data,
                                                       bool with_m) {
  const std::size_t n = model.njoints();
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const Motion s = data.J.col(ci);
    const Matrix6& Y = data.oYcrb[i];
    const Matrix6& B = data.oB[i];
    const Force r1 = Y * s;
    const Force r2x = 2.0 * r1;
    const Vector3 r2 = B.rightCols<3>().transpose() * s;  // Bᵀ s (its head vanishes)
    if (with_m) data.tau[ci] = s.dot(data.of[i]);
    for (std::size_t k = i; k > 0; k = model.joints[k].parent.value) {
      const auto ck = static_cast<Eigen::Index>(k - 1);
      data.dtau_dq(ci, ck) = r1.dot(data.phi.col(ck)) + r2.dot(data.psi.col(ck).tail<3>());
      data.dtau_dv(ci, ck) = r2x.dot(data.psi.col(ck)) + r2.dot(data.J.col(ck).tail<3>());
      if (with_m) data.M(ci, ck) = data.M(ck, ci) = r1.dot(data.J.col(ck));
    }
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) {
      const Motion psi = data.psi.col(ci);
      Force Di = xf(s, data.of[i]);
      Di.noalias() += Y * data.phi.col(ci);
      Di.noalias() += B.rightCols<3>() * psi.tail<3>();
      Force Ei = Y * (2.0 * psi);
      Ei.noalias() += B.rightCols<3>() * s.tail<3>();
      for (std::size_t k = p; k > 0; k = model.joints[k].parent.value) {
        const auto ck = static_cast<Eigen::Index>(k - 1);
        data.dtau_dq(ck, ci) = data.J.col(ck).dot(Di);
        data.dtau_dv(ck, ci) = data.J.col(ck).dot(Ei);
      }
      data.oYcrb[p] += Y;
      data.oB[p].rightCols<3>() += B.rightCols<3>();
      data.of[p] += data.of[i];
    }
  }
}

// A force held fixed in LOCAL_WORLD_ALIGNED does not turn with the body: it adds
// S_iᵀ X_p* [ω_k × λ] to ∂τ_i/∂q_k for i, k ⪯ the contact body.
inline void add_lwa_force_term(const Model& model, Data& data, const ExternalForce& force) {
  const Frame& fr = model.frames[force.frame.value];
  const std::size_t contact = fr.parent.value;
  const Vector3 pos = data.oMi[contact].act_point(fr.placement.translation);
  const Vector3 f = force.wrench.head<3>();
  const Vector3 t = force.wrench.tail<3>();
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

}  // namespace ffmpc::multibody::detail
