#pragma once
// Plain scalar 3-vectors for the short per-joint sweeps (internal header). With Eigen's Vector3d
// and 6-vector blocks, g++ 12 mixes 1- and 2-lane loads and stores of the same temporaries on the
// stack, and the stores fail to forward to the wider loads that follow (store-forwarding stalls
// dominate the column sweeps). Three named doubles stay in registers. The arithmetic is the same
// as the Eigen expressions it replaces, term by term.

#include "ffmpc/multibody/spatial.hpp"

namespace ffmpc::multibody::detail {

struct S3 {
  double x, y, z;
};

[[gnu::always_inline]] inline S3 load3(const double* p) {
  return {p[0], p[1], p[2]};
}
[[gnu::always_inline]] inline S3 load3(const Vector3& v) {
  return {v[0], v[1], v[2]};
}
[[gnu::always_inline]] inline void store3(double* p, const S3& a) {
  p[0] = a.x;
  p[1] = a.y;
  p[2] = a.z;
}
[[gnu::always_inline]] inline S3 operator+(const S3& a, const S3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
[[gnu::always_inline]] inline S3 operator-(const S3& a, const S3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
[[gnu::always_inline]] inline S3 operator*(double s, const S3& a) {
  return {s * a.x, s * a.y, s * a.z};
}
[[gnu::always_inline]] inline S3 cross(const S3& a, const S3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
[[gnu::always_inline]] inline double dot(const S3& a, const S3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
// R a and Rᵀ a for a column-major 3x3 R.
[[gnu::always_inline]] inline S3 mul(const Matrix3& R, const S3& a) {
  return {R(0, 0) * a.x + R(0, 1) * a.y + R(0, 2) * a.z,
          R(1, 0) * a.x + R(1, 1) * a.y + R(1, 2) * a.z,
          R(2, 0) * a.x + R(2, 1) * a.y + R(2, 2) * a.z};
}
[[gnu::always_inline]] inline S3 mul_transpose(const Matrix3& R, const S3& a) {
  return {R(0, 0) * a.x + R(1, 0) * a.y + R(2, 0) * a.z,
          R(0, 1) * a.x + R(1, 1) * a.y + R(2, 1) * a.z,
          R(0, 2) * a.x + R(1, 2) * a.y + R(2, 2) * a.z};
}

// A spatial motion or force as its two halves: [l; w] (linear / force first, as Motion, Force).
struct S6 {
  S3 l, w;
};

[[gnu::always_inline]] inline S6 load6(const double* p) {
  return {load3(p), load3(p + 3)};
}
[[gnu::always_inline]] inline void store6(double* p, const S6& a) {
  store3(p, a.l);
  store3(p + 3, a.w);
}
[[gnu::always_inline]] inline S6 operator+(const S6& a, const S6& b) {
  return {a.l + b.l, a.w + b.w};
}
[[gnu::always_inline]] inline S6 operator-(const S6& a, const S6& b) {
  return {a.l - b.l, a.w - b.w};
}
[[gnu::always_inline]] inline S6 operator*(double s, const S6& a) {
  return {s * a.l, s * a.w};
}
// v × m (motion cross motion), as cross_motion.
[[gnu::always_inline]] inline S6 cross_m(const S6& v, const S6& m) {
  return {cross(v.w, m.l) + cross(v.l, m.w), cross(v.w, m.w)};
}
// v ×* f (motion cross force), as cross_force.
[[gnu::always_inline]] inline S6 cross_f(const S6& v, const S6& f) {
  return {cross(v.w, f.l), cross(v.w, f.w) + cross(v.l, f.l)};
}
[[gnu::always_inline]] inline double dot(const S6& a, const S6& b) {
  return dot(a.l, b.l) + dot(a.w, b.w);
}

}  // namespace ffmpc::multibody::detail
