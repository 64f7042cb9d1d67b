#include "estimator/sources/uwb_consistency.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

Eigen::Matrix4d UwbConsistency::check(int id, int64_t utime, const Eigen::Vector3d& p_m, const Eigen::Matrix4d& cov_in,
                                      const std::optional<RangeInput>& range) {
  Eigen::Matrix4d cov = 0.5 * (cov_in + cov_in.transpose());
  if (!params_.enabled || !p_m.allFinite() || !cov.allFinite()) return cov;
  if (self_id_ >= 0) cov = heights_.check(self_id_, id, utime, p_m.z(), cov);
  else cov(2, 2) = std::max(cov(2, 2), params_.min_height_var_m2);

  // Track: the jump from the previous pose beyond what the relative motion allows.
  auto [it, fresh] = tracks_.try_emplace(id);
  Track& t = it->second;
  if (!fresh && utime > t.utime) {
    const double dt_s = (utime - t.utime) * 1e-6;
    const double jump_m = (p_m - t.p_m).head<2>().norm();
    const double excess_m = std::max(0.0, jump_m - params_.max_relative_speed_mps * dt_s);
    t.jump_var_m2 = std::max(t.jump_var_m2 * std::exp(-dt_s / params_.hold_s), excess_m * excess_m);
  }
  if (fresh || utime > t.utime) {
    t.utime = utime;
    t.p_m = p_m;
  }
  cov(0, 0) += t.jump_var_m2;
  cov(1, 1) += t.jump_var_m2;

  // Range: the pose's distance against the observer's own range.
  const double dist_m = p_m.norm();
  if (range && std::isfinite(range->range_m) && range->range_m > 0 && dist_m > 1e-6 &&
      std::abs(static_cast<double>(utime - range->utime)) * 1e-6 <= params_.max_range_age_s) {
    const Eigen::Vector3d g = p_m / dist_m;
    const double var_m2 = g.dot(cov.topLeftCorner<3, 3>() * g) + params_.range_sigma_m * params_.range_sigma_m;
    const double miss_m = dist_m - range->range_m;
    if (miss_m * miss_m > params_.gate_sigma * params_.gate_sigma * var_m2) {
      const double lat_var_m2 = std::pow(params_.lateral_factor * miss_m, 2);
      cov(0, 0) += lat_var_m2;
      cov(1, 1) += lat_var_m2;
      cov.topLeftCorner<3, 3>() += miss_m * miss_m * g * g.transpose();
    }
  }
  return cov;
}

}  // namespace glint::estimator
