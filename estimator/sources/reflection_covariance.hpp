// A reflection covariance consistent with the estimate's actual error. The particle cloud's
// scatter (ReflectionEstimator::estimate) is the filter's belief, not its error: the cloud is
// resampled towards the Cauchy kernel's peak and roughened, so its width along each axis follows
// the kernel and the roughening rather than the measurement geometry (measured in the scenario
// runs: indoors about three times too wide, over water too narrow along the line of sight).
//
// The error has a structure in the line-of-sight frame (depth d along the bearing, lateral l
// horizontal, the third axis u): the bearing is a direct per-frame measurement (error ~ R times a
// fraction of a degree), the depth comes from the small angular gap between the direct and the
// reflected ray, 2 h / R for a transmitter h above the surface, so its error grows as R^2 / (2 h)
// times the gap's angular error (on water the surface slope tilts the reflected ray too).
// The model: the cloud's covariance scaled along its principal axes — the long one (where the
// two cones leave the position open: the depth, tilted towards the reflected ray) by one
// constant, the two short ones (the bearing) by another —, then floored in the line-of-sight
// frame by the geometric values, the depth floor grown while no reflection is seen. All in G
// here; the source rotates the result into L_i. The constants per preset were measured on the
// scenario runs (docs/fusion.md): indoors the cloud is too wide, over water far too narrow along
// its long axis (the surface slope moves the reflected ray; the cloud does not know it).
#pragma once

#include <Eigen/Core>

#include "geometry/line_of_sight.hpp"

namespace glint::estimator {

struct ReflectionCovarianceParams {
  bool enabled = true;
  // Scales of the cloud's variance along its long principal axis and its two short ones.
  double major_scale = 1.0;
  double minor_scale = 1.0;
  // Then the variance along the line-of-sight frame's up axis scaled by this (the short axes mix
  // lateral and up; indoors the cloud is far wider in height than the error).
  double up_scale = 1.0;
  // Floors: the bearing's angular error (lateral and up: R * sigma) and the gap's (depth:
  // R^2 / (2 h) * sigma), rad; plus an absolute floor, m.
  double bearing_sigma_rad = 0.0;
  double elevation_sigma_rad = 0.0;  // the up axis' (when larger: over water the slope moves it)
  double gap_sigma_rad = 0.0;
  double min_sigma_m = 0.0;
  // Frames since the last reflection (direct-only updates): the depth is not measured; its
  // variance grows by (depth_growth_mps * t)^2 over the time t without a reflection.
  double depth_growth_mps = 0.0;

  // Identity (the cloud's covariance as it is): enabled = false.
  static ReflectionCovarianceParams raw() { return ReflectionCovarianceParams{false}; }
  static ReflectionCovarianceParams indoor();   // the indoor preset (ReflectionParams::indoor)
  static ReflectionCovarianceParams outdoor();  // over water (ReflectionParams::outdoor)
};

// The line-of-sight frame of p (frame G or L_i; z up): columns depth, lateral (horizontal), up-ish.
using geometry::lineOfSightBasis;

// The consistent covariance (frame G) of the estimate p_G (camera frame G, z up) with the cloud's
// covariance cloud_G, z_o_m the camera's height above the surface, t_no_reflection_s the time
// since the last frame with a reflection.
Eigen::Matrix3d consistentReflectionCovariance(const Eigen::Vector3d& p_G, const Eigen::Matrix3d& cloud_G, double z_o_m,
                                               double t_no_reflection_s, const ReflectionCovarianceParams& params);

}  // namespace glint::estimator
