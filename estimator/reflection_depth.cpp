#include "estimator/reflection_depth.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

double DepthSmoother::update(double t_s, double range_m, double range_rate_mps, double z_o_m) {
  if (!p_.enabled || !std::isfinite(range_m) || !(range_m > 0.0) || !(z_o_m > 0.0) || !std::isfinite(t_s)) {
    init_ = false;
    return range_m;
  }
  const double sd_m = range_m * range_m / (2.0 * z_o_m) * p_.gap_sigma_rad;
  const double r_meas = std::max(0.0, sd_m * sd_m - p_.pass_sigma_m * p_.pass_sigma_m);
  const double rate = std::isfinite(range_rate_mps) ? range_rate_mps : 0.0;
  const double dt = t_s - t_s_;
  if (!init_ || !(dt >= 0.0)) {
    x_ << range_m, rate;
    P_ << r_meas, 0.0, 0.0, 1.0;
    init_ = true;
    t_s_ = t_s;
    return range_m;
  }
  Eigen::Matrix2d F;
  F << 1.0, dt, 0.0, 1.0;
  Eigen::Matrix2d Q;
  const double dt2 = dt * dt;
  Q << 0.25 * dt2 * dt2, 0.5 * dt2 * dt, 0.5 * dt2 * dt, dt2;
  Q *= p_.accel_sigma_mps2 * p_.accel_sigma_mps2;
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  t_s_ = t_s;
  if (r_meas <= 0.0) {
    // Within what the particle filter averages itself: the range as measured, the rate kept.
    x_(0) = range_m;
    P_(0, 0) = P_(0, 1) = P_(1, 0) = 0.0;
    return range_m;
  }
  const double s = P_(0, 0) + r_meas;
  const Eigen::Vector2d k = P_.col(0) / s;
  x_ += k * (range_m - x_(0));
  P_ -= k * P_.row(0);
  P_ = 0.5 * (P_ + P_.transpose());
  if (!x_.allFinite() || !(x_(0) > 0.0)) {  // never an absurd range: start over from the measurement
    init_ = false;
    return range_m;
  }
  return x_(0);
}

double DepthSmoother::predict(double t_s) const {
  if (!init_) return 0.0;
  const double dt = std::max(0.0, t_s - t_s_);
  return std::max(1e-3, x_(0) + x_(1) * dt);
}

}  // namespace glint::estimator
