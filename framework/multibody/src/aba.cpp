#include "ffmpc/multibody/aba.hpp"

#include <cassert>

#include "joint_ops.hpp"
#include "rnea_impl.hpp"

namespace ffmpc::multibody {

namespace detail {

// World-frame articulated-body algorithm (no spatial transforms of inertias in the recursion).
void aba_into(const Model& model, Data& data, const ConstVectorRef& q, const ConstVectorRef& v,
              const ConstVectorRef& tau, const ExternalForce* force) {
  assert(static_cast<std::size_t>(q.size()) == model.nq);
  assert(static_cast<std::size_t>(v.size()) == model.nv);
  assert(static_cast<std::size_t>(tau.size()) == model.nv);
  const std::size_t n = model.njoints();
  for (std::size_t i = 1; i < n; ++i) {
    joint_placement(model, data, i, q[i - 1]);
    const Motion s = world_motion_subspace(model, data, i);
    const auto ci = static_cast<Eigen::Index>(i - 1);
    data.J.col(ci) = s;
    const std::size_t p = model.joints[i].parent.value;
    data.ov[i] = data.ov[p] + s * v[ci];
    // ψ_i = v_i × S_i (= v_parent × S_i), kept for compute_aba_derivatives_after_aba.
    data.psi.col(ci) = cross_motion(data.ov[i], s);
    data.oa_gf[i] = data.psi.col(ci) * v[ci];  // bias acceleration c_i (for now)
    world_inertia_matrix(model.inertias[i], data.oMi[i], data.oYb[i]);
    data.IA[i] = data.oYb[i];
    data.pA[i] = cross_force(data.ov[i], data.IA[i] * data.ov[i]);
  }
  if (force != nullptr) {
    const std::size_t c = model.frames[force->frame.value].parent.value;
    data.pA[c] -= world_wrench(model, data, force->frame, force->reference, force->wrench);
  }
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const auto s = data.J.col(ci);
    data.U.col(ci).noalias() = data.IA[i] * s;
    data.Dinv[ci] = 1.0 / s.dot(data.U.col(ci));
    data.u[ci] = tau[ci] - s.dot(data.pA[i]);
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) {
      const Vector6 U = data.U.col(ci);
      Matrix6& Ia = data.IA[i];
      Ia.noalias() -= (data.Dinv[ci] * U) * U.transpose();
      data.pA[p] += data.pA[i] + Ia * data.oa_gf[i] + U * (data.Dinv[ci] * data.u[ci]);
      data.IA[p] += Ia;
    }
  }
  data.oa_gf[0].head<3>() = -model.gravity;
  data.oa_gf[0].tail<3>().setZero();
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const std::size_t p = model.joints[i].parent.value;
    data.oa_gf[i] += data.oa_gf[p];
    data.ddq[ci] = data.Dinv[ci] * (data.u[ci] - data.U.col(ci).dot(data.oa_gf[i]));
    data.oa_gf[i] += data.J.col(ci) * data.ddq[ci];
    data.oa[i] = data.oa_gf[i] - data.oa_gf[0];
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
