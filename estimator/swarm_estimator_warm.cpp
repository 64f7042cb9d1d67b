// Warm restart of SwarmEstimator: what a checkpoint holds and how a restarted estimator resumes.
//
// Kept: the joint refinement's window and its solution. The solution per neighbour (position,
// heading, relative odometry bias) is what takes the swarm many seconds of motion to find; the
// window — every agent's velocity history and the swarm's ranges over the last jointWindowS() —
// is what makes the next solve as good as the last one: resumed with the solution alone, a
// restarted estimator solves on half a second of ranges, which pins the headings poorly for many
// seconds (docs/estimator-tuning.md). Both are small: for five
// aircraft about 1 200 velocity segments and 5 000 ranges.
// Not kept: the pairwise estimators' recursions (their state is not meant to be exported; they
// restart cold and are not trusted until they have run a while, see markRestarted), the
// covariances (each solve computes its own from its window) and the range queues (ranges
// waiting for a late broadcast: a few tenths of a second, re-sent by nobody, lost like any
// broadcast missed while the process was down).
#include <algorithm>
#include <cmath>
#include <tuple>

#include "estimator/swarm_estimator.hpp"

namespace glint::estimator {

WarmState SwarmEstimator::warmState() const {
  WarmState w;
  w.self_id = self_id_;
  w.utime = latest_utime_;
  if (!params_.joint.enabled) return w;
  // What the next solve can use: the window before the latest time, and the stale margin.
  const int64_t from = latest_utime_ - jointKeepUs(jointWindowS());
  for (const auto& [id, track] : history_.tracks()) {
    WarmTrack t{id, {}};
    for (const auto& s : track.segments)
      if (s.end_utime >= from) t.segments.push_back(WarmSegment{s.start_utime, s.end_utime, s.vel_mps, s.height_m});
    if (!t.segments.empty()) w.tracks.push_back(std::move(t));
  }
  for (const auto& [key, q] : window_.pairRanges())
    for (const auto& rec : q)
      if (rec.utime >= from) w.ranges.push_back(WarmRange{rec.utime, key.first, key.second, rec.tag_lo, rec.tag_hi, rec.range_m});
  // The checkpoint's order: (utime, lo, hi, antennas), whatever the storage's.
  std::sort(w.ranges.begin(), w.ranges.end(), [](const WarmRange& x, const WarmRange& y) {
    return std::make_tuple(x.utime, x.id_lo, x.id_hi, x.tag_lo, x.tag_hi) < std::make_tuple(y.utime, y.id_lo, y.id_hi, y.tag_lo, y.tag_hi);
  });
  const auto& headings = headings_.entries();
  for (const auto& [id, jm] : scheduler_.memory()) {
    WarmNeighbour n{id, jm.t_utime, jm.p_m, jm.yaw_rad, jm.bias_mps};
    const auto hm = headings.find(id);
    if (hm != headings.end() && hm->second.utime >= 0) {
      n.heading_prior_yaw_rad = hm->second.prior.yaw_rad;
      n.heading_prior_info_per_rad2 = hm->second.prior.info_per_rad2;
      n.heading_prior_utime = hm->second.utime;
    }
    w.neighbours.push_back(n);
  }
  return w;
}

bool SwarmEstimator::warmStart(const WarmState& state, std::string* why) {
  const auto refuse = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (!params_.joint.enabled) return refuse("the joint refinement is off: the pairwise estimators restart cold");
  if (state.self_id != self_id_) return refuse("the state of aircraft " + std::to_string(state.self_id));
  if (!history_.empty() || !window_.empty()) return refuse("the estimator has started already");
  for (const auto& t : state.tracks) history_.restore(t);
  for (const auto& r : state.ranges) {
    if (r.id_lo < r.id_hi && r.range_m > 0 && std::isfinite(r.range_m)) {
      window_.store(RangeSample{r.utime, r.id_lo, r.id_hi, r.range_m, r.tag_lo, r.tag_hi});
      for (const int id : {r.id_lo, r.id_hi}) bank_.noteRanged(id, r.utime);  // freshness: who was ranged when
    }
  }
  const AgentTrack* self = history_.find(self_id_);
  for (const auto& n : state.neighbours) {
    const AgentTrack* other = history_.find(n.id);
    Eigen::Vector3d cum_self, cum_other;
    if (self == nullptr || other == nullptr || n.id == self_id_ || !VelocityHistory::cumulativeAt(*self, n.utime, &cum_self) ||
        !VelocityHistory::cumulativeAt(*other, n.utime, &cum_other))
      continue;  // its solution is not inside the restored window: that neighbour starts cold
    scheduler_.restore(n.id, JointScheduler::Memory{n.p_m, n.yaw_rad, n.bias_mps, n.utime, cum_self, cum_other,
                                                    Eigen::Matrix4d::Identity()});
    if (n.heading_prior_info_per_rad2 > 0)
      headings_.restore(n.id, HeadingPriorBook::Entry{JointHeadingPrior{n.heading_prior_yaw_rad, n.heading_prior_info_per_rad2},
                                                      n.heading_prior_utime});
    ++warm_applied_;
  }
  latest_utime_ = std::max(latest_utime_, state.utime);
  return true;
}

void SwarmEstimator::markRestarted(double trust_after_s) {
  resume_trust_us_ = std::max<int64_t>(1, static_cast<int64_t>(trust_after_s * 1e6));
  resume_start_utime_ = -1;
}

void SwarmEstimator::gateWhileResuming(std::vector<NeighbourPose>* out) {
  if (resume_start_utime_ < 0) resume_start_utime_ = latest_utime_;
  if (latest_utime_ - resume_start_utime_ >= resume_trust_us_) {
    resume_trust_us_ = 0;  // resumed: from now on as any estimator
    return;
  }
  for (auto& n : *out) {
    if (n.joint || !n.pose.valid) continue;
    n.pose.valid = false;
    n.origin = PoseOrigin::kRestartedPairwiseNotTrusted;
  }
}

}  // namespace glint::estimator
