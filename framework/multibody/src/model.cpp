#include "ffmpc/multibody/model.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ffmpc::multibody {

Matrix6 Inertia::matrix() const {
  Matrix6 m;
  const Matrix3 c = skew(lever);
  m.topLeftCorner<3, 3>() = mass * Matrix3::Identity();
  m.topRightCorner<3, 3>() = -mass * c;
  m.bottomLeftCorner<3, 3>() = mass * c;
  m.bottomRightCorner<3, 3>() = rotational - mass * c * c;
  return m;
}

Inertia Inertia::operator+(const Inertia& other) const {
  const double m = mass + other.mass;
  if (m <= 0.0) return {0.0, Vector3::Zero(), rotational + other.rotational};
  const Vector3 c = (mass * lever + other.mass * other.lever) / m;
  const Matrix3 d1 = skew(lever - c);
  const Matrix3 d2 = skew(other.lever - c);
  // Parallel-axis theorem: -[d]x[d]x = |d|^2 I - d d^T.
  return {m, c, rotational - mass * d1 * d1 + other.rotational - other.mass * d2 * d2};
}

Motion Joint::motion_subspace() const {
  Motion s = Motion::Zero();
  if (type == JointType::prismatic) {
    s.head<3>() = axis;
  } else {
    s.tail<3>() = axis;
  }
  return s;
}

SE3 Joint::joint_transform(double qi) const {
  SE3 m;
  if (type == JointType::prismatic) {
    m.translation = axis * qi;
    return m;
  }
  const double c = std::cos(qi);
  const double s = std::sin(qi);
  switch (axis_kind) {
    case AxisKind::x: m.rotation << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case AxisKind::y: m.rotation << c, 0, s, 0, 1, 0, -s, 0, c; break;
    case AxisKind::z: m.rotation << c, -s, 0, s, c, 0, 0, 0, 1; break;
    case AxisKind::general: {
      // Rodrigues: R = c I + s [a]x + (1 - c) a a^T.
      m.rotation = c * Matrix3::Identity() + s * skew(axis) + (1.0 - c) * axis * axis.transpose();
      break;
    }
  }
  return m;
}

std::vector<std::string> Model::joint_names() const {
  std::vector<std::string> names;
  for (std::size_t i = 1; i < joints.size(); ++i) names.push_back(joints[i].name);
  return names;
}

std::vector<std::string> Model::frame_names() const {
  std::vector<std::string> names;
  for (const Frame& f : frames) names.push_back(f.name);
  return names;
}

Result<FrameId> Model::frame_id(std::string_view name) const {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].name == name) return FrameId{i};
  }
  return fail(ErrorKind::not_found, "unknown frame '" + std::string(name) + "' in model '" +
                                        this->name + "'" + did_you_mean(name, frame_names()));
}

Result<JointId> Model::joint_id(std::string_view name) const {
  for (std::size_t i = 1; i < joints.size(); ++i) {
    if (joints[i].name == name) return JointId{i};
  }
  return fail(ErrorKind::not_found, "unknown joint '" + std::string(name) + "' in model '" +
                                        this->name + "'" + did_you_mean(name, joint_names()));
}

double Model::total_mass() const {
  double m = 0.0;
  for (const Inertia& y : inertias) m += y.mass;
  return m;
}

namespace {
AxisKind classify_axis(const Vector3& a) {
  constexpr double tol = 1e-14;
  if ((a - Vector3::UnitX()).norm() < tol) return AxisKind::x;
  if ((a - Vector3::UnitY()).norm() < tol) return AxisKind::y;
  if ((a - Vector3::UnitZ()).norm() < tol) return AxisKind::z;
  return AxisKind::general;
}
}  // namespace

void Model::finalize() {
  const std::size_t n = joints.size();
  assert(n >= 1 && inertias.size() == n);
  nq = nv = static_cast<int>(n - 1);
  for (std::size_t i = 1; i < n; ++i) {
    assert(joints[i].parent.value < i && "joints must be in depth-first order");
    joints[i].idx_v = i - 1;
    joints[i].axis_kind = classify_axis(joints[i].axis);
    if (joints[i].axis_kind != AxisKind::general) {
      joints[i].axis = joints[i].axis_kind == AxisKind::x   ? Vector3::UnitX()
                       : joints[i].axis_kind == AxisKind::y ? Vector3::UnitY()
                                                            : Vector3::UnitZ();
    }
  }
  is_chain = true;
  for (std::size_t i = 1; i < n; ++i) is_chain = is_chain && joints[i].parent.value == i - 1;
  subtree_end.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) subtree_end[i] = i + 1;
  for (std::size_t i = n; i-- > 1;) {
    const std::size_t p = joints[i].parent.value;
    subtree_end[p] = std::max(subtree_end[p], subtree_end[i]);
  }
#ifndef NDEBUG
  for (std::size_t i = 1; i < n; ++i) {
    for (std::size_t j = i + 1; j < subtree_end[i]; ++j) {
      std::size_t k = j;
      while (k > i) k = joints[k].parent.value;
      assert(k == i && "subtrees must be contiguous (depth-first order)");
    }
  }
#endif
}

}  // namespace ffmpc::multibody
