#include "ffmpc/multibody/minverse.hpp"

#include <cassert>

#include "joint_ops.hpp"

namespace ffmpc::multibody {

// The ABA recursion run on all unit torques at once (Carpentier 2018), in the world frame. Row i
// of Minv only has entries in the subtree of i after the backward pass; the forward pass then
// fills the upper triangle, and the lower one is its mirror.
const Eigen::MatrixXd& compute_minverse(const Model& model, Data& data, const ConstVectorRef& q) {
  assert(q.size() == model.nq);
  const std::size_t n = model.njoints();
  const auto nv = model.nv;
  for (std::size_t i = 1; i < n; ++i) {
    detail::joint_placement(model, data, i, q[i - 1]);
    data.J.col(static_cast<Eigen::Index>(i - 1)) = detail::world_motion_subspace(model, data, i);
    detail::world_inertia_matrix(model.inertias[i], data.oMi[i], data.IA[i]);
  }
  data.Minv.setZero();
  data.dF.setZero();  // F: force sets of the backward pass, column j for unit torque j
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const Eigen::Index w = static_cast<Eigen::Index>(model.subtree_end[i] - i);
    const auto s = data.J.col(ci);
    data.U.col(ci).noalias() = data.IA[i] * s;
    const double dinv = 1.0 / s.dot(data.U.col(ci));
    data.Dinv[ci] = dinv;
    auto row = data.Minv.row(ci).segment(ci, w);
    row.noalias() = -dinv * (s.transpose() * data.dF.middleCols(ci, w));
    data.Minv(ci, ci) += dinv;
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) {
      const Vector6 U = data.U.col(ci);
      data.dF.middleCols(ci, w).noalias() += U * row;
      data.IA[p] += data.IA[i];
      data.IA[p].noalias() -= (dinv * U) * U.transpose();
    }
  }
  for (std::size_t i = 1; i < n; ++i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const Eigen::Index w = nv - ci;
    const std::size_t p = model.joints[i].parent.value;
    auto row = data.Minv.row(ci).segment(ci, w);
    auto P = data.Fcrb[i].middleCols(ci, w);
    if (p > 0) {
      const auto Pp = data.Fcrb[p].middleCols(ci, w);
      row.noalias() -= data.Dinv[ci] * (data.U.col(ci).transpose() * Pp);
      P.noalias() = data.J.col(ci) * row;
      P += Pp;
    } else {
      P.noalias() = data.J.col(ci) * row;
    }
  }
  for (Eigen::Index r = 1; r < nv; ++r) {
    for (Eigen::Index c = 0; c < r; ++c) data.Minv(r, c) = data.Minv(c, r);
  }
  return data.Minv;
}

}  // namespace ffmpc::multibody
