#pragma once
// Spatial algebra with fixed-size Eigen. Conventions (Featherstone / Pinocchio):
// - a spatial motion (twist, spatial acceleration) is a 6-vector [linear; angular];
// - a spatial force (wrench) is a 6-vector [force; torque];
// - SE3 aMb = (R, p) maps coordinates in frame b to frame a: x_a = R x_b + p.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ffmpc::multibody {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;
using Motion = Vector6;  // [linear; angular]
using Force = Vector6;   // [force; torque]

[[nodiscard]] inline Matrix3 skew(const Vector3& w) {
  Matrix3 s;
  s << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return s;
}

// Motion cross motion: v × m (the Lie bracket of twists).
[[nodiscard]] inline Motion cross_motion(const Motion& v, const Motion& m) {
  Motion r;
  r.head<3>() = v.tail<3>().cross(m.head<3>()) + v.head<3>().cross(m.tail<3>());
  r.tail<3>() = v.tail<3>().cross(m.tail<3>());
  return r;
}

// Motion cross force: v ×* f, the dual action (so that (v × m)·f = -m·(v ×* f)).
[[nodiscard]] inline Force cross_force(const Motion& v, const Force& f) {
  Force r;
  r.head<3>() = v.tail<3>().cross(f.head<3>());
  r.tail<3>() = v.tail<3>().cross(f.tail<3>()) + v.head<3>().cross(f.head<3>());
  return r;
}

// Rigid transform aMb.
struct SE3 {
  Matrix3 rotation = Matrix3::Identity();
  Vector3 translation = Vector3::Zero();

  [[nodiscard]] static SE3 identity() { return {}; }
  [[nodiscard]] SE3 operator*(const SE3& bMc) const {
    return {rotation * bMc.rotation, rotation * bMc.translation + translation};
  }
  [[nodiscard]] SE3 inverse() const {
    return {rotation.transpose(), -(rotation.transpose() * translation)};
  }
  [[nodiscard]] Vector3 act_point(const Vector3& x_b) const { return rotation * x_b + translation; }
  // Twist given in b, returned in a.
  [[nodiscard]] Motion act_motion(const Motion& m) const {
    Motion r;
    r.tail<3>() = rotation * m.tail<3>();
    r.head<3>() = rotation * m.head<3>() + translation.cross(r.tail<3>());
    return r;
  }
  // Twist given in a, returned in b.
  [[nodiscard]] Motion act_inv_motion(const Motion& m) const {
    Motion r;
    r.tail<3>() = rotation.transpose() * m.tail<3>();
    r.head<3>() = rotation.transpose() * (m.head<3>() - translation.cross(m.tail<3>()));
    return r;
  }
  // Wrench given in b, returned in a.
  [[nodiscard]] Force act_force(const Force& f) const {
    Force r;
    r.head<3>() = rotation * f.head<3>();
    r.tail<3>() = rotation * f.tail<3>() + translation.cross(r.head<3>());
    return r;
  }
  // Wrench given in a, returned in b.
  [[nodiscard]] Force act_inv_force(const Force& f) const {
    Force r;
    r.head<3>() = rotation.transpose() * f.head<3>();
    r.tail<3>() = rotation.transpose() * (f.tail<3>() - translation.cross(f.head<3>()));
    return r;
  }
  // 4x4 homogeneous matrix.
  [[nodiscard]] Eigen::Matrix4d homogeneous() const {
    Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
    h.topLeftCorner<3, 3>() = rotation;
    h.topRightCorner<3, 1>() = translation;
    return h;
  }
};

// Spatial inertia of a rigid body in its own frame: mass, centre of mass `lever`, rotational
// inertia about the centre of mass (symmetric, expressed in the body frame's axes).
struct Inertia {
  double mass = 0.0;
  Vector3 lever = Vector3::Zero();
  Matrix3 rotational = Matrix3::Zero();

  [[nodiscard]] static Inertia zero() { return {}; }
  // Momentum of a body moving with twist v: Y v.
  [[nodiscard]] Force apply(const Motion& v) const {
    Force f;
    f.head<3>() = mass * (v.head<3>() - lever.cross(v.tail<3>()));
    f.tail<3>() = rotational * v.tail<3>() + lever.cross(f.head<3>());
    return f;
  }
  // The 6x6 matrix of apply().
  [[nodiscard]] Matrix6 matrix() const;
  // This inertia expressed in frame a when it is given in frame b (aMb).
  [[nodiscard]] Inertia transformed(const SE3& aMb) const {
    return {mass, aMb.act_point(lever), aMb.rotation * rotational * aMb.rotation.transpose()};
  }
  // Sum of two inertias expressed in the same frame (parallel-axis theorem).
  [[nodiscard]] Inertia operator+(const Inertia& other) const;
};

}  // namespace ffmpc::multibody
