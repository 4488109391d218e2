#include "ffmpc/multibody/aba_derivatives.hpp"

#include <cassert>

#include "ffmpc/multibody/jacobian.hpp"
#include "joint_ops.hpp"
#include "rnea_derivatives_impl.hpp"

namespace ffmpc::multibody {
namespace {

// out = -A B for small square matrices (nv x nv): column by column as a sum of A's columns, which
// the compiler vectorises; at these sizes GEMM's packing costs more than the product.
void neg_product(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out) {
  const Eigen::Index n = A.rows();
  const double* a = A.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    double* o = out.data() + j * n;
    const double* b = B.data() + j * n;
    for (Eigen::Index i = 0; i < n; ++i) o[i] = -a[i] * b[0];
    for (Eigen::Index k = 1; k < n; ++k) {
      const double bk = b[k];
      const double* ak = a + k * n;
      for (Eigen::Index i = 0; i < n; ++i) o[i] -= ak[i] * bk;
    }
  }
}

// data.ddq_dforce = M⁻¹ dFᵀ (nv x 6), column by column as a sum of M⁻¹'s columns (the dynamic
// product of these small operands went through Eigen's coefficient-based path).
void minv_times_jacobian_transpose(Data& data) {
  const Eigen::Index n = data.Minv.rows();
  const double* m = data.Minv.data();
  for (Eigen::Index a = 0; a < 6; ++a) {
    double* o = data.ddq_dforce.data() + a * n;
    for (Eigen::Index i = 0; i < n; ++i) o[i] = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const double jk = data.dF(a, k);
      const double* mk = m + k * n;
      for (Eigen::Index i = 0; i < n; ++i) o[i] += mk[i] * jk;
    }
  }
}

// The forward half of the M⁻¹ recursion for joint i (parent p, axis s), once the backward half
// left row ci's upper part in data.Minv: subtract the parent's propagated rows through U_i and
// D_i⁻¹, then propagate S_i times the row to the children (data.Fcrb as scratch).
inline void minv_forward_row(Data& data, std::size_t i, std::size_t p, const Motion& s) {
  const auto ci = static_cast<Eigen::Index>(i - 1);
  const Eigen::Index w = data.Minv.cols() - ci;
  auto row = data.Minv.row(ci).segment(ci, w);
  auto P = data.Fcrb[i].middleCols(ci, w);
  if (p > 0) {
    const auto Pp = data.Fcrb[p].middleCols(ci, w);
    row.noalias() -= data.Dinv[ci] * (data.U.col(ci).transpose() * Pp);
    P.noalias() = s * row;
    P += Pp;
  } else {
    P.noalias() = s * row;
  }
}

// The recursion fills M⁻¹'s upper triangle: mirror it into the lower one.
inline void mirror_minv(Data& data) {
  const Eigen::Index nv = data.Minv.rows();
  for (Eigen::Index r = 1; r < nv; ++r) {
    for (Eigen::Index c = 0; c < r; ++c) data.Minv(r, c) = data.Minv(c, r);
  }
}

// 4. RNEA derivatives at (q, v, q̈) and the products with M⁻¹, once sweeps 1-3 (below) left
// the body quantities, forces, columns ψ, φ and M⁻¹ in data.
void finish_derivatives(const Model& model, Data& data, const ExternalForce* force) {
  if (!model.is_chain) {
    data.dtau_dq.setZero();  // entries of unrelated branches stay zero
    data.dtau_dv.setZero();
  }
  detail::rnea_derivatives_backward(model, data, false);
  if (force != nullptr && force->reference == ReferenceFrame::local_world_aligned) {
    detail::add_lwa_force_term(model, data, *force);
  }

  neg_product(data.Minv, data.dtau_dq, data.ddq_dq);
  neg_product(data.Minv, data.dtau_dv, data.ddq_dv);
  if (force != nullptr) {
    // Eq. (22): ∂q̈/∂λ = M⁻¹ Jᵀ with J the frame Jacobian in the force's frame.
    frame_jacobian(model, data, force->frame, force->reference, data.dF);
    minv_times_jacobian_transpose(data);
  }
}

