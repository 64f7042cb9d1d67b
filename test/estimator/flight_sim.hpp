// Synthetic two-agent flights for the pose estimator tests: each agent's velocity is an
// Ornstein–Uhlenbeck process in its own gravity-aligned odometry frame, held over each interval
// (the estimator's model), j's frame rotated by yaw_true about z relative to i's.
#pragma once

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "estimator/pose_estimator.hpp"
#include "geometry/rotation.hpp"

namespace glint::test {

struct FlightConfig {
  unsigned seed = 1;
  double duration_s = 30.0;
  double rate_hz = 10.0;
  double yaw_true_rad = 0.0;
  Eigen::Vector3d p0_m{3.0, 1.0, 0.5};  // j rel. i at t = 0, i's frame
  double sigma_range_m = 0.0;
  double sigma_vel_mps = 0.0;
  double outlier_fraction = 0.0;  // ranges made +1..+3 m too long
  double speed_mps = 0.6;         // stationary std of each horizontal velocity component
  double vertical_speed_mps = 0.2;
  bool heights = false;
};

struct Flight {
  std::vector<glint::estimator::RangeStep> steps;
  std::vector<Eigen::Vector3d> p_true_m;  // per step
  double yaw_true_rad = 0.0;
};

inline Flight simulateFlight(const FlightConfig& cfg) {
  std::mt19937_64 rng(cfg.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Flight fl;
  fl.yaw_true_rad = cfg.yaw_true_rad;
  const double dt = 1.0 / cfg.rate_hz;
  const int n = static_cast<int>(std::lround(cfg.duration_s * cfg.rate_hz)) + 1;
  const Eigen::Matrix3d T = glint::geometry::yawRotation(cfg.yaw_true_rad);
  Eigen::Vector3d pi(0.0, 0.0, 1.5), pj = pi + cfg.p0_m;  // both in i's frame
  Eigen::Vector3d vi = Eigen::Vector3d::Zero(), vj = Eigen::Vector3d::Zero();  // own frames
  const double theta = 0.5;  // OU mean reversion (1/s)
  const Eigen::Vector3d sd(cfg.speed_mps, cfg.speed_mps, cfg.vertical_speed_mps);
  for (int k = 0; k < n; ++k) {
    glint::estimator::RangeStep s;
    s.t_s = k * dt;
    if (k > 0) {
      for (int a = 0; a < 3; ++a) {
        vi(a) += -theta * vi(a) * dt + sd(a) * std::sqrt(2.0 * theta * dt) * n01(rng);
        vj(a) += -theta * vj(a) * dt + sd(a) * std::sqrt(2.0 * theta * dt) * n01(rng);
      }
      pi += vi * dt;
      pj += T * vj * dt;
      for (int a = 0; a < 3; ++a) {
        s.v_i_mps(a) = vi(a) + cfg.sigma_vel_mps * n01(rng);
        s.v_j_mps(a) = vj(a) + cfg.sigma_vel_mps * n01(rng);
      }
    }
    const Eigen::Vector3d rel = pj - pi;
    s.range_m = rel.norm() + cfg.sigma_range_m * n01(rng);
    if (cfg.outlier_fraction > 0.0 && u01(rng) < cfg.outlier_fraction) s.range_m += 1.0 + 2.0 * u01(rng);
    if (cfg.heights) {
      s.z_i_m = pi.z();
      s.z_j_m = pj.z();
    }
    fl.steps.push_back(s);
    fl.p_true_m.push_back(rel);
  }
  return fl;
}

inline double headingErrorDeg(double a_rad, double b_rad) {
  double d = std::remainder(a_rad - b_rad, 2.0 * M_PI);
  return std::abs(d) * 180.0 / M_PI;
}

}  // namespace glint::test
