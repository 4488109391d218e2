#include "ffmpc/multibody/aba_derivatives.hpp"

#include <cassert>

#include "ffmpc/multibody/jacobian.hpp"
#include "joint_ops.hpp"
#include "rnea_derivatives_impl.hpp"
#include "rnea_impl.hpp"
#include "scalar3.hpp"

namespace ffmpc::multibody {
namespace {

using detail::S3;
using detail::S6;

// Y x for a world inertia Y = [m I, -[mc]×; [mc]×, C] (world_inertia's layout, also the
// composites: sums of such), from its blocks: [m x_l - mc × x_ω; mc × x_l + C x_ω].
[[gnu::always_inline]] inline S6 inertia_times(const Matrix6& Y, const S6& x) {
  const double m = Y(0, 0);
  const S3 mc{Y(5, 1), Y(3, 2), Y(4, 0)};
  const S3 Cw{Y(3, 3) * x.w.x + Y(3, 4) * x.w.y + Y(3, 5) * x.w.z,
              Y(4, 3) * x.w.x + Y(4, 4) * x.w.y + Y(4, 5) * x.w.z,
              Y(5, 3) * x.w.x + Y(5, 4) * x.w.y + Y(5, 5) * x.w.z};
  return {m * x.l - detail::cross(mc, x.w), detail::cross(mc, x.l) + Cw};
}

// B.rightCols<3>() w and B.rightCols<3>()ᵀ x (B's left half vanishes, b_right_half).
[[gnu::always_inline]] inline S6 b_times(const Matrix6& B, const S3& w) {
  const double* b = B.data() + 18;
  double r[6];
  for (int k = 0; k < 6; ++k) r[k] = b[k] * w.x + b[6 + k] * w.y + b[12 + k] * w.z;
  return {{r[0], r[1], r[2]}, {r[3], r[4], r[5]}};
}
[[gnu::always_inline]] inline S3 b_transpose_times(const Matrix6& B, const S6& x) {
  const double* b = B.data() + 18;
  S3 r{};
  double* rv[3] = {&r.x, &r.y, &r.z};
  for (int j = 0; j < 3; ++j) {
    const double* c = b + 6 * j;
    *rv[j] =
        c[0] * x.l.x + c[1] * x.l.y + c[2] * x.l.z + c[3] * x.w.x + c[4] * x.w.y + c[5] * x.w.z;
  }
  return r;
}

// b_right_half (rnea_derivatives_impl.hpp) from scalar blocks, entry by entry.
[[gnu::always_inline]] inline void b_right_half_s(const S3& mc, const Matrix3& C, const S6& v,
                                                  const S6& h, Matrix6& B) {
  const S3 vl = v.l;
  const S3 om = v.w;
  const S3 hl = h.l;
  const S3 ha = h.w;
  B(0, 3) = 0.0;
  B(1, 4) = 0.0;
  B(2, 5) = 0.0;
  B(0, 4) = 2.0 * hl.z;
  B(0, 5) = -2.0 * hl.y;
  B(1, 3) = -2.0 * hl.z;
  B(1, 5) = 2.0 * hl.x;
  B(2, 3) = 2.0 * hl.y;
  B(2, 4) = -2.0 * hl.x;
  double WC[3][3];  // [ω]× C, WC[r][j]
  for (int j = 0; j < 3; ++j) {
    const S3 cj{C(0, j), C(1, j), C(2, j)};
    const S3 x = detail::cross(om, cj);
    WC[0][j] = x.x;
    WC[1][j] = x.y;
    WC[2][j] = x.z;
  }
  const double vlv[3] = {vl.x, vl.y, vl.z};
  const double mcv[3] = {mc.x, mc.y, mc.z};
  const double d = 2.0 * detail::dot(vl, mc);
  for (int j = 0; j < 3; ++j) {
    for (int r = 0; r < 3; ++r) {
      B(3 + r, 3 + j) = WC[r][j] + WC[j][r] - vlv[r] * mcv[j] - mcv[r] * vlv[j];
    }
    B(3 + j, 3 + j) += d;
  }
  B(3, 4) += ha.z;
  B(3, 5) -= ha.y;
  B(4, 3) -= ha.z;
  B(4, 5) += ha.x;
  B(5, 3) += ha.y;
  B(5, 4) -= ha.x;
}

// Backward pass of the RNEA derivatives (rnea_derivatives_backward without M and τ) in scalar
// 6-vectors: the same products, term by term.
void rnea_derivatives_backward_s(const Model& model, Data& data) {
  using detail::dot;
  using detail::load6;
  const std::size_t n = model.njoints();
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const S6 s = load6(data.J.col(ci).data());
    const Matrix6& Y = data.oYcrb[i];
    const Matrix6& B = data.oB[i];
    const S6 r1 = inertia_times(Y, s);
    const S6 r2x = 2.0 * r1;
    const S3 r2 = b_transpose_times(B, s);  // Bᵀ s (its head vanishes)
    for (std::size_t k = i; k > 0; k = model.joints[k].parent.value) {
      const auto ck = static_cast<Eigen::Index>(k - 1);
      const S6 psik = load6(data.psi.col(ck).data());
      data.dtau_dq(ci, ck) = dot(r1, load6(data.phi.col(ck).data())) + dot(r2, psik.w);
      data.dtau_dv(ci, ck) = dot(r2x, psik) + dot(r2, detail::load3(data.J.col(ck).data() + 3));
    }
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) {
      const S6 psi = load6(data.psi.col(ci).data());
      const S6 Di = detail::cross_f(s, load6(data.of[i].data())) +
                    inertia_times(Y, load6(data.phi.col(ci).data())) + b_times(B, psi.w);
      const S6 Ei = inertia_times(Y, 2.0 * psi) + b_times(B, s.w);
      for (std::size_t k = p; k > 0; k = model.joints[k].parent.value) {
        const auto ck = static_cast<Eigen::Index>(k - 1);
        const S6 sk = load6(data.J.col(ck).data());
        data.dtau_dq(ck, ci) = dot(sk, Di);
        data.dtau_dv(ck, ci) = dot(sk, Ei);
      }
      data.oYcrb[p] += Y;
      data.oB[p].rightCols<3>() += B.rightCols<3>();
      data.of[p] += data.of[i];
    }
  }
}

