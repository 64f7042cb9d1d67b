#include "estimator/sources/uwb_source.hpp"

#include <cmath>

namespace glint::estimator {

std::vector<std::string> UwbSource::addAgentState(const AgentStateSample& state) {
  auto reasons = swarm_.addAgentState(state);
  if (state.id == selfId()) {
    for (const auto& r : state.ranges) {
      if (!std::isfinite(r.range_m) || !(r.range_m > 0)) continue;
      const int other = r.id_a == state.id ? r.id_b : (r.id_b == state.id ? r.id_a : -1);
      if (other >= 0 && other != state.id) range_rate_.add(other, r.utime);
    }
  }
  return reasons;
}

Eigen::Matrix4d UwbSource::covariance(const NeighbourPose& n) const {
  return consistentUwbCovariance(n.pose.cov, range_rate_.rateHz(n.id, now_utime_), cov_params_);
}

const std::vector<NeighbourPose>& UwbSource::update(int64_t now_utime) {
  now_utime_ = now_utime;
  estimates_ = swarm_.estimates(now_utime);
  return estimates_;
}

std::optional<UwbInput> UwbSource::input(const NeighbourPose& n) const {
  if (!n.pose.valid || n.stale) return std::nullopt;
  UwbInput u;
  u.utime = n.utime >= 0 ? n.utime : now_utime_;  // a joint pose refers to t_N, up to joint.max_lag_s back
  u.p_m = n.pose.p_m;
  u.yaw_rad = n.pose.yaw_rad;
  u.cov = covariance(n);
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
