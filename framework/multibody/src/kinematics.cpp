#include "ffmpc/multibody/kinematics.hpp"

#include <cassert>

#include "joint_ops.hpp"

namespace ffmpc::multibody {

void forward_kinematics(const Model& model, Data& data, const ConstVectorRef& q) {
  assert(q.size() == model.nq);
  for (std::size_t i = 1; i < model.njoints(); ++i)
    detail::joint_placement(model, data, i, q[i - 1]);
}

void forward_kinematics(const Model& model, Data& data, const ConstVectorRef& q,
                        const ConstVectorRef& v) {
  assert(v.size() == model.nv);
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    detail::joint_placement(model, data, i, q[i - 1]);
    const Motion s = detail::world_motion_subspace(model, data, i);
    data.ov[i] = data.ov[model.joints[i].parent.value] + s * v[i - 1];
  }
}

void forward_kinematics(const Model& model, Data& data, const ConstVectorRef& q,
                        const ConstVectorRef& v, const ConstVectorRef& a) {
  assert(a.size() == model.nv);
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    detail::joint_placement(model, data, i, q[i - 1]);
    const Motion s = detail::world_motion_subspace(model, data, i);
    const std::size_t p = model.joints[i].parent.value;
    data.ov[i] = data.ov[p] + s * v[i - 1];
    // World spatial acceleration: a_i = a_p + S_i q̈_i + (v_i × S_i) q̇_i.
    data.oa[i] = data.oa[p] + s * a[i - 1] + cross_motion(data.ov[i], s) * v[i - 1];
  }
}

void update_frame_placements(const Model& model, Data& data) {
  for (std::size_t f = 0; f < model.nframes(); ++f) {
    const Frame& fr = model.frames[f];
    data.oMf[f] = data.oMi[fr.parent.value] * fr.placement;
  }
}

const SE3& update_frame_placement(const Model& model, Data& data, FrameId frame) {
  const Frame& fr = model.frames[frame.value];
  data.oMf[frame.value] = data.oMi[fr.parent.value] * fr.placement;
  return data.oMf[frame.value];
}

}  // namespace ffmpc::multibody
