#include "ffmpc/multibody/crba.hpp"

#include <cassert>

#include "joint_ops.hpp"

namespace ffmpc::multibody {

const Eigen::MatrixXd& crba(const Model& model, Data& data, const ConstVectorRef& q) {
  assert(q.size() == model.nq);
  const std::size_t n = model.njoints();
  data.M.setZero();  // entries of unrelated branches stay zero
  for (std::size_t i = 1; i < n; ++i) {
    detail::joint_placement(model, data, i, q[i - 1]);
    data.J.col(static_cast<Eigen::Index>(i - 1)) = detail::world_motion_subspace(model, data, i);
    detail::world_inertia_matrix(model.inertias[i], data.oMi[i], data.oYcrb[i]);
  }
  // In the world frame the composite inertias add up without transforms, and the force
  // Ycrb_i S_i is the same for every ancestor row.
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto ci = static_cast<Eigen::Index>(i - 1);
    const Force f = data.oYcrb[i] * data.J.col(ci);
    for (std::size_t k = i; k > 0; k = model.joints[k].parent.value) {
      const auto ck = static_cast<Eigen::Index>(k - 1);
      data.M(ck, ci) = data.M(ci, ck) = data.J.col(ck).dot(f);
    }
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) data.oYcrb[p] += data.oYcrb[i];
  }
  return data.M;
}

}  // namespace ffmpc::multibody
