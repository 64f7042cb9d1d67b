// glint (BSD-3-Clause): range-only relative EKF baseline (see the header).
#include "estimator/ekf_pose_estimator.hpp"

#include <cmath>

namespace glint::estimator {

EkfPoseEstimator::EkfPoseEstimator(const PairwiseParams& params) : params_(params) {}

bool EkfPoseEstimator::update(const RangeStep& s, std::string* reject_reason) {
  const std::string why = checkRangeStep(s, started_ ? std::optional<double>(t_last_s_) : std::nullopt);
  if (reject_reason) *reject_reason = why;
  if (!why.empty()) return false;
  const bool have_dz = params_.height_sigma_m > 0.0 && s.z_i_m && s.z_j_m && std::isfinite(*s.z_i_m) &&
                       std::isfinite(*s.z_j_m);
  const double sd2 = params_.range_sigma_m * params_.range_sigma_m;
  if (!started_) {
    started_ = true;
    t_last_s_ = s.t_s;
    Eigen::Vector3d p0(s.range_m, 0.0, have_dz ? *s.z_j_m - *s.z_i_m : 0.0);
    if (params_.ekf_initial_p_m) p0 = *params_.ekf_initial_p_m;
    x_ << p0, params_.ekf_initial_yaw_rad.value_or(0.0);
    P_.setZero();
    P_.diagonal() << Eigen::Vector3d::Constant(std::pow(params_.ekf_initial_sigma_p_m, 2)),
        std::pow(params_.ekf_initial_sigma_yaw_rad, 2);
    num_ranges_ = 1;
    return true;
  }
  const double dt = s.t_s - t_last_s_;
  t_last_s_ = s.t_s;

  // Predict: ṗ = R(ψ)v_j − v_i − ω_i ẑ × p,  ψ̇ = ω_j − ω_i (zero when the velocities are in odometry frames).
  const double wi = s.yaw_rate_i_radps.value_or(0.0), wj = s.yaw_rate_j_radps.value_or(0.0);
  const double psi = x_(3);
  const Eigen::Matrix3d R = geometry::yawRotation(psi);
  Eigen::Matrix3d dR;
  dR << -std::sin(psi), -std::cos(psi), 0.0, std::cos(psi), -std::sin(psi), 0.0, 0.0, 0.0, 0.0;
  Eigen::Matrix3d Wx;
  Wx << 0.0, -wi, 0.0, wi, 0.0, 0.0, 0.0, 0.0, 0.0;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F.topLeftCorner<3, 3>() -= Wx * dt;
  F.block<3, 1>(0, 3) = dR * s.v_j_mps * dt;
  x_.head<3>() += (R * s.v_j_mps - s.v_i_mps - Wx * x_.head<3>()) * dt;
  x_(3) += (wj - wi) * dt;
  Eigen::Matrix4d Qn = Eigen::Matrix4d::Zero();
  Qn.topLeftCorner<3, 3>().diagonal().setConstant(2.0 * std::pow(params_.velocity_sigma_mps * dt, 2));
  Qn(3, 3) = std::pow(params_.ekf_yaw_random_walk_rad_per_sqrt_s, 2) * dt;
  P_ = F * P_ * F.transpose() + Qn;

  auto scalarUpdate = [&](const Eigen::Vector4d& H, double innov, double Rm) {
    const double S = H.dot(P_ * H) + Rm;
    const Eigen::Vector4d K = P_ * H / S;
    x_ += K * innov;
    const Eigen::Matrix4d IKH = Eigen::Matrix4d::Identity() - K * H.transpose();
    P_ = IKH * P_ * IKH.transpose() + Rm * K * K.transpose();  // Joseph form
  };
  const double rng = std::max(x_.head<3>().norm(), 1e-6);
  Eigen::Vector4d H = Eigen::Vector4d::Zero();
  H.head<3>() = x_.head<3>() / rng;
  const double innov = s.range_m - rng;
  const double S = H.dot(P_ * H) + sd2;
  const double alpha = std::exp(-dt / params_.tau_s);
  if (params_.ekf_gate_sigma > 0.0 && innov * innov > std::pow(params_.ekf_gate_sigma, 2) * S &&
      consecutive_gated_ < params_.outlier_max_consecutive) {
    ++num_gated_;
    ++consecutive_gated_;
    if (reject_reason) *reject_reason = "range gated as outlier by the EKF innovation test";
  } else {
    consecutive_gated_ = 0;
    scalarUpdate(H, innov, sd2);
    cost_ = alpha * cost_ + innov * innov;
    ++num_ranges_;
  }
  if (have_dz) {
    Eigen::Vector4d Hz = Eigen::Vector4d::Zero();
    Hz(2) = 1.0;
    scalarUpdate(Hz, (*s.z_j_m - *s.z_i_m) - x_(2), params_.height_sigma_m * params_.height_sigma_m);
  }
  return true;
}

PoseEstimate EkfPoseEstimator::estimate() {
  PoseEstimate est;
  est.num_ranges = num_ranges_;
  if (!started_) return est;
  est.valid = x_.allFinite();
  est.p_m = x_.head<3>();
  double yaw = geometry::wrapTwoPi(x_(3));
  if (yaw >= 2.0 * M_PI) yaw = 0.0;  // a tiny negative angle plus 2pi can round to 2pi
  est.yaw_rad = yaw;
  est.cov = P_;
  est.cost = cost_;
  est.heading_margin = 0.0;  // not defined for a filter
  return est;
}

}  // namespace glint::estimator
