#include "estimator/swarm_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

SwarmEstimator::SwarmEstimator(int self_id, SwarmEstimatorParams params)
    : self_id_(self_id), params_(std::move(params)) {
  if (!makePairwiseEstimator(params_.kind, params_.pairwise))
    throw std::invalid_argument("unknown estimator kind '" + params_.kind + "' (aml or ekf)");
}

SwarmEstimator::Pair& SwarmEstimator::pair(int neighbour_id) {
  auto it = pairs_.find(neighbour_id);
  if (it == pairs_.end()) {
    it = pairs_.emplace(neighbour_id, Pair{}).first;
    it->second.estimator = makePairwiseEstimator(params_.kind, params_.pairwise);
  }
  return it->second;
}

std::vector<std::string> SwarmEstimator::addAgentState(const AgentStateSample& state) {
  std::vector<std::string> reasons;
  if (!state.vel_mps.allFinite() || !std::isfinite(state.height_m)) {
    reasons.push_back("agent state with a non-finite velocity or height");
    return reasons;
  }
  AgentTrack& track = tracks_[state.id];
  if (state.utime <= track.covered_utime) {
    reasons.push_back("agent state out of order");
    return reasons;
  }
  // The first broadcast covers one nominal period (its velocity is the mean over it).
  const int64_t start = track.covered_utime >= 0 ? track.covered_utime : state.utime - 100000;
  track.segments.push_back(Segment{start, state.utime, state.vel_mps, state.height_m});
  track.covered_utime = state.utime;
  latest_utime_ = std::max(latest_utime_, state.utime);

  if (state.id == self_id_) {
    for (const auto& r : state.ranges) {
      const int other = r.id_a == self_id_ ? r.id_b : (r.id_b == self_id_ ? r.id_a : -1);
      if (other < 0 || other == self_id_) continue;  // not ours
      if (!std::isfinite(r.range_m) || r.range_m <= 0) {
        reasons.push_back("range not finite or not positive");
        continue;
      }
      Pair& p = pair(other);
      if (r.utime <= p.newest_range_utime) {
        reasons.push_back("range out of order");
        continue;
      }
      p.newest_range_utime = r.utime;
      p.queue.push_back(r);
    }
  }
  processQueue(&reasons);
  return reasons;
}

bool SwarmEstimator::meanVelocity(const AgentTrack& track, int64_t from_utime, int64_t to_utime,
                                  Eigen::Vector3d* vel_mps, double* height_m) const {
  if (track.segments.empty() || to_utime > track.covered_utime) return false;
  Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();
  double height = track.segments.front().height_m;
  for (const auto& s : track.segments) {
    if (s.start_utime < to_utime) height = s.height_m;  // the broadcast covering to_utime
    const int64_t a = std::max(from_utime, s.start_utime), b = std::min(to_utime, s.end_utime);
    if (b > a) displacement_m += s.vel_mps * ((b - a) * 1e-6);
  }
  // Before the first broadcast: hold its velocity.
  if (from_utime < track.segments.front().start_utime) {
    const int64_t b = std::min(to_utime, track.segments.front().start_utime);
    displacement_m += track.segments.front().vel_mps * ((b - from_utime) * 1e-6);
  }
  const double dt_s = (to_utime - from_utime) * 1e-6;
  *vel_mps = dt_s > 0 ? Eigen::Vector3d(displacement_m / dt_s) : track.segments.back().vel_mps;
  if (dt_s <= 0) {
    for (const auto& s : track.segments)
      if (s.start_utime < to_utime && to_utime <= s.end_utime) *vel_mps = s.vel_mps;
  }
  *height_m = height;
  return true;
}

void SwarmEstimator::processQueue(std::vector<std::string>* reasons) {
  const auto self_it = tracks_.find(self_id_);
  if (self_it == tracks_.end()) return;
  const int64_t stale_us = static_cast<int64_t>(params_.stale_after_s * 1e6);
  for (auto& [other, p] : pairs_) {
    const auto other_it = tracks_.find(other);
    while (!p.queue.empty()) {
      const RangeSample r = p.queue.front();
      if (self_it->second.covered_utime < r.utime) break;  // wait for own velocity
      if (other_it == tracks_.end() || other_it->second.covered_utime < r.utime) {
        // The neighbour's broadcast is late: wait, unless it is so late that it went stale.
        if (latest_utime_ - r.utime <= stale_us) break;
        p.queue.pop_front();
        reasons->push_back("range dropped: no velocity from the neighbour");
        continue;
      }
      p.queue.pop_front();
      const int64_t from = p.last_range_utime >= 0 ? p.last_range_utime : r.utime;
      RangeStep step;
      step.t_s = r.utime * 1e-6;
      step.range_m = r.range_m;
      double z_i = 0, z_j = 0;
      if (!meanVelocity(self_it->second, from, r.utime, &step.v_i_mps, &z_i) ||
          !meanVelocity(other_it->second, from, r.utime, &step.v_j_mps, &z_j))
        continue;
      if (params_.use_heights) {
        step.z_i_m = z_i;
        step.z_j_m = z_j;
      }
      std::string why;
      if (!p.estimator->update(step, &why)) {
        reasons->push_back(why.empty() ? "range rejected by the estimator" : why);
        continue;
      }
      p.last_range_utime = r.utime;
    }
  }
  // Forget velocity no pending or future range can need (keep 5 s of margin).
  int64_t keep_from = latest_utime_ - 5000000;
  for (const auto& [id, p] : pairs_) {
    if (p.last_range_utime >= 0) keep_from = std::min(keep_from, p.last_range_utime);
    if (!p.queue.empty()) keep_from = std::min(keep_from, p.queue.front().utime);
  }
  for (auto& [id, track] : tracks_)
    while (track.segments.size() > 2 && track.segments[1].end_utime < keep_from) track.segments.pop_front();
}

std::vector<NeighbourPose> SwarmEstimator::estimates(int64_t now_utime) {
  std::vector<NeighbourPose> out;
  const int64_t stale_us = static_cast<int64_t>(params_.stale_after_s * 1e6);
  for (auto& [id, p] : pairs_) {
    NeighbourPose n;
    n.id = id;
    n.pose = p.estimator->estimate();
    const int64_t last = p.last_range_utime;
    n.age_s = last >= 0 ? (now_utime - last) * 1e-6 : 0.0;
    const auto track = tracks_.find(id);
    const bool silent = track == tracks_.end() || now_utime - track->second.covered_utime > stale_us;
    n.stale = last < 0 || now_utime - last > stale_us || silent;
    out.push_back(n);
  }
  return out;
}

}  // namespace glint::estimator
