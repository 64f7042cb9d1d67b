#include "estimator/sources/marker_baseline_source.hpp"

#include <cmath>

namespace glint::estimator {

void MarkerBaselineSource::update(int id, int64_t frame_utime, const std::vector<Eigen::Vector3d>& direct_G,
                                  const Eigen::Matrix3d& R_LG) {
  Target& t = targets_[id];
  t.last_gated = true;
  t.last_invalid = false;
  if (direct_G.size() < 2) return;  // one marker: a bearing only
  const MarkerEstimate b = estimateFromMarkers(direct_G, params_.baseline);
  t.last_invalid = !b.valid;
  if (!(b.valid && b.has_position && b.position_m.allFinite())) return;
  if (b.angle_rad < params_.min_angle_sigmas * b.angle_sigma_rad) return;  // spacing not measured: gated
  t.last_gated = false;
  t.p_L_m.emplace_back(frame_utime, R_LG * b.position_m);
  t.cov_L_m2 = R_LG * b.covariance_m2 * R_LG.transpose();
}

std::optional<MarkerBaselineEstimate> MarkerBaselineSource::takePeriod(int id, int64_t now_utime) {
  const auto it = targets_.find(id);
  if (it == targets_.end() || it->second.p_L_m.empty()) return std::nullopt;
  Target& t = it->second;
  const int64_t max_age_us = static_cast<int64_t>(params_.max_age_s * 1e6);
  // The mean of the period's per-frame estimates, stamped at their mean time.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double t_sum = 0;
  for (const auto& [u, p] : t.p_L_m) {
    sum += p;
    t_sum += static_cast<double>(u);
  }
  const double n = static_cast<double>(t.p_L_m.size());
  const int64_t newest = t.p_L_m.back().first;
  t.p_L_m.clear();
  if (now_utime - newest > max_age_us) return std::nullopt;
  MarkerBaselineEstimate e;
  e.utime = static_cast<int64_t>(std::llround(t_sum / n));
  e.p_m = sum / n;
  e.cov_m2 = t.cov_L_m2;
  e.frames = static_cast<int>(n);
  e.age_s = (now_utime - newest) * 1e-6;
  return e;
}

SourceStatus MarkerBaselineSource::status(int id, int64_t now_utime) const {
  SourceStatus s;
  const auto it = targets_.find(id);
  if (it == targets_.end()) return s;
  const Target& t = it->second;
  s.gated = t.last_gated;
  if (t.p_L_m.empty()) {
    s.reason = t.last_invalid ? SourceReason::kRejected
                              : (t.last_gated ? SourceReason::kBearingOnly : SourceReason::kNoEstimate);
    return s;
  }
  const int64_t newest = t.p_L_m.back().first;
  s.age_s = (now_utime - newest) * 1e-6;
  s.valid = now_utime - newest <= static_cast<int64_t>(params_.max_age_s * 1e6);
  s.reason = s.valid ? SourceReason::kOk : SourceReason::kStale;
  return s;
}

}  // namespace glint::estimator
