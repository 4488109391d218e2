#include "ffmpc/multibody/frames.hpp"

namespace ffmpc::multibody {
namespace {

// A world twist-like quantity (at the world origin) moved to frame `frame` in `rf`.
Motion express(const Model& model, const Data& data, FrameId frame, ReferenceFrame rf,
               const Motion& m_world) {
  if (rf == ReferenceFrame::world) return m_world;
  const Frame& f = model.frames[frame.value];
  const SE3 oMf = data.oMi[f.parent.value] * f.placement;
  Motion r;
  r.head<3>() = m_world.head<3>() + m_world.tail<3>().cross(oMf.translation);
  r.tail<3>() = m_world.tail<3>();
  if (rf == ReferenceFrame::local) {
    r.head<3>() = oMf.rotation.transpose() * Vector3(r.head<3>());
    r.tail<3>() = oMf.rotation.transpose() * Vector3(r.tail<3>());
  }
  return r;
}

}  // namespace

Motion frame_velocity(const Model& model, const Data& data, FrameId frame, ReferenceFrame rf) {
  return express(model, data, frame, rf, data.ov[model.frames[frame.value].parent.value]);
}

Motion frame_acceleration(const Model& model, const Data& data, FrameId frame, ReferenceFrame rf) {
  return express(model, data, frame, rf, data.oa[model.frames[frame.value].parent.value]);
}

Vector3 frame_classical_acceleration(const Model& model, const Data& data, FrameId frame,
                                     ReferenceFrame rf) {
  const ReferenceFrame r = rf == ReferenceFrame::local ? rf : ReferenceFrame::local_world_aligned;
  const Motion v = frame_velocity(model, data, frame, r);
  const Motion a = frame_acceleration(model, data, frame, r);
  return a.head<3>() + v.tail<3>().cross(v.head<3>());
}

}  // namespace ffmpc::multibody