// ∂q̈/∂x = -M⁻¹ ∂τ_RNEA(q, v, q̈)/∂x (Carpentier & Mansard 2018), in four sweeps that share the
// kinematics and the body inertias (after Pinocchio's computeABADerivatives):
//  1. forward: placements, S_i, twists, each body's world inertia Y_i, its momentum h_i = Y_i v_i
//     and B_i (for the derivatives), the bias forces v_i ×* h_i;
//  2. backward: the ABA articulated inertias and bias forces, and the backward half of the
//     M⁻¹ recursion (the ABA run on all unit torques at once, as compute_minverse);
//  3. forward: q̈, the accelerations, the forward half of M⁻¹, the RNEA forces at (q, v, q̈) and
//     the derivative columns ψ_k, φ_k;
//  4. backward: the RNEA-derivative rows and columns with the composites Ycrb, B (no M: it is
//     not needed, M⁻¹ is already there).
// Flattened: g++ otherwise leaves the small fixed-size Eigen kernels out of line in this long
// function.
[[gnu::flatten]] void aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                      const ConstVectorRef& v, const ConstVectorRef& tau,
                                      const ExternalForce* force) {
  assert(static_cast<std::size_t>(q.size()) == model.nq);
  assert(static_cast<std::size_t>(v.size()) == model.nv);
  assert(static_cast<std::size_t>(tau.size()) == model.nv);
  const std::size_t n = model.njoints();

  // 1. Kinematics and body quantities.
  for (std::size_t i = 1; i < n; ++i) {
    detail::joint_placement(model, data, i, q[i - 1]);
    const Motion s = detail::world_motion_subspace(model, data, i);
    const auto ci = static_cast<Eigen::Index>(i - 1);
    data.J.col(ci) = s;
    const std::size_t p = model.joints[i].parent.value;
    const Motion& vp = data.ov[p];
    data.ov[i] = vp + s * v[ci];
    const Motion psi = detail::xm(vp, s);  // = v_i × S_i
    data.psi.col(ci) = psi;
    data.dJ.col(ci) = psi;
    Matrix6& Y = data.oYcrb[i];
    const detail::WorldInertia w = detail::world_inertia(model.inertias[i], data.oMi[i], Y);
    data.IA[i] = Y;
    const Force h = Y * data.ov[i];
    data.pA[i] = detail::xf(data.ov[i], h);
    data.of[i] = data.pA[i];
    detail::b_right_half(w, data.ov[i], h, data.oB[i]);
  }
  std::size_t contact = 0;
  if (force != nullptr) {
    contact = model.frames[force->frame.value].parent.value;
    const Force fw =
        detail::world_wrench(model, data, force->frame, force->reference, force->wrench);
    data.pA[contact] -= fw;
    data.of[contact] -= fw;
  }

  // 2. ABA backward pass with the backward half of M⁻¹ (data.dF: the unit-torque force sets).
  data.Minv.setZero();
  data.dF.setZero();
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const Eigen::Index w = static_cast<Eigen::Index>(model.subtree_end[i] - i);
    const auto s = data.J.col(ci);
    data.U.col(ci).noalias() = data.IA[i] * s;
    const double dinv = 1.0 / s.dot(data.U.col(ci));
    data.Dinv[ci] = dinv;
    data.u[ci] = tau[ci] - s.dot(data.pA[i]);
    auto row = data.Minv.row(ci).segment(ci, w);
    row.noalias() = -dinv * (s.transpose() * data.dF.middleCols(ci, w));
    data.Minv(ci, ci) += dinv;
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) {
      const Vector6 U = data.U.col(ci);
      data.dF.middleCols(ci, w).noalias() += U * row;
      Matrix6& Ia = data.IA[i];
      Ia.noalias() -= (dinv * U) * U.transpose();
      const Motion c = data.psi.col(ci) * v[ci];  // bias acceleration v_i × S_i q̇_i
      data.pA[p] += data.pA[i];
      data.pA[p].noalias() += Ia * c;
      data.pA[p] += U * (dinv * data.u[ci]);
      data.IA[p] += Ia;
    }
  }

  // 3. Forward: q̈, accelerations, M⁻¹'s forward half, RNEA forces and derivative columns.
  data.oa_gf[0].head<3>() = -model.gravity;
  data.oa_gf[0].tail<3>().setZero();
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const std::size_t p = model.joints[i].parent.value;
    const Motion s = data.J.col(ci);
    const Motion psi = data.psi.col(ci);
    const Motion& ap = data.oa_gf[p];
    data.phi.col(ci) = detail::xm(ap, s) - detail::xm(psi, data.ov[p]);
    Motion ai = ap + psi * v[ci];
    const double ddq = data.Dinv[ci] * (data.u[ci] - data.U.col(ci).dot(ai));
    data.ddq[ci] = ddq;
    ai += s * ddq;
    data.oa_gf[i] = ai;
    data.oa[i] = ai - data.oa_gf[0];
    data.of[i].noalias() += data.oYcrb[i] * ai;

    minv_forward_row(data, i, p, s);
  }
  mirror_minv(data);

  finish_derivatives(model, data, force);
}

