#include "ffmpc/multibody/rnea.hpp"

#include <cassert>

#include "joint_ops.hpp"
#include "rnea_impl.hpp"

namespace ffmpc::multibody {

namespace detail {

// World-frame RNEA. v or a may be null (zero); force may be null (no external force).
void rnea_into(const Model& model, Data& data, const ConstVectorRef& q, const ConstVectorRef* v,
               const ConstVectorRef* a, const ExternalForce* force, Eigen::VectorXd& tau) {
  assert(q.size() == model.nq);
  const std::size_t n = model.njoints();
  data.oa_gf[0].head<3>() = -model.gravity;  // gravity as a fictitious base acceleration
  data.oa_gf[0].tail<3>().setZero();
  for (std::size_t i = 1; i < n; ++i) {
    joint_placement(model, data, i, q[i - 1]);
    const Motion s = world_motion_subspace(model, data, i);
    data.J.col(static_cast<Eigen::Index>(i - 1)) = s;
    const std::size_t p = model.joints[i].parent.value;
    const Inertia y = model.inertias[i].transformed(data.oMi[i]);
    if (v != nullptr) {
      const double vi = (*v)[i - 1];
      data.ov[i] = data.ov[p] + s * vi;
      data.oa_gf[i] = data.oa_gf[p] + cross_motion(data.ov[i], s) * vi;
    } else {
      data.oa_gf[i] = data.oa_gf[p];
    }
    if (a != nullptr) data.oa_gf[i] += s * (*a)[i - 1];
    data.oa[i] = data.oa_gf[i] - data.oa_gf[0];
    data.of[i] = y.apply(data.oa_gf[i]);
    if (v != nullptr) data.of[i] += cross_force(data.ov[i], y.apply(data.ov[i]));
  }
  if (force != nullptr) {
    const std::size_t c = model.frames[force->frame.value].parent.value;
    data.of[c] -= world_wrench(model, data, force->frame, force->reference, force->wrench);
  }
  for (std::size_t i = n - 1; i > 0; --i) {
    tau[static_cast<Eigen::Index>(i - 1)] =
        data.J.col(static_cast<Eigen::Index>(i - 1)).dot(data.of[i]);
    const std::size_t p = model.joints[i].parent.value;
    if (p > 0) data.of[p] += data.of[i];
  }
}

}  // namespace detail

const Eigen::VectorXd& rnea(const Model& model, Data& data, const ConstVectorRef& q,
                            const ConstVectorRef& v, const ConstVectorRef& a) {
  detail::rnea_into(model, data, q, &v, &a, nullptr, data.tau);
  return data.tau;
}

const Eigen::VectorXd& rnea(const Model& model, Data& data, const ConstVectorRef& q,
                            const ConstVectorRef& v, const ConstVectorRef& a,
                            const ExternalForce& force) {
  detail::rnea_into(model, data, q, &v, &a, &force, data.tau);
  return data.tau;
}

const Eigen::VectorXd& compute_generalized_gravity(const Model& model, Data& data,
                                                   const ConstVectorRef& q) {
  detail::rnea_into(model, data, q, nullptr, nullptr, nullptr, data.g);
  return data.g;
}

const Eigen::VectorXd& nonlinear_effects(const Model& model, Data& data, const ConstVectorRef& q,
                                         const ConstVectorRef& v) {
  detail::rnea_into(model, data, q, &v, nullptr, nullptr, data.nle);
  return data.nle;
}

}  // namespace ffmpc::multibody