// add_lwa_force_term (rnea_derivatives_impl.hpp) in scalar 6-vectors.
void add_lwa_force_term_s(const Model& model, Data& data, const ExternalForce& force) {
  const Frame& fr = model.frames[force.frame.value];
  const std::size_t contact = fr.parent.value;
  const Vector3 posv = data.oMi[contact].act_point(fr.placement.translation);
  const S3 pos = detail::load3(posv);
  const S3 f = detail::load3(force.wrench.data());
  const S3 t = detail::load3(force.wrench.data() + 3);
  for (std::size_t k = contact; k > 0; k = model.joints[k].parent.value) {
    const auto ck = static_cast<Eigen::Index>(k - 1);
    const S3 wk = detail::load3(data.J.col(ck).data() + 3);
    S6 e;
    e.l = detail::cross(wk, f);
    e.w = detail::cross(wk, t) + detail::cross(pos, e.l);
    for (std::size_t i = contact; i > 0; i = model.joints[i].parent.value) {
      const auto ci = static_cast<Eigen::Index>(i - 1);
      data.dtau_dq(ci, ck) += detail::dot(detail::load6(data.J.col(ci).data()), e);
    }
  }
}

// out = -A B for the common small sizes with fixed-size kernels, else the column loop below.
template <int N>
void neg_product_fixed(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out) {
  using MatN = Eigen::Matrix<double, N, N>;
  const Eigen::Map<const MatN> a(A.data());
  const Eigen::Map<const MatN> b(B.data());
  Eigen::Map<MatN> o(out.data());
  o.noalias() = -(a.lazyProduct(b));
}