// Sweeps 1-3 from the results of aba(q, v, τ[, force]) on `data` (its placements, S_i, twists,
// ψ_i, body inertias Y_i, articulated factors U_i, D_i⁻¹, q̈ and accelerations): only what
// aba does not leave behind is formed here, the body momenta and B_i, the RNEA forces, φ_i and
// M⁻¹ (whose recursion needs only U_i and D_i⁻¹, not the articulated inertias themselves).
[[gnu::flatten]] void aba_derivatives_after_aba(const Model& model, Data& data,
                                                const ExternalForce* force) {
  const std::size_t n = model.njoints();

  // 1. Body quantities on aba's kinematics.
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    data.dJ.col(ci) = data.psi.col(ci);
    const Matrix6& Y = data.oYb[i];
    data.oYcrb[i] = Y;
    const Force h = Y * data.ov[i];
    data.of[i] = detail::xf(data.ov[i], h);
    detail::b_right_half_of(Y, data.ov[i], h, data.oB[i]);
  }
  if (force != nullptr) {
    const std::size_t contact = model.frames[force->frame.value].parent.value;
    data.of[contact] -=
        detail::world_wrench(model, data, force->frame, force->reference, force->wrench);
  }

  // 2. The backward half of M⁻¹ with aba's U_i and D_i⁻¹.
  data.Minv.setZero();
  data.dF.setZero();
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const Eigen::Index w = static_cast<Eigen::Index>(model.subtree_end[i] - i);
    const auto s = data.J.col(ci);
    const double dinv = data.Dinv[ci];
    auto row = data.Minv.row(ci).segment(ci, w);
    row.noalias() = -dinv * (s.transpose() * data.dF.middleCols(ci, w));
    data.Minv(ci, ci) += dinv;
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) data.dF.middleCols(ci, w).noalias() += data.U.col(ci) * row;
  }

  // 3. Forward: φ_i, the RNEA forces at aba's accelerations, the forward half of M⁻¹.
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const std::size_t p = model.joints[i].parent.value;
    const Motion s = data.J.col(ci);
    const Motion psi = data.psi.col(ci);
    data.phi.col(ci) = detail::xm(data.oa_gf[p], s) - detail::xm(psi, data.ov[p]);
    data.of[i].noalias() += data.oYcrb[i] * data.oa_gf[i];

    minv_forward_row(data, i, p, s);
  }
  mirror_minv(data);
  finish_derivatives(model, data, force);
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

void compute_aba_derivatives_after_aba(const Model& model, Data& data) {
  aba_derivatives_after_aba(model, data, nullptr);
}

void compute_aba_derivatives_after_aba(const Model& model, Data& data, const ExternalForce& force) {
  aba_derivatives_after_aba(model, data, &force);
}

}  // namespace ffmpc::multibody
