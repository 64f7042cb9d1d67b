#include "estimator/sources/reflection_covariance.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace glint::estimator {

Eigen::Matrix3d consistentReflectionCovariance(const Eigen::Vector3d& p_G, const Eigen::Matrix3d& cloud_G, double z_o_m,
                                               double t_no_reflection_s, const ReflectionCovarianceParams& params) {
  const Eigen::Matrix3d sym = 0.5 * (cloud_G + cloud_G.transpose());
  if (!params.enabled || !p_G.allFinite() || !sym.allFinite()) return sym;
  const double range_m = p_G.norm();
  // Scaled along the cloud's principal axes (eigenvalues ascending: the last is the long axis).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym);
  if (eig.info() != Eigen::Success) return sym;
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector3d k(params.minor_scale, params.minor_scale, params.major_scale);
  const Eigen::Matrix3d scaled = eig.eigenvectors() * lambda.cwiseProduct(k).asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::Matrix3d F = lineOfSightBasis(p_G);
  Eigen::Matrix3d c = F.transpose() * scaled * F;  // line-of-sight frame
  const double su = std::sqrt(std::max(0.0, params.up_scale));
  c.row(2) *= su;
  c.col(2) *= su;
  // Height of the transmitter above the surface: the gap between the rays is about 2 h / R.
  const double h_m = std::max(0.1, (std::isfinite(z_o_m) ? z_o_m : 0.0) + p_G.z());
  const double sd_bearing = range_m * params.bearing_sigma_rad;
  double sd_depth = range_m * range_m / (2.0 * h_m) * params.gap_sigma_rad;
  const double grow = params.depth_growth_mps * std::max(0.0, std::isfinite(t_no_reflection_s) ? t_no_reflection_s : 0.0);
  const double sd_up = std::max(sd_bearing, range_m * params.elevation_sigma_rad);
  const Eigen::Vector3d floor_sd(std::max(sd_depth, params.min_sigma_m), std::max(sd_bearing, params.min_sigma_m),
                                 std::max(sd_up, params.min_sigma_m));
  // Floors added on the diagonal (what is missing up to each), positive semi-definite as c is.
  Eigen::Vector3d add = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) add(a) = std::max(0.0, floor_sd(a) * floor_sd(a) - c(a, a));
  add(0) += grow * grow;
  c += add.asDiagonal();
  return F * c * F.transpose();
}

}  // namespace glint::estimator

namespace glint::estimator {

// Measured on the scenario runs (fusion, reflection-indoor; docs/fusion.md): the cloud about twice
// too wide along its long axis and four to ten times (in variance) across it.
ReflectionCovarianceParams ReflectionCovarianceParams::indoor() {
  ReflectionCovarianceParams p;
  p.major_scale = 0.5;
  p.minor_scale = 0.2;
  p.up_scale = 0.2;
  p.bearing_sigma_rad = 0.05 * M_PI / 180.0;
  p.min_sigma_m = 0.005;
  p.depth_growth_mps = 0.3;
  return p;
}

// Over calm water (reflection-water): the long axis about 15 times too narrow (in standard
// deviation), the short ones about 1.5 times; the elevation off by about 1 deg (the slope tilts
// the reflected ray, and the cones' intersection moves across the direct cone).
ReflectionCovarianceParams ReflectionCovarianceParams::outdoor() {
  ReflectionCovarianceParams p;
  p.major_scale = 7.0;
  p.minor_scale = 1.8;
  p.up_scale = 0.1;
  p.bearing_sigma_rad = 0.05 * M_PI / 180.0;
  p.elevation_sigma_rad = 0.0;
  p.min_sigma_m = 0.01;
  p.depth_growth_mps = 1.0;
  return p;
}

}  // namespace glint::estimator
