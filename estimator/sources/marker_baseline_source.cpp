#include "estimator/sources/marker_baseline_source.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace glint::estimator {

namespace {

// The pair of bearings farthest apart (G: z up) separated more in elevation than the arms allow
// (the arms lie in the body plane: the vertical part of their spacing is tan(tilt) of the
// horizontal one at most). Over water a reflection taken for a direct marker sits below the
// transmitter by about 2 h / d rad: its "spacing" is the height, not the arms'.
bool apartVertically(const std::vector<Eigen::Vector3d>& bearings, double max_ratio) {
  double best = -1.0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < bearings.size(); ++i)
    for (std::size_t j = i + 1; j < bearings.size(); ++j) {
      if (!(bearings[i].norm() > 1e-12 && bearings[j].norm() > 1e-12)) continue;
      const Eigen::Vector3d u = bearings[i].normalized(), v = bearings[j].normalized();
      const double ang = std::atan2(u.cross(v).norm(), u.dot(v));
      if (ang > best) best = ang, a = u, b = v;
    }
  if (!(best > 0.0) || !a.allFinite() || !b.allFinite()) return false;
  const double d_el = std::abs(std::asin(std::clamp(a.z(), -1.0, 1.0)) - std::asin(std::clamp(b.z(), -1.0, 1.0)));
  const Eigen::Vector2d ha = a.head<2>(), hb = b.head<2>();
  const double cos_el = std::sqrt(std::max(0.0, 1.0 - 0.25 * (a.z() + b.z()) * (a.z() + b.z())));
  const double d_az = std::abs(std::atan2(ha.x() * hb.y() - ha.y() * hb.x(), ha.dot(hb))) * cos_el;
  return d_el > max_ratio * d_az;
}

}  // namespace

void MarkerBaselineSource::update(int id, int64_t frame_utime, const std::vector<Eigen::Vector3d>& direct_G,
                                  const Eigen::Matrix3d& R_LG) {
  Target& t = targets_[id];
  t.last_gated = true;
  t.last_invalid = false;
  if (direct_G.size() < 2) return;  // one marker: a bearing only
  if (apartVertically(direct_G, params_.max_vertical_ratio)) return;  // not the arms' spacing: gated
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
