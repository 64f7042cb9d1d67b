// glint (BSD-3-Clause): UVDAR-like marker-spacing baseline (see marker_baseline.hpp).
#include "estimator/marker_baseline.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace glint::estimator {

namespace {
double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a.b: accurate for the sub-degree angles of distant markers.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}
}  // namespace

double rangeFromSpacing(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing_m) {
  const double phi = angleBetween(a.normalized(), b.normalized());
  return spacing_m / (2.0 * std::tan(0.5 * phi));
}

MarkerEstimate estimateFromMarkers(const std::vector<Eigen::Vector3d>& bearings,
                                   const MarkerBaselineParams& p) {
  MarkerEstimate e;
  e.markers = static_cast<int>(bearings.size());
  if (bearings.empty()) {
    e.reason = "no markers";
    return e;
  }
  std::vector<Eigen::Vector3d> u;
  u.reserve(bearings.size());
  for (const auto& b : bearings) {
    if (!b.allFinite()) {
      e.reason = "marker bearing is not finite";
      return e;
    }
    const double n = b.norm();
    if (!(n > 1e-12)) {
      e.reason = "marker bearing has zero length";
      return e;
    }
    u.push_back(b / n);
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : u) c += v;
  if (!(c.norm() > 1e-9)) {
    e.reason = "marker bearings cancel out";
    return e;
  }
  e.valid = true;
  e.bearing = c.normalized();

  // The pair farthest apart carries the known spacing.
  double phi = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i)
    for (std::size_t j = i + 1; j < u.size(); ++j) phi = std::max(phi, angleBetween(u[i], u[j]));
  if (u.size() < 2 || phi < p.min_angle_rad) {
    e.reason = u.size() < 2 ? "one marker: bearing only" : "markers merged: bearing only";
    return e;
  }
  e.has_position = true;
  e.range_m = p.marker_spacing_m / (2.0 * std::tan(0.5 * phi));
  e.position_m = e.range_m * e.bearing;
  const double frac = u.size() >= 3 ? p.range_sigma_frac_three : p.range_sigma_frac_two;
  e.angle_rad = phi;
  e.angle_sigma_rad = std::sqrt(2.0) * p.bearing_sigma_rad;
  // The model's fraction and the angle's error (d ~ s / phi: relative error sigma_phi / phi).
  const double sr = e.range_m * std::hypot(frac, e.angle_sigma_rad / phi), sb = p.bearing_sigma_rad * e.range_m;
  const Eigen::Matrix3d along = e.bearing * e.bearing.transpose();
  e.covariance_m2 = sr * sr * along + sb * sb * (Eigen::Matrix3d::Identity() - along);
  return e;
}

}  // namespace glint::estimator
