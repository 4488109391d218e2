#include "ffmpc/multibody/aba.hpp"

#include <cassert>

#include "joint_ops.hpp"
#include "rnea_impl.hpp"
#include "scalar3.hpp"

namespace ffmpc::multibody {

namespace detail {

// Body i's world inertia blocks (m, mc = m c, C about the world origin) written into a 6x6 Y =
// [m I, -[mc]×; [mc]×, C] (world_inertia's layout) entry by entry.
[[gnu::always_inline]] inline void store_inertia(double m, const S3& mc, const Matrix3& C,
                                                 Matrix6& Y) {
  double* y = Y.data();
  const double col0[6] = {m, 0.0, 0.0, 0.0, mc.z, -mc.y};
  const double col1[6] = {0.0, m, 0.0, -mc.z, 0.0, mc.x};
  const double col2[6] = {0.0, 0.0, m, mc.y, -mc.x, 0.0};
  for (int r = 0; r < 6; ++r) {
    y[r] = col0[r];
    y[6 + r] = col1[r];
    y[12 + r] = col2[r];
  }
  // -[mc]×, row by row.
  const double top[3][3] = {{0.0, mc.z, -mc.y}, {-mc.z, 0.0, mc.x}, {mc.y, -mc.x, 0.0}};
  for (int j = 0; j < 3; ++j) {
    for (int r = 0; r < 3; ++r) {
      y[(3 + j) * 6 + r] = top[r][j];
      y[(3 + j) * 6 + 3 + r] = C(r, j);
    }
  }
}

// World-frame articulated-body algorithm (no spatial transforms of inertias in the recursion).
// Flattened so that the per-joint kernels are inlined; the sweeps use scalar 3-vectors
// (scalar3.hpp) and plain loops over the 6x6 entries. The backward pass adds the articulated
// inertia projected for the parent, IA_i - D_i⁻¹ U_i U_iᵀ, straight into IA_parent (IA_i is
// left as it was), and the bias force IA_i c_i + U_i D_i⁻¹ (u_i - U_iᵀ c_i) (the same as
// (IA_i - D_i⁻¹ U_i U_iᵀ) c_i + U_i D_i⁻¹ u_i).
[[gnu::flatten]] void aba_into(const Model& model, Data& data, const ConstVectorRef& q,
                               const ConstVectorRef& v, const ConstVectorRef& tau,
                               const ExternalForce* force) {
  assert(q.size() == model.nq);
  assert(v.size() == model.nv);
  assert(tau.size() == model.nv);
  const std::size_t n = model.njoints();
  for (std::size_t i = 1; i < n; ++i) {
    joint_placement(model, data, i, q[i - 1]);
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const S6 s = world_motion_subspace_s6(model, data, i);
    store6(data.J.col(ci).data(), s);
    const std::size_t p = model.joints[i].parent.value;
    const double vi = v[ci];
    const S6 vel = load6(data.ov[p].data()) + vi * s;
    store6(data.ov[i].data(), vel);
    // ψ_i = v_i × S_i (= v_parent × S_i), kept for compute_aba_derivatives_after_aba.
    const S6 psi = cross_m(vel, s);
    store6(data.psi.col(ci).data(), psi);
    store6(data.oa_gf[i].data(), vi * psi);  // bias acceleration c_i (for now)
    // World inertia blocks (as world_inertia): c = R lever + t, C = R I Rᵀ - m c cᵀ + m cᵀc I.
    const Inertia& local = model.inertias[i];
    const SE3& o = data.oMi[i];
    const double m = local.mass;
    const S3 c = mul(o.rotation, load3(local.lever)) + load3(o.translation);
    Matrix3 RI;
    RI.noalias() = o.rotation * local.rotational;
    Matrix3 C;
    C.noalias() = RI * o.rotation.transpose();
    const double cc = dot(c, c);
    const double cv[3] = {c.x, c.y, c.z};
    for (int j = 0; j < 3; ++j) {
      for (int r = 0; r < 3; ++r) C(r, j) -= m * (cv[r] * cv[j]);
      C(j, j) += m * cc;
    }
    const S3 mc = m * c;
    store_inertia(m, mc, C, data.oYb[i]);
    store_inertia(m, mc, C, data.IA[i]);
    // h = Y v = [m v_l - mc × ω; mc × v_l + C ω], pA = v ×* h.
    const S6 h{m * vel.l - cross(mc, vel.w), cross(mc, vel.l) + mul(C, vel.w)};
    store6(data.pA[i].data(), cross_f(vel, h));
  }
  if (force != nullptr) {
    const std::size_t c = model.frames[force->frame.value].parent.value;
    data.pA[c] -= world_wrench(model, data, force->frame, force->reference, force->wrench);
  }
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const double* A = data.IA[i].data();
    const double* s = data.J.col(ci).data();
    double U[6];
    for (int r = 0; r < 6; ++r) U[r] = A[r] * s[0];
    for (int k = 1; k < 6; ++k) {
      for (int r = 0; r < 6; ++r) U[r] += A[k * 6 + r] * s[k];
    }
    const double* pa = data.pA[i].data();
    double D = 0.0;
    double sp = 0.0;
    for (int r = 0; r < 6; ++r) {
      D += s[r] * U[r];
      sp += s[r] * pa[r];
    }
    const double dinv = 1.0 / D;
    const double ui = tau[ci] - sp;
    double* Uc = data.U.col(ci).data();
    for (int r = 0; r < 6; ++r) Uc[r] = U[r];
    data.Dinv[ci] = dinv;
    data.u[ci] = ui;
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) {
      const double* cb = data.oa_gf[i].data();
      double Ac[6];
      for (int r = 0; r < 6; ++r) Ac[r] = A[r] * cb[0];
      for (int k = 1; k < 6; ++k) {
        for (int r = 0; r < 6; ++r) Ac[r] += A[k * 6 + r] * cb[k];
      }
      double Uc_dot = 0.0;
      for (int r = 0; r < 6; ++r) Uc_dot += U[r] * cb[r];
      const double g = dinv * (ui - Uc_dot);
      double* pp = data.pA[p].data();
      for (int r = 0; r < 6; ++r) pp[r] += pa[r] + Ac[r] + U[r] * g;
      double* P = data.IA[p].data();
      for (int j = 0; j < 6; ++j) {
        const double wj = dinv * U[j];
        for (int r = 0; r < 6; ++r) P[j * 6 + r] += A[j * 6 + r] - U[r] * wj;
      }
    }
  }
  data.oa_gf[0].head<3>() = -model.gravity;
  data.oa_gf[0].tail<3>().setZero();
  const S6 a0 = load6(data.oa_gf[0].data());
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const std::size_t p = model.joints[i].parent.value;
    S6 a = load6(data.oa_gf[i].data()) + load6(data.oa_gf[p].data());
    const double ddq = data.Dinv[ci] * (data.u[ci] - dot(load6(data.U.col(ci).data()), a));
    data.ddq[ci] = ddq;
    a = a + ddq * load6(data.J.col(ci).data());
    store6(data.oa_gf[i].data(), a);
    store6(data.oa[i].data(), a - a0);
  }
}

}  // namespace detail

const Eigen::VectorXd& aba(const Model& model, Data& data, const ConstVectorRef& q,
                           const ConstVectorRef& v, const ConstVectorRef& tau) {
  detail::aba_into(model, data, q, v, tau, nullptr);
  return data.ddq;
}

const Eigen::VectorXd& aba(const Model& model, Data& data, const ConstVectorRef& q,
                           const ConstVectorRef& v, const ConstVectorRef& tau,
                           const ExternalForce& force) {
  detail::aba_into(model, data, q, v, tau, &force);
  return data.ddq;
}

}  // namespace ffmpc::multibody
