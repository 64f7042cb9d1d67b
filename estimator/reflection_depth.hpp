// glint (BSD-3-Clause): time filtering of the reflection estimate's depth (range along its bearing).
//
// Why: the particle filter of reflection.hpp keeps a fraction of its particles redrawn from each
// frame's cone intersection (sensor resetting; without it the cloud collapses along the line of
// sight and drifts). That makes its range follow the frame's intersection almost frame by frame,
// hardly better than the per-frame intersection alone (test_reflection_range; figures:
// docs/estimator-tuning.md). Its bearing is precise (a direct measurement each
// frame), its depth is not: the cones meet at an angular gap of about 2 z_o / R, so an angular
// error e of the reflected ray (a surface slope s tilts it by ~2 s, and slopes wander over
// seconds) moves the range by R^2 / (2 z_o) * e. This filter smooths only the depth, with a
// constant-velocity Kalman filter on the range whose measurement noise is that geometric figure,
// and leaves the bearing to the particle filter.
//
// The particle filter already averages depth noise on the scale of its own cloud, so only the
// excess over pass_sigma_m is filtered: R_meas = max(0, sd^2 - pass_sigma^2). Below it (indoors,
// a few metres out: sd a few cm to decimetres) the filter passes the range through unchanged, and
// the gain falls continuously as the range grows (no switch, no jump). The variance is taken at
// the measured range: on white noise that weighs short measurements more (a bias short of the
// truth); at the predicted range, or with the state in 1/R, the filter is unbiased there but less
// accurate on the slope-driven tracks of test_reflection_range, which matter more.
#pragma once

#include <Eigen/Core>

namespace glint::estimator {

struct DepthSmootherParams {
  bool enabled = true;
  double accel_sigma_mps2 = 0.5;    // white acceleration along the line of sight
  double gap_sigma_rad = 0.007;     // angular error of the cones' gap: depth sd R^2 / (2 z_o) * this
  double pass_sigma_m = 0.6;        // depth sd the particle filter averages itself (passed through)
};

// One transmitter's range filter. Frames of message time; a reset on the particle filter's restart.
class DepthSmoother {
 public:
  explicit DepthSmoother(const DepthSmootherParams& p = {}) : p_(p) {}
  void reset() { init_ = false; }
  // A frame whose reflection measured the depth: the particle filter's range range_m (> 0) and
  // radial velocity (m/s), the camera z_o_m above the surface. Returns the filtered range.
  double update(double t_s, double range_m, double range_rate_mps, double z_o_m);
  // A frame without a depth measurement: the range predicted to t_s (unchanged state time).
  double predict(double t_s) const;
  bool initialized() const { return init_; }

 private:
  DepthSmootherParams p_;
  bool init_ = false;
  double t_s_ = 0.0;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();  // range m, range rate m/s
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Zero();
};

}  // namespace glint::estimator
