// The line-of-sight frame of a relative position: where range-and-bearing sensors have their
// natural axes (depth along the sight line, lateral horizontal, the third "up-ish"). Used to state
// and check covariances per axis (docs/fusion.md).
#pragma once

#include <Eigen/Geometry>

namespace glint::geometry {

// Columns: depth (p's direction), lateral (horizontal, left of the line of sight), and their cross
// product (up when p is level). p in any frame with z up (G, L_i); the identity for p ≈ 0.
inline Eigen::Matrix3d lineOfSightBasis(const Eigen::Vector3d& p_m) {
  Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
  if (!(p_m.norm() > 1e-9)) return f;
  const Eigen::Vector3d d = p_m.normalized();
  Eigen::Vector3d lat = Eigen::Vector3d::UnitZ().cross(d);
  if (lat.norm() < 1e-9) lat = Eigen::Vector3d::UnitY();  // straight up or down
  lat.normalize();
  f.col(0) = d;
  f.col(1) = lat;
  f.col(2) = d.cross(lat);
  return f;
}

}  // namespace glint::geometry
