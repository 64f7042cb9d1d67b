#include "estimator/pairwise_bank.hpp"

#include <algorithm>

#include "geometry/rotation.hpp"

namespace glint::estimator {

PairwiseBank::PairwiseBank(int self_id, EstimatorKind kind, PairwiseParams params, bool use_heights)
    : self_id_(self_id), kind_(kind), params_(std::move(params)), use_heights_(use_heights) {}

PairwiseBank::Pair& PairwiseBank::pair(int neighbour_id) {
  auto it = pairs_.find(neighbour_id);
  if (it == pairs_.end()) {
    it = pairs_.emplace(neighbour_id, Pair{}).first;
    it->second.estimator = makePairwiseEstimator(kind_, params_);
  }
  return it->second;
}

void PairwiseBank::noteRanged(int id, int64_t utime) {
  int64_t& newest = newest_ranged_utime_.try_emplace(id, utime).first->second;
  newest = std::max(newest, utime);
}

int64_t PairwiseBank::newestRanged(int id) const {
  const auto it = newest_ranged_utime_.find(id);
  return it != newest_ranged_utime_.end() ? it->second : int64_t{-1};
}

bool PairwiseBank::enqueue(int other, const RangeSample& r) {
  Pair& p = pair(other);
  if (r.utime <= p.newest_range_utime) return false;
  p.newest_range_utime = r.utime;
  p.queue.push_back(r);
  return true;
}

void PairwiseBank::feed(const VelocityHistory& history, int64_t latest_utime, int64_t stale_us, int64_t history_us,
                        std::vector<std::string>* reasons, RobustRangeCounts* counts) {
  const AgentTrack* self = history.find(self_id_);
  if (self == nullptr) return;
  for (auto& [other, p] : pairs_) {
    if (p.queue.empty()) continue;  // most pairs, most of the time: no lookup for them
    const AgentTrack* neighbour = history.find(other);
    while (!p.queue.empty()) {
      const RangeSample r = p.queue.front();
      if (self->covered_utime < r.utime) break;  // wait for own velocity
      if (neighbour == nullptr || neighbour->covered_utime < r.utime) {
        // The neighbour's broadcast is late: wait, unless it is so late that it went stale.
        if (latest_utime - r.utime <= stale_us) break;
        p.queue.pop_front();
        reasons->push_back("range dropped: no velocity from the neighbour");
        continue;
      }
      p.queue.pop_front();
      if (p.last_range_utime >= 0 && r.utime - p.last_range_utime > history_us) {
        // Not ranged for longer than the velocity history is kept for it: the pair starts afresh
        // (what it knew weighs exp(−60 s / τ) by now anyway).
        p.estimator = makePairwiseEstimator(kind_, params_);
        p.last_range_utime = -1;
      }
      const int64_t from = p.last_range_utime >= 0 ? p.last_range_utime : r.utime;
      RangeStep step;
      step.t_s = r.utime * 1e-6;
      step.range_m = r.range_m;
      double z_i = 0, z_j = 0;
      if (!VelocityHistory::meanVelocity(*self, from, r.utime, &step.v_i_mps, &z_i) ||
          !VelocityHistory::meanVelocity(*neighbour, from, r.utime, &step.v_j_mps, &z_j))
        continue;
      // The estimator follows the antennas: a change of antenna or heading since the last range
      // moves them, as a velocity over the interval (none to spread it over: the jump is lost).
      const bool self_first = r.id_a == self_id_;
      const Eigen::Vector3d lever_i = history.leverAt(*self, r.utime, self_first ? r.tag_a : r.tag_b);
      const Eigen::Vector3d lever_j = history.leverAt(*neighbour, r.utime, self_first ? r.tag_b : r.tag_a);
      const double dt_s = (r.utime - from) * 1e-6;
      if (p.last_range_utime >= 0 && dt_s > 1e-3) {
        step.v_i_mps += (lever_i - p.lever_self_m) / dt_s;
        step.v_j_mps += (lever_j - p.lever_other_m) / dt_s;
      }
      if (use_heights_) {
        step.z_i_m = z_i + lever_i.z();
        step.z_j_m = z_j + lever_j.z();
      }
      std::string why;
      if (!p.estimator->update(step, &why)) {
        reasons->push_back(why.empty() ? "range rejected by the estimator" : why);
        continue;
      }
      ++counts->pairwise_ranges;
      if (!why.empty()) ++counts->pairwise_gated;  // used for the odometry, the range gated
      p.last_range_utime = r.utime;
      p.lever_self_m = lever_i;
      p.lever_other_m = lever_j;
    }
  }
}

int64_t PairwiseBank::neededFrom(int64_t keep_from, int64_t pair_keep_from) const {
  for (const auto& [id, p] : pairs_) {
    if (p.last_range_utime >= pair_keep_from) keep_from = std::min(keep_from, p.last_range_utime);
    if (!p.queue.empty()) keep_from = std::min(keep_from, p.queue.front().utime);
  }
  return keep_from;
}

PoseEstimate PairwiseBank::estimate(int id) const {
  const Pair& pr = pairs_.at(id);
  PoseEstimate pose = pr.estimator->estimate();
  // Antenna-to-antenna → body-to-body (the lever arms of the latest range, L_self and L_j).
  if (pose.valid) pose.p_m += pr.lever_self_m - geometry::rotZ(pose.yaw_rad, pr.lever_other_m);
  return pose;
}

void PairwiseBank::forget(int id) {
  pairs_.erase(id);
  newest_ranged_utime_.erase(id);
}

}  // namespace glint::estimator
