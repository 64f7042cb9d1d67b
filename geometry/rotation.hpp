// Rotations about the vertical and angle arithmetic, once for every room. Frames are
// gravity-aligned (z up), so a heading is a rotation about z; see docs/frames.md.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace glint::geometry {

inline constexpr double kPi = 3.14159265358979323846;

// R_z(yaw): rotates a vector of a frame with heading yaw into the reference frame.
inline Eigen::Matrix3d yawRotation(double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  Eigen::Matrix3d r;
  r << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return r;
}

// dR_z/dyaw.
inline Eigen::Matrix3d yawRotationDerivative(double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  Eigen::Matrix3d r;
  r << -s, -c, 0.0, c, -s, 0.0, 0.0, 0.0, 0.0;
  return r;
}

// R_z(yaw) v, without forming the matrix (z passes through).
inline Eigen::Vector3d rotZ(double yaw_rad, const Eigen::Vector3d& v) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// The angle in (-pi, pi]; non-finite input passes through.
inline double wrapAngle(double angle_rad) {
  if (!std::isfinite(angle_rad)) return angle_rad;
  double a = std::fmod(angle_rad + kPi, 2.0 * kPi);  // (-2pi, 2pi)
  if (a <= 0.0) a += 2.0 * kPi;                      // (0, 2pi]
  return a - kPi;                                    // (-pi, pi]
}

// The angle in [0, 2pi).
inline double wrapTwoPi(double angle_rad) {
  double a = std::fmod(angle_rad, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a;
}

// From a towards b by the fraction u along the shorter arc.
inline double lerpAngle(double a_rad, double b_rad, double u) {
  return a_rad + u * std::remainder(b_rad - a_rad, 2.0 * kPi);
}

// SplitMix64: a stateless 64-bit hash, for seeds and per-id phases that must not depend on order.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace glint::geometry
