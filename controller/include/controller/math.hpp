#pragma once
/// Small geometry helpers shared by the controller parts. Header-only, allocation-free.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace wabench::controller {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
inline Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

/// Rotation matrix of a rotation vector (axis times angle [rad]), as RTDE poses carry it.
inline Mat3 rotation_from_rotvec(const Vec3& rotvec) {
  const double angle = rotvec.norm();
  if (angle < 1e-12) return Mat3::Identity() + skew(rotvec);
  return Eigen::AngleAxisd(angle, rotvec / angle).toRotationMatrix();
}

/// Rotation vector of a rotation matrix; the angle lies in [0, pi].
inline Vec3 rotvec_from_rotation(const Mat3& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.axis() * aa.angle();
}

template <typename Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

/// The part of v normal to the unit vector `unit` (e.g. v's horizontal part for unit = up).
inline Vec3 normal_part(const Vec3& v, const Vec3& unit) {
  return v - v.dot(unit) * unit;
}

/// Scales v down so that its norm does not exceed limit (limit >= 0).
inline Vec3 clamp_norm(const Vec3& v, double limit) {
  const double n = v.norm();
  return (n > limit && n > 0.0) ? Vec3(v * (limit / n)) : v;
}

}  // namespace wabench::controller
