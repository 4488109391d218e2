#pragma once
// Inline per-joint kernels shared by the algorithms (internal header).

#include "ffmpc/multibody/data.hpp"
#include "ffmpc/multibody/model.hpp"
#include "scalar3.hpp"

namespace ffmpc::multibody::detail {

// data.liMi[i] and data.oMi[i] at coordinate qi; exploits revolute-about-axis structure.
inline void joint_placement(const Model& model, Data& data, std::size_t i, double qi) {
  const Joint& j = model.joints[i];
  SE3& li = data.liMi[i];
  if (j.type == JointType::prismatic) {
    li.rotation = j.placement.rotation;
    li.translation = j.placement.translation + j.placement.rotation * (j.axis * qi);
  } else {
    const double c = std::cos(qi);
    const double s = std::sin(qi);
    const Matrix3& P = j.placement.rotation;
    switch (j.axis_kind) {
      case AxisKind::z:
        li.rotation.col(0) = c * P.col(0) + s * P.col(1);
        li.rotation.col(1) = c * P.col(1) - s * P.col(0);
        li.rotation.col(2) = P.col(2);
        break;
      case AxisKind::x:
        li.rotation.col(0) = P.col(0);
        li.rotation.col(1) = c * P.col(1) + s * P.col(2);
        li.rotation.col(2) = c * P.col(2) - s * P.col(1);
        break;
      case AxisKind::y:
        li.rotation.col(0) = c * P.col(0) - s * P.col(2);
        li.rotation.col(1) = P.col(1);
        li.rotation.col(2) = c * P.col(2) + s * P.col(0);
        break;
      case AxisKind::general: li.rotation = P * j.joint_transform(qi).rotation; break;
    }
    li.translation = j.placement.translation;
  }
  const std::size_t p = j.parent.value;
  if (p == 0) {
    data.oMi[i] = li;
  } else {
    const SE3& op = data.oMi[p];
    data.oMi[i].rotation.noalias() = op.rotation * li.rotation;
    data.oMi[i].translation.noalias() = op.rotation * li.translation;
    data.oMi[i].translation += op.translation;
  }
}

// World motion subspace (joint Jacobian column) of joint i from data.oMi[i].
inline Motion world_motion_subspace(const Model& model, const Data& data, std::size_t i) {
  const Joint& j = model.joints[i];
  const SE3& o = data.oMi[i];
  Motion s;
  Vector3 a;
  switch (j.axis_kind) {
    case AxisKind::x: a = o.rotation.col(0); break;
    case AxisKind::y: a = o.rotation.col(1); break;
    case AxisKind::z: a = o.rotation.col(2); break;
    default: a.noalias() = o.rotation * j.axis; break;
  }
  if (j.type == JointType::prismatic) {
    s.head<3>() = a;
    s.tail<3>().setZero();
  } else {
    s.head<3>() = o.translation.cross(a);
    s.tail<3>() = a;
  }
  return s;
}

// The same in scalar 3-vectors (scalar3.hpp), for the sweeps that go on with S6 arithmetic.
[[gnu::always_inline]] inline S6 world_motion_subspace_s6(const Model& model, const Data& data,
                                                          std::size_t i) {
  const Joint& j = model.joints[i];
  const SE3& o = data.oMi[i];
  S3 a;
  switch (j.axis_kind) {
    case AxisKind::x: a = load3(o.rotation.col(0).data()); break;
    case AxisKind::y: a = load3(o.rotation.col(1).data()); break;
    case AxisKind::z: a = load3(o.rotation.col(2).data()); break;
    default: a = mul(o.rotation, load3(j.axis)); break;
  }
  if (j.type == JointType::prismatic) return {a, {0.0, 0.0, 0.0}};
  return {cross(load3(o.translation), a), a};
}

// Spatial inertia of body i expressed in the world frame, as a 6x6 matrix.
inline void world_inertia_matrix(const Inertia& local, const SE3& oMi, Matrix6& out) {
  const double m = local.mass;
  const Vector3 c = oMi.rotation * local.lever + oMi.translation;
  const Matrix3 I = oMi.rotation * local.rotational * oMi.rotation.transpose();
  const Matrix3 C = skew(c);
  out.topLeftCorner<3, 3>() = m * Matrix3::Identity();
  out.topRightCorner<3, 3>() = -m * C;
  out.bottomLeftCorner<3, 3>() = m * C;
  out.bottomRightCorner<3, 3>() = I - m * C * C;
}

// Wrench of an external force at its frame, in the world frame at the world origin.
inline Force world_wrench(const Model& model, const Data& data, FrameId frame,
                          ReferenceFrame reference, const Force& w) {
  const Frame& f = model.frames[frame.value];
  const SE3 oMf = data.oMi[f.parent.value] * f.placement;
  Force r;
  if (reference == ReferenceFrame::local) {
    r = oMf.act_force(w);
  } else {
    r.head<3>() = w.head<3>();
    r.tail<3>() = w.tail<3>() + oMf.translation.cross(w.head<3>());
  }
  return r;
}

}  // namespace ffmpc::multibody::detail