// out = -A B for small square matrices (nv x nv): column by column as a sum of A's columns, which
// the compiler vectorises; at these sizes GEMM's packing costs more than the product.
void neg_product_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out) {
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

void neg_product(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::MatrixXd& out) {
  switch (A.rows()) {
    case 6: neg_product_fixed<6>(A, B, out); break;
    case 7: neg_product_fixed<7>(A, B, out); break;
    default: neg_product_loop(A, B, out); break;
  }
}

// data.ddq_dforce = M⁻¹ dFᵀ (nv x 6): fixed-size kernels for nv = 6, 7, else column by column as
// a sum of M⁻¹'s columns (the dynamic product of these small operands went through Eigen's
// coefficient-based path).
template <int N>
void minv_times_jacobian_transpose_fixed(Data& data) {
  const Eigen::Map<const Eigen::Matrix<double, N, N>> m(data.Minv.data());
  const Eigen::Map<const Eigen::Matrix<double, 6, N>> j(data.dF.data());
  Eigen::Map<Eigen::Matrix<double, N, 6>> o(data.ddq_dforce.data());
  o.noalias() = m.lazyProduct(j.transpose());
}

void minv_times_jacobian_transpose(Data& data) {
  const Eigen::Index n = data.Minv.rows();
  if (n == 6) return minv_times_jacobian_transpose_fixed<6>(data);
  if (n == 7) return minv_times_jacobian_transpose_fixed<7>(data);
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
  rnea_derivatives_backward_s(model, data);
  if (force != nullptr && force->reference == ReferenceFrame::local_world_aligned) {
    add_lwa_force_term_s(model, data, *force);
  }

  neg_product(data.Minv, data.dtau_dq, data.ddq_dq);
  neg_product(data.Minv, data.dtau_dv, data.ddq_dv);
  if (force != nullptr) {
    // Eq. (22): ∂q̈/∂λ = M⁻¹ Jᵀ with J the frame Jacobian in the force's frame.
    frame_jacobian(model, data, force->frame, force->reference, data.dF);
    minv_times_jacobian_transpose(data);
  }
}

// The derivatives from the results of aba(q, v, τ[, force]) on `data` (its placements, S_i, twists,
// ψ_i, body inertias Y_i, articulated factors U_i, D_i⁻¹, q̈ and accelerations): only what
// aba does not leave behind is formed here, the body momenta and B_i, the RNEA forces, φ_i and
// M⁻¹ (whose recursion needs only U_i and D_i⁻¹, not the articulated inertias themselves).
[[gnu::flatten]] void aba_derivatives_after_aba(const Model& model, Data& data,
                                                const ExternalForce* force) {
  using detail::cross_f;
  using detail::cross_m;
  using detail::dot;
  using detail::load6;
  using detail::store6;
  const std::size_t n = model.njoints();

  // 1. Body quantities on aba's kinematics: h = Y v, the force v ×* h, B (scalar blocks).
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    data.dJ.col(ci) = data.psi.col(ci);
    const Matrix6& Y = data.oYb[i];
    data.oYcrb[i] = Y;
    const S6 vel = load6(data.ov[i].data());
    const S6 h = inertia_times(Y, vel);
    store6(data.of[i].data(), cross_f(vel, h));
    const S3 mc{Y(5, 1), Y(3, 2), Y(4, 0)};  // the lower-left block is [mc]×
    const Matrix3 C = Y.bottomRightCorner<3, 3>();
    b_right_half_s(mc, C, vel, h, data.oB[i]);
  }
  if (force != nullptr) {
    const std::size_t contact = model.frames[force->frame.value].parent.value;
    data.of[contact] -=
        detail::world_wrench(model, data, force->frame, force->reference, force->wrench);
  }

  // 2. The backward half of M⁻¹ with aba's U_i and D_i⁻¹: row ci of M⁻¹ over the subtree's
  // columns c, -D_i⁻¹ S_iᵀ F_c (+ D_i⁻¹ on the diagonal), then F_c += U_i M⁻¹(ci, c).
  data.Minv.setZero();
  data.dF.setZero();
  const Eigen::Index nv = data.Minv.rows();
  double* Mi = data.Minv.data();
  double* F = data.dF.data();
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const auto end = static_cast<Eigen::Index>(model.subtree_end[i] - 1);
    const S6 s = load6(data.J.col(ci).data());
    const S6 U = load6(data.U.col(ci).data());
    const double dinv = data.Dinv[ci];
    const bool has_parent = model.joints[i].parent.value > 0;
    for (Eigen::Index c = ci; c < end; ++c) {
      const S6 f = load6(F + 6 * c);
      double r = -dinv * dot(s, f);
      if (c == ci) r += dinv;
      Mi[c * nv + ci] = r;
      if (has_parent) store6(F + 6 * c, f + r * U);
    }
  }

  // 3. Forward: φ_i, the RNEA forces at aba's accelerations, the forward half of M⁻¹ (row ci
  // minus D_i⁻¹ U_iᵀ P_parent, then P_i = S_i row + P_parent, data.Fcrb as P).
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const std::size_t p = model.joints[i].parent.value;
    const S6 s = load6(data.J.col(ci).data());
    const S6 psi = load6(data.psi.col(ci).data());
    const S6 ai = load6(data.oa_gf[i].data());
    store6(data.phi.col(ci).data(),
           cross_m(load6(data.oa_gf[p].data()), s) - cross_m(psi, load6(data.ov[p].data())));
    store6(data.of[i].data(), load6(data.of[i].data()) + inertia_times(data.oYcrb[i], ai));

    double* P = data.Fcrb[i].data();
    const double dinv = data.Dinv[ci];
    if (p > 0) {
      const S6 U = load6(data.U.col(ci).data());
      const double* Pp = data.Fcrb[p].data();
      for (Eigen::Index c = ci; c < nv; ++c) {
        const S6 pp = load6(Pp + 6 * c);
        const double r = Mi[c * nv + ci] - dinv * dot(U, pp);
        Mi[c * nv + ci] = r;
        store6(P + 6 * c, r * s + pp);
      }
    } else {
      for (Eigen::Index c = ci; c < nv; ++c) store6(P + 6 * c, Mi[c * nv + ci] * s);
    }
  }
  mirror_minv(data);
  finish_derivatives(model, data, force);
}

}  // namespace

// ∂q̈/∂x = -M⁻¹ ∂τ_RNEA(q, v, q̈)/∂x (Carpentier & Mansard 2018): aba, then the derivative
// sweeps on its results (aba_derivatives_after_aba). This replaced a fused four-sweep version
// that formed the kinematics and articulated inertias itself: the two passes are faster
// (bench_multibody ABADerivatives, 2026-12-15).
void compute_aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                             const ConstVectorRef& v, const ConstVectorRef& tau) {
  detail::aba_into(model, data, q, v, tau, nullptr);
  aba_derivatives_after_aba(model, data, nullptr);
}

void compute_aba_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                             const ConstVectorRef& v, const ConstVectorRef& tau,
                             const ExternalForce& force) {
  detail::aba_into(model, data, q, v, tau, &force);
  aba_derivatives_after_aba(model, data, &force);
}

void compute_aba_derivatives_after_aba(const Model& model, Data& data) {
  aba_derivatives_after_aba(model, data, nullptr);
}

void compute_aba_derivatives_after_aba(const Model& model, Data& data, const ExternalForce& force) {
  aba_derivatives_after_aba(model, data, &force);
}

}  // namespace ffmpc::multibody
