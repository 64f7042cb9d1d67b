// Antennas off the body origin. A UWB range is measured between two antennas (tags), not between
// two body origins; an antenna at lever arm l (body frame) of an aircraft with heading ψ(t) in its
// own frame L sits at x_body(t) + Rz(ψ(t))·l in L. The estimators fold this into what they
// already integrate: the joint refinement's displacements D_a(t) become those of the antennas
// (D_a(t) − Rz(ψ_a(t))·l), the pairwise estimators follow the antenna-to-antenna vector (a change
// of antenna or heading between two ranges is extra motion) and move their estimate from the
// antennas to the bodies when it is read. The unknowns stay the bodies' poses.
//
// Roll and pitch are not broadcast and are neglected: at 5° of tilt a 0.2 m lever arm moves by
// under 2 cm.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

#include "geometry/rotation.hpp"

namespace glint::estimator {

// The lever arm of a tag (body frame) in the own frame L at heading yaw_rad (z up: tilt neglected).
inline Eigen::Vector3d leverArmInOwnFrame(const Eigen::Vector3d& lever_body_m, double yaw_rad) {
  return geometry::rotZ(yaw_rad, lever_body_m);
}

// The heading at utime between two broadcasts (t0, yaw0) and (t1, yaw1), the short way round;
// clamped to the interval.
inline double headingAt(int64_t t0_utime, double yaw0_rad, int64_t t1_utime, double yaw1_rad, int64_t utime) {
  if (t1_utime <= t0_utime || utime >= t1_utime) return yaw1_rad;
  if (utime <= t0_utime) return yaw0_rad;
  const double u = static_cast<double>(utime - t0_utime) / static_cast<double>(t1_utime - t0_utime);
  return geometry::lerpAngle(yaw0_rad, yaw1_rad, u);
}

}  // namespace glint::estimator
