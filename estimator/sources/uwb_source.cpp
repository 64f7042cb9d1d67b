#include "estimator/sources/uwb_source.hpp"

namespace glint::estimator {

const std::vector<NeighbourPose>& UwbSource::update(int64_t now_utime) {
  now_utime_ = now_utime;
  estimates_ = swarm_.estimates(now_utime);
  return estimates_;
}

std::optional<UwbInput> UwbSource::input(const NeighbourPose& n) const {
  if (!n.pose.valid || n.stale) return std::nullopt;
  UwbInput u;
  u.utime = now_utime_;  // the message time (a joint pose refers to t_N, up to joint_max_lag_s back)
  u.p_m = n.pose.p_m;
  u.yaw_rad = n.pose.yaw_rad;
  u.cov = n.pose.cov;
  u.cost = n.pose.cost;
  u.heading_margin = n.pose.heading_margin;
  u.num_measurements = n.pose.num_ranges;
  return u;
}

SourceStatus UwbSource::status(const NeighbourPose& n) {
  SourceStatus s;
  s.age_s = n.age_s;
  s.valid = n.pose.valid && !n.stale;
  s.reason = n.stale ? SourceReason::kStale : (n.pose.valid ? SourceReason::kOk : SourceReason::kNoEstimate);
  return s;
}

}  // namespace glint::estimator
