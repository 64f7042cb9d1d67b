#include "estimator/swarm_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "estimator/joint_refiner.hpp"
#include "estimator/lever_arm.hpp"
#include "geometry/rotation.hpp"

namespace glint::estimator {

const char* toString(PoseOrigin origin) {
  switch (origin) {
    case PoseOrigin::kJoint: return "joint";
    case PoseOrigin::kPairwise: return "pairwise";
    case PoseOrigin::kJointOff: return "joint off";
    case PoseOrigin::kStale: return "stale";
    case PoseOrigin::kNeighbourVelocityLate: return "neighbour velocity late";
    case PoseOrigin::kRestartedNoJointStart: return "restarted: no joint start yet";
    case PoseOrigin::kNoPairwiseStart: return "no pairwise estimate to start from";
    case PoseOrigin::kTooFewRanges: return "too few ranges";
    case PoseOrigin::kJointCostWorse: return "joint cost worse than pairwise";
    case PoseOrigin::kJointNotConverged: return "joint not converged";  // still walking to its optimum: its heading prior is kept
    case PoseOrigin::kRestartedPairwiseNotTrusted: return "restarted: pairwise not yet trusted";
  }
  return "?";
}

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
  if (track.bridge_gap) bridgeGap(track, state);
  // The first broadcast covers one nominal period (its velocity is the mean over it).
  const int64_t start = track.covered_utime >= 0 ? track.covered_utime : state.utime - 100000;
  Eigen::Vector3d cum_start_m = Eigen::Vector3d::Zero();
  if (!track.segments.empty()) {
    const Segment& last = track.segments.back();
    cum_start_m = last.cum_start_m + last.vel_mps * ((last.end_utime - last.start_utime) * 1e-6);
  }
  const double yaw_start = track.segments.empty() ? state.yaw_rad : track.segments.back().yaw_end_rad;
  track.segments.push_back(
      Segment{start, state.utime, state.vel_mps, state.height_m, cum_start_m, yaw_start, state.yaw_rad});
  track.covered_utime = state.utime;
  track.tags_m = state.tags_m;
  latest_utime_ = std::max(latest_utime_, state.utime);

  for (const auto& r : state.ranges) {
    if (r.id_a != state.id && r.id_b != state.id) continue;  // not the sender's: ignore quietly
    if (r.id_a == r.id_b) continue;
    if (!std::isfinite(r.range_m) || r.range_m <= 0) {
      reasons.push_back("range not finite or not positive");
      continue;
    }
    for (const int id : {r.id_a, r.id_b}) {
      int64_t& newest = newest_range_utime_.try_emplace(id, r.utime).first->second;
      newest = std::max(newest, r.utime);
    }
    if (params_.joint) storeJointRange(r);
    if (state.id != self_id_) continue;  // the pairwise estimators take the observer's own ranges
    const int other = r.id_a == self_id_ ? r.id_b : r.id_a;
    Pair& p = pair(other);
    if (r.utime <= p.newest_range_utime) {
      reasons.push_back("range out of order");
      continue;
    }
    p.newest_range_utime = r.utime;
    p.queue.push_back(r);
  }
  processQueue(&reasons);
  return reasons;
}

void SwarmEstimator::forgetAgent(int id) {
  if (id == self_id_) return;
  tracks_.erase(id);
  pairs_.erase(id);
  joint_memory_.erase(id);
  heading_memory_.erase(id);
  newest_range_utime_.erase(id);
  height_stride_.erase(id);
  for (auto it = pair_ranges_.begin(); it != pair_ranges_.end();) {
    if (it->first.first != id && it->first.second != id) {
      ++it;
      continue;
    }
    range_stride_.erase(it->first);
    it = pair_ranges_.erase(it);
  }
}

void SwarmEstimator::storeJointRange(const RangeSample& r) {
  // Both ends report a range: keep one (per time and pair of antennas). The copies should agree;
  // if not, the smaller wins whichever arrives first (NLOS errors are positive), so arrival order
  // still does not matter. A pair's records are in (utime, tag_lo, tag_hi) order.
  const bool a_lo = r.id_a < r.id_b;
  std::deque<JointRangeRecord>& q = pair_ranges_[PairKey{a_lo ? r.id_a : r.id_b, a_lo ? r.id_b : r.id_a}];
  JointRangeRecord rec{r.utime, r.range_m};
  rec.tag_lo = a_lo ? r.tag_a : r.tag_b;
  rec.tag_hi = a_lo ? r.tag_b : r.tag_a;
  const auto order = [](const JointRangeRecord& x) { return std::make_tuple(x.utime, x.tag_lo, x.tag_hi); };
  if (q.empty() || order(q.back()) < order(rec)) {
    q.push_back(rec);
    return;
  }
  const auto pos = std::lower_bound(q.begin(), q.end(), rec,
                                    [&](const JointRangeRecord& x, const JointRangeRecord& y) { return order(x) < order(y); });
  if (pos != q.end() && order(*pos) == order(rec)) {
    if (r.range_m < pos->range_m) *pos = rec;
  } else {
    q.insert(pos, rec);
  }
}

bool SwarmEstimator::meanVelocity(const AgentTrack& track, int64_t from_utime, int64_t to_utime,
                                  Eigen::Vector3d* vel_mps, double* height_m) const {
  if (track.segments.empty() || to_utime > track.covered_utime) return false;
  // The segments are contiguous and in time order: binary searches, then only those overlapping
  // (from, to] (the window holds hundreds of them for a large swarm).
  const auto by_end = [](const Segment& s, int64_t t) { return s.end_utime < t; };
  // The broadcast covering to_utime (start < to ≤ end), if any: its height, and its velocity for
  // an empty interval.
  const auto cover = std::lower_bound(track.segments.begin(), track.segments.end(), to_utime, by_end);
  const bool covered = cover != track.segments.end() && cover->start_utime < to_utime;
  Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();
  // First segment ending after from_utime: the ones before it end before the interval.
  for (auto s = std::upper_bound(track.segments.begin(), track.segments.end(), from_utime,
                                 [](int64_t t, const Segment& x) { return t < x.end_utime; });
       s != track.segments.end() && s->start_utime < to_utime; ++s) {
    const int64_t a = std::max(from_utime, s->start_utime), b = std::min(to_utime, s->end_utime);
    if (b > a) displacement_m += s->vel_mps * ((b - a) * 1e-6);
  }
  // Before the first broadcast: hold its velocity.
  if (from_utime < track.segments.front().start_utime) {
    const int64_t b = std::min(to_utime, track.segments.front().start_utime);
    displacement_m += track.segments.front().vel_mps * ((b - from_utime) * 1e-6);
  }
  const double dt_s = (to_utime - from_utime) * 1e-6;
  *vel_mps = dt_s > 0 ? Eigen::Vector3d(displacement_m / dt_s) : track.segments.back().vel_mps;
  if (dt_s <= 0 && covered) *vel_mps = cover->vel_mps;
  *height_m = covered ? cover->height_m : track.segments.front().height_m;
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
      if (p.last_range_utime >= 0 && r.utime - p.last_range_utime > pairwiseHistoryUs()) {
        // Not ranged for longer than the velocity history is kept for it: the pair starts afresh
        // (what it knew weighs exp(−60 s / τ) by now anyway).
        p.estimator = makePairwiseEstimator(params_.kind, params_.pairwise);
        p.last_range_utime = -1;
      }
      const int64_t from = p.last_range_utime >= 0 ? p.last_range_utime : r.utime;
      RangeStep step;
      step.t_s = r.utime * 1e-6;
      step.range_m = r.range_m;
      double z_i = 0, z_j = 0;
      if (!meanVelocity(self_it->second, from, r.utime, &step.v_i_mps, &z_i) ||
          !meanVelocity(other_it->second, from, r.utime, &step.v_j_mps, &z_j))
        continue;
      // The estimator follows the antennas: a change of antenna or heading since the last range
      // moves them, as a velocity over the interval (none to spread it over: the jump is lost).
      const bool self_first = r.id_a == self_id_;
      const Eigen::Vector3d lever_i = leverAt(self_it->second, r.utime, self_first ? r.tag_a : r.tag_b);
      const Eigen::Vector3d lever_j = leverAt(other_it->second, r.utime, self_first ? r.tag_b : r.tag_a);
      const double dt_s = (r.utime - from) * 1e-6;
      if (p.last_range_utime >= 0 && dt_s > 1e-3) {
        step.v_i_mps += (lever_i - p.lever_self_m) / dt_s;
        step.v_j_mps += (lever_j - p.lever_other_m) / dt_s;
      }
      if (params_.use_heights) {
        step.z_i_m = z_i + lever_i.z();
        step.z_j_m = z_j + lever_j.z();
      }
      std::string why;
      if (!p.estimator->update(step, &why)) {
        reasons->push_back(why.empty() ? "range rejected by the estimator" : why);
        continue;
      }
      ++robust_counts_.pairwise_ranges;
      if (!why.empty()) ++robust_counts_.pairwise_gated;  // used for the odometry, the range gated
      p.last_range_utime = r.utime;
      p.lever_self_m = lever_i;
      p.lever_other_m = lever_j;
    }
  }
  // Forget velocity no pending or future range can need (keep 5 s of margin).
  int64_t keep_from = latest_utime_ - 5000000;
  const int64_t joint_keep_us = static_cast<int64_t>((jointWindowS() + params_.stale_after_s + 1.0) * 1e6);
  if (params_.joint) keep_from = std::min(keep_from, latest_utime_ - joint_keep_us);
  // The joint window's ranges are dropped once per 100 ms of message time, not at every
  // broadcast (a walk over every pair of the swarm: N² per broadcast). They are kept
  // stale_after_s + 1 s longer than the window, so the later drop changes no solve.
  if (params_.joint && latest_utime_ >= next_joint_prune_utime_) {
    next_joint_prune_utime_ = latest_utime_ + 100000;
    for (auto it = pair_ranges_.begin(); it != pair_ranges_.end();) {
      auto& q = it->second;
      while (!q.empty() && q.front().utime < latest_utime_ - joint_keep_us) q.pop_front();
      if (q.empty()) range_stride_.erase(it->first);
      it = q.empty() ? pair_ranges_.erase(it) : std::next(it);
    }
  }
  // A pair's next range integrates both velocities from its last one, unless that is older than
  // pairwiseHistoryUs() (the pair restarts then): a neighbour never ranged again, or gone for
  // good, made every track's history grow without bound. Queued ranges are at most stale_after_s
  // behind, hence the margin.
  const int64_t pair_keep_from = latest_utime_ - pairwiseHistoryUs() - stale_us - 1000000;
  for (const auto& [id, p] : pairs_) {
    if (p.last_range_utime >= pair_keep_from) keep_from = std::min(keep_from, p.last_range_utime);
    if (!p.queue.empty()) keep_from = std::min(keep_from, p.queue.front().utime);
  }
  for (auto& [id, track] : tracks_)
    while (track.segments.size() > 2 && track.segments[1].end_utime < keep_from) track.segments.pop_front();
}

std::vector<NeighbourPose> SwarmEstimator::estimates(int64_t now_utime) {
  std::vector<NeighbourPose> out;
  std::vector<bool> have_pairwise;
  const int64_t stale_us = static_cast<int64_t>(params_.stale_after_s * 1e6);
  for (auto& [id, p] : pairs_) {
    NeighbourPose n;
    n.id = id;
    const int64_t last = p.last_range_utime;
    n.age_s = last >= 0 ? (now_utime - last) * 1e-6 : 0.0;
    const auto track = tracks_.find(id);
    const bool silent = track == tracks_.end() || now_utime - track->second.covered_utime > stale_us;
    // A schedule ranges far pairs seldom: the neighbour is fresh while anyone ranges it (its
    // broadcasts carry them), not only the observer.
    const auto any = newest_range_utime_.find(id);
    const int64_t newest = std::max(last, any != newest_range_utime_.end() ? any->second : int64_t{-1});
    n.stale = last < 0 || now_utime - newest > stale_us || silent;
    n.origin = params_.joint ? PoseOrigin::kPairwise : PoseOrigin::kJointOff;
    out.push_back(n);
  }
  // The pairwise solve (AML: a full heading search) is only run when its result is used: always
  // without the joint refinement, else to start or check the joint solution and for fallbacks.
  const auto ensurePairwise = [&](size_t k) {
    if (have_pairwise[k]) return;
    const Pair& pr = pairs_.at(out[k].id);
    out[k].pose = pr.estimator->estimate();
    // Antenna-to-antenna → body-to-body (the lever arms of the latest range, L_self and L_j).
    if (out[k].pose.valid)
      out[k].pose.p_m += pr.lever_self_m - geometry::rotZ(out[k].pose.yaw_rad, pr.lever_other_m);
    have_pairwise[k] = true;
  };
  have_pairwise.assign(out.size(), false);
  if (params_.joint) refineJointly(ensurePairwise, &out);
  for (size_t k = 0; k < out.size(); ++k)
    if (!out[k].joint) ensurePairwise(k);
  if (resume_trust_us_ > 0) gateWhileResuming(&out);
  return out;
}

bool SwarmEstimator::cumulativeAt(const AgentTrack& track, int64_t utime, Eigen::Vector3d* cum_m) {
  if (track.segments.empty() || utime < track.segments.front().start_utime || utime > track.covered_utime)
    return false;
  // First segment whose end is at or after utime: it covers (start, end] ∋ utime.
  const auto it = std::lower_bound(track.segments.begin(), track.segments.end(), utime,
                                   [](const Segment& s, int64_t t) { return s.end_utime < t; });
  if (it == track.segments.end()) return false;
  *cum_m = it->cum_start_m + it->vel_mps * ((utime - it->start_utime) * 1e-6);
  return true;
}

Eigen::Vector3d SwarmEstimator::leverAt(const AgentTrack& track, int64_t utime, int tag) const {
  if (!params_.lever_arms || tag < 0) return Eigen::Vector3d::Zero();
  const auto t = track.tags_m.find(tag);
  if (t == track.tags_m.end() || track.segments.empty()) return Eigen::Vector3d::Zero();
  const auto it = std::lower_bound(track.segments.begin(), track.segments.end(), utime,
                                   [](const Segment& s, int64_t u) { return s.end_utime < u; });
  const Segment& seg = it == track.segments.end() ? track.segments.back() : *it;
  return leverArmInOwnFrame(t->second, headingAt(seg.start_utime, seg.yaw_start_rad, seg.end_utime, seg.yaw_end_rad, utime));
}

void SwarmEstimator::selectJointCandidates(const std::function<void(size_t)>& ensure_pairwise,
                                           std::vector<NeighbourPose>* out, JointProblem* jp) {
  const AgentTrack& self_track = tracks_.at(self_id_);
  const int64_t max_lag_us = static_cast<int64_t>(params_.joint_max_lag_s * 1e6);
  // Candidates: fresh neighbours with velocity up to near the observer's and a starting point
  // (the last joint solution or a valid pairwise estimate).
  for (size_t k = 0; k < out->size(); ++k) {
    NeighbourPose& n = (*out)[k];
    jp->out_index[n.id] = k;
    if (n.stale) {
      n.origin = PoseOrigin::kStale;
      // A restarted estimator's resumed solution waits for the pair's first range after the restart.
      if (!(resume_trust_us_ > 0 && pairs_.at(n.id).last_range_utime < 0)) {
        joint_memory_.erase(n.id);
        heading_memory_.erase(n.id);
      }
      continue;
    }
    if (tracks_.at(n.id).covered_utime < self_track.covered_utime - max_lag_us) {
      n.origin = PoseOrigin::kNeighbourVelocityLate;
      continue;
    }
    if (!joint_memory_.count(n.id)) {
      if (resume_trust_us_ > 0) {  // a restarted estimator's young pairwise estimate is no start
        n.origin = PoseOrigin::kRestartedNoJointStart;
        continue;
      }
      ensure_pairwise(k);
      if (!n.pose.valid) {
        n.origin = PoseOrigin::kNoPairwiseStart;
        continue;
      }
    }
    jp->ids.push_back(n.id);
  }
}

void SwarmEstimator::gatherJointRanges(std::vector<NeighbourPose>* out, JointProblem* jp) {
  const AgentTrack& self_track = tracks_.at(self_id_);
  const int64_t window_us = static_cast<int64_t>(jointWindowS() * 1e6);
  std::vector<int>& ids = jp->ids;
  // The ranges of the window among the candidates; neighbours with too few drop out (which can
  // thin the others, hence the loop).
  std::vector<JointRange>& ranges = joint_scratch_;  // reused: no reallocation at 10 Hz
  jp->t_n = self_track.covered_utime;
  for (int attempt = 0; attempt < 4 && !ids.empty(); ++attempt) {
    std::map<int, int> index;  // agent id → index
    index[self_id_] = 0;
    int64_t& t_n = jp->t_n;
    t_n = self_track.covered_utime;
    for (size_t k = 0; k < ids.size(); ++k) {
      index[ids[k]] = static_cast<int>(k) + 1;
      t_n = std::min(t_n, tracks_.at(ids[k]).covered_utime);
    }
    jp->cum_now.assign(ids.size() + 1, Eigen::Vector3d::Zero());
    bool ok = true;
    for (const auto& [id, a] : index) ok = ok && cumulativeAt(tracks_.at(id), t_n, &jp->cum_now[a]);
    if (!ok) {
      ids.clear();
      break;
    }
    ranges.clear();
    joint_scratch_records_.clear();
    jp->counts.assign(ids.size() + 1, 0);
    // The pairs among the candidates with ranges in (t_N − window, t_N]: observer pairs always,
    // neighbour pairs with enough of them; then the per-pair caps within the total budget.
    struct Use {
      const PairKey* key;
      std::deque<JointRangeRecord>* q;
      size_t first, last;
      int a, b;
    };
    std::vector<Use> own, others;
    for (auto& [key, q] : pair_ranges_) {
      const auto ia = index.find(key.first), ib = index.find(key.second);
      if (ia == index.end() || ib == index.end()) continue;
      const auto by_time = [](const JointRangeRecord& x, int64_t t) { return x.utime < t; };
      const size_t first = std::lower_bound(q.begin(), q.end(), t_n - window_us + 1, by_time) - q.begin();
      const size_t last = std::lower_bound(q.begin(), q.end(), t_n + 1, by_time) - q.begin();
      if (last <= first) continue;
      const int c = static_cast<int>(last - first);
      jp->counts[ia->second] += c;
      jp->counts[ib->second] += c;
      const Use u{&key, &q, first, last, ia->second, ib->second};
      if (u.a == 0 || u.b == 0) own.push_back(u);
      else if (c >= params_.joint_min_pair_ranges) others.push_back(u);
    }
    // Thinned only over budget: every neighbour-pair range weakens the mistakes of the others (a
    // restarted estimator's bridged gap washed out in 2.5 s instead of 1.1 s with the small
    // swarm's neighbour pairs thinned to 150 of 500).
    int own_total = 0, others_total = 0, others_all = 0;
    for (const auto& u : own) own_total += std::min<int>(static_cast<int>(u.last - u.first), params_.joint_max_pair_ranges_own);
    for (const auto& u : others) others_total += std::min<int>(static_cast<int>(u.last - u.first), params_.joint_max_pair_ranges);
    for (const auto& u : others) others_all += static_cast<int>(u.last - u.first);
    int cap_others = std::numeric_limits<int>::max();
    if (own_total + others_all > params_.joint_max_ranges) cap_others = params_.joint_max_pair_ranges;
    if (!others.empty() && own_total + others_total > params_.joint_max_ranges)
      cap_others = std::max(4, (params_.joint_max_ranges - own_total) / static_cast<int>(others.size()));
    for (const auto& u : own) appendPairRanges(*u.key, *u.q, u.first, u.last, u.a, u.b, params_.joint_max_pair_ranges_own, *jp, t_n);
    for (const auto& u : others) appendPairRanges(*u.key, *u.q, u.first, u.last, u.a, u.b, cap_others, *jp, t_n);
    std::vector<int> kept;
    for (size_t k = 0; k < ids.size(); ++k) {
      if (jp->counts[k + 1] >= params_.joint_min_ranges) kept.push_back(ids[k]);
      else (*out)[jp->out_index[ids[k]]].origin = PoseOrigin::kTooFewRanges;
    }
    const bool stable = kept.size() == ids.size();
    ids = kept;
    if (stable) break;
    if (attempt == 3) ids.clear();
  }
}

int SwarmEstimator::thinningStride(int count, int cap, int* stride) {
  cap = std::max(cap, 1);
  const auto within = [&](int k) { return k >= 1 && count <= 1.25 * cap * k && (k == 1 || count >= cap * k / 2.5); };
  if (!within(*stride)) {
    int k = 1;
    while (count > static_cast<int64_t>(cap) * k && k < (1 << 20)) k *= 2;
    *stride = k;
  }
  return *stride;
}

void SwarmEstimator::appendPairRanges(const PairKey& key, std::deque<JointRangeRecord>& q, size_t first, size_t last,
                                      int a, int b, int cap, const JointProblem& jp, int64_t t_n) {
  const auto k = static_cast<uint64_t>(thinningStride(static_cast<int>(last - first), cap, &range_stride_[key]));
  const double tau_s = jointTau();
  for (size_t i = first; i < last; ++i) {
    JointRangeRecord& rec = q[i];
    if (k > 1) {  // thinning by a hash of the range itself: stable from call to call, nested in k
      const uint64_t h = geometry::splitmix64(static_cast<uint64_t>(rec.utime) ^ (static_cast<uint64_t>(key.first) << 40) ^
                                              (static_cast<uint64_t>(key.second) << 52));
      if ((h & (k - 1)) != 0) continue;
    }
    if (!rec.have_cum) {
      rec.have_cum = cumulativeAt(tracks_.at(key.first), rec.utime, &rec.cum_lo_m) &&
                     cumulativeAt(tracks_.at(key.second), rec.utime, &rec.cum_hi_m);
      if (!rec.have_cum) continue;
      // The antennas' positions instead of the bodies' (the unknowns stay the bodies at t_N).
      rec.cum_lo_m += leverAt(tracks_.at(key.first), rec.utime, rec.tag_lo);
      rec.cum_hi_m += leverAt(tracks_.at(key.second), rec.utime, rec.tag_hi);
    }
    JointRange r;
    r.a = a;
    r.b = b;
    r.range_m = rec.range_m;
    r.dt_s = (t_n - rec.utime) * 1e-6;
    r.weight = std::exp(-r.dt_s / tau_s) * static_cast<double>(k);
    r.disp_a_m = jp.cum_now[r.a] - rec.cum_lo_m;
    r.disp_b_m = jp.cum_now[r.b] - rec.cum_hi_m;
    joint_scratch_.push_back(r);
    joint_scratch_records_.push_back(&rec);
  }
}

void SwarmEstimator::gatherJointHeights(JointProblem* jp) {
  // Heights at each neighbour broadcast of the window, the observer's interpolated to that time.
  if (!(params_.joint_height_sigma_m > 0)) return;
  const AgentTrack& self_track = tracks_.at(self_id_);
  const int64_t window_us = static_cast<int64_t>(jointWindowS() * 1e6);
  const double height_tau_s = params_.joint_height_tau_s > 0 ? params_.joint_height_tau_s : jointTau();
  // Heights older than five of their time constants weigh under 1 %: left out.
  const int64_t span_us = std::min(window_us, static_cast<int64_t>(5.0 * height_tau_s * 1e6));
  const int64_t t_n = jp->t_n;
  const int m = static_cast<int>(jp->ids.size());
  const auto by_end = [](const Segment& s, int64_t t) { return s.end_utime < t; };
  for (int a = 1; a <= m; ++a) {
    const AgentTrack& track = tracks_.at(jp->ids[a - 1]);
    // The broadcasts ending in (t_N − span, t_N], found by binary search.
    const auto first = std::lower_bound(track.segments.begin(), track.segments.end(), t_n - span_us + 1, by_end);
    const auto last = std::lower_bound(first, track.segments.end(), t_n + 1, by_end);
    // At most joint_max_heights per neighbour: thinned by a hash of the broadcast time (stable
    // from call to call), the kept ones weigh the factor more.
    const int in_window = static_cast<int>(last - first);
    const auto k = static_cast<uint64_t>(thinningStride(in_window, params_.joint_max_heights, &height_stride_[jp->ids[a - 1]]));
    // The observer's broadcast covering each time: moves forward with it.
    auto own = self_track.segments.begin();
    for (auto seg = first; seg != last; ++seg) {
      if (k > 1 && (geometry::splitmix64(static_cast<uint64_t>(seg->end_utime) ^ 0x4e1647ull) & (k - 1)) != 0) continue;
      own = std::lower_bound(own, self_track.segments.end(), seg->end_utime, by_end);
      if (own == self_track.segments.end() || seg->end_utime <= own->start_utime) continue;
      // cumulativeAt(self_track, seg->end_utime) of the covering broadcast.
      const Eigen::Vector3d cum_0 = own->cum_start_m + own->vel_mps * ((seg->end_utime - own->start_utime) * 1e-6);
      const double h_0 = own->height_m - own->vel_mps.z() * ((own->end_utime - seg->end_utime) * 1e-6);
      const Eigen::Vector3d cum_a = seg->cum_start_m + seg->vel_mps * ((seg->end_utime - seg->start_utime) * 1e-6);
      JointHeight h;
      h.a = a;
      h.dz_m = seg->height_m - h_0;
      h.weight = std::exp(-(t_n - seg->end_utime) * 1e-6 / height_tau_s) * static_cast<double>(std::max<uint64_t>(k, 1));
      h.disp_a_z_m = (jp->cum_now[a] - cum_a).z();
      h.disp_0_z_m = (jp->cum_now[0] - cum_0).z();
      jp->heights.push_back(h);
    }
  }
}

JointAgentState SwarmEstimator::pairwiseAtTn(const JointProblem& jp, int a,
                                             const std::function<void(size_t)>& ensure_pairwise,
                                             std::vector<NeighbourPose>* out) const {
  // The pairwise estimate of a neighbour carried from its latest range to t_N by both odometries.
  const int id = jp.ids[a];
  NeighbourPose& n = (*out)[jp.out_index.at(id)];
  ensure_pairwise(jp.out_index.at(id));
  JointAgentState st;
  st.p_m = n.pose.p_m;
  st.yaw_rad = n.pose.yaw_rad;
  Eigen::Vector3d cum_self_then, cum_then;
  const int64_t t_pw = pairs_.at(id).last_range_utime;
  if (cumulativeAt(tracks_.at(self_id_), t_pw, &cum_self_then) && cumulativeAt(tracks_.at(id), t_pw, &cum_then))
    st.p_m += geometry::rotZ(n.pose.yaw_rad, jp.cum_now[a + 1] - cum_then) - (jp.cum_now[0] - cum_self_then);
  return st;
}

JointAgentState SwarmEstimator::carried(const JointMemory& jm, const Eigen::Vector3d& cum_self_now,
                                        const Eigen::Vector3d& cum_other_now, int64_t t_n) {
  JointAgentState st;
  const Eigen::Vector3d bias(jm.bias_mps.x(), jm.bias_mps.y(), 0.0);
  const Eigen::Vector3d d = cum_other_now - jm.cum_other_m - bias * ((t_n - jm.t_utime) * 1e-6);
  st.p_m = jm.p_m + geometry::rotZ(jm.yaw_rad, d) - (cum_self_now - jm.cum_self_m);
  st.yaw_rad = jm.yaw_rad;
  st.bias_mps = jm.bias_mps;
  return st;
}

bool SwarmEstimator::carryJoint(JointProblem* jp, std::vector<NeighbourPose>* out) {
  const int m = static_cast<int>(jp->ids.size());
  // Not when a neighbour left the solve's set for a while (its velocity late): the others are
  // carried (with broadcasts late, the set changed at nearly every call and so forced a solve).
  if (m == 0 || last_solve_utime_ < 0 ||
      !std::includes(last_joint_ids_.begin(), last_joint_ids_.end(), jp->ids.begin(), jp->ids.end()))
    return false;
  int64_t t_n = tracks_.at(self_id_).covered_utime;
  for (int id : jp->ids) t_n = std::min(t_n, tracks_.at(id).covered_utime);
  const double period_s = 0.1 * std::max(1.0, static_cast<double>(m) / std::max(1, params_.joint_neighbours_per_solve));
  const int64_t check_us = std::max<int64_t>(1, static_cast<int64_t>(params_.joint_check_period_s * 1e6));
  // 5 ms of slack: broadcasts are 100 ms apart but not exactly.
  if (t_n - last_solve_utime_ >= static_cast<int64_t>(period_s * 1e6) - 5000 || t_n < last_solve_utime_ ||
      t_n / check_us != last_check_utime_ / check_us)
    return false;
  Eigen::Vector3d cum_self;
  if (!cumulativeAt(tracks_.at(self_id_), t_n, &cum_self)) return false;
  std::vector<JointAgentState> states(m);
  for (int a = 0; a < m; ++a) {
    Eigen::Vector3d cum_other;
    const auto mem = joint_memory_.find(jp->ids[a]);
    if (mem == joint_memory_.end() || !cumulativeAt(tracks_.at(jp->ids[a]), t_n, &cum_other)) return false;
    states[a] = carried(mem->second, cum_self, cum_other, t_n);
  }
  for (int a = 0; a < m; ++a) {
    const JointMemory& jm = joint_memory_.at(jp->ids[a]);
    NeighbourPose& n = (*out)[jp->out_index.at(jp->ids[a])];
    n.joint = true;
    n.utime = t_n;
    n.origin = PoseOrigin::kJoint;
    n.pose.valid = true;
    n.pose.p_m = states[a].p_m;
    n.pose.yaw_rad = std::fmod(states[a].yaw_rad + 2 * M_PI, 2 * M_PI);
    n.pose.cov = jm.cov;
    n.pose.cost = jm.cost;
    n.pose.num_ranges = jm.num_ranges;
    n.pose.heading_margin = 0.0;
  }
  return true;
}

std::vector<JointAgentState> SwarmEstimator::jointStart(const JointProblem& jp,
                                                        const std::function<void(size_t)>& ensure_pairwise,
                                                        std::vector<NeighbourPose>* out, bool* cold) const {
  // Starting point: the last joint solution carried to t_N (with its bias), else pairwise.
  const int64_t window_us = static_cast<int64_t>(jointWindowS() * 1e6);
  const int64_t t_n = jp.t_n;
  const int m = static_cast<int>(jp.ids.size());
  std::vector<JointAgentState> solution(m);
  *cold = false;
  for (int a = 0; a < m; ++a) {
    const auto mem = joint_memory_.find(jp.ids[a]);
    if (mem != joint_memory_.end() && mem->second.t_utime <= t_n && mem->second.t_utime > t_n - window_us) {
      solution[a] = carried(mem->second, jp.cum_now[0], jp.cum_now[a + 1], t_n);
    } else {
      solution[a] = pairwiseAtTn(jp, a, ensure_pairwise, out);
      *cold = true;
    }
  }
  return solution;
}

// A restart that turns a heading by more than this has found another basin (the mirror image, a
// neighbour turned round): its heading prior goes. Smaller moves are the same basin's optimum.
constexpr double kHeadingBasinRad = 0.2;

bool SwarmEstimator::restartJoint(const JointProblem& jp, const std::function<void(size_t)>& ensure_pairwise,
                                  std::vector<NeighbourPose>* out, JointRefinerParams* rp,
                                  std::vector<JointAgentState>* solution) const {
  // Basin check: with little motion the cost has other minima (a mirrored swarm, a neighbour
  // turned round). Solve from the pairwise estimates and from the mirror image of the current
  // solution on a thinned set of ranges and move there if its cost is clearly lower.
  const std::vector<JointRange>& ranges = joint_scratch_;
  const int m = static_cast<int>(jp.ids.size());
  std::vector<JointRange> thin;
  for (size_t k = 0; k < ranges.size(); k += static_cast<size_t>(std::max(1, params_.joint_restart_thinning)))
    thin.push_back(ranges[k]);
  JointRefinerParams tp = *rp;
  tp.max_iterations = params_.joint_restart_iterations;
  const JointRefiner thin_refiner(tp);
  std::vector<std::vector<JointAgentState>> starts;
  std::vector<JointAgentState> pw(m), mirror = *solution;
  for (int a = 0; a < m; ++a) {
    pw[a] = pairwiseAtTn(jp, a, ensure_pairwise, out);
    mirror[a].p_m.y() = -mirror[a].p_m.y();
    mirror[a].yaw_rad = -mirror[a].yaw_rad;
    mirror[a].bias_mps.y() = -mirror[a].bias_mps.y();
  }
  starts.push_back(pw);
  starts.push_back(mirror);
  // The current solution gets the same treatment on the thinned set: a fair comparison.
  std::vector<JointAgentState> current = *solution;
  const double current_cost = thin_refiner.solve(thin, jp.heights, &current).cost;
  double best_cost = current_cost - params_.joint_restart_margin;
  bool moved = false;
  for (auto& start : starts) {
    const double c = thin_refiner.solve(thin, jp.heights, &start).cost;
    if (c < best_cost) {
      best_cost = c;
      *solution = start;
      rp->max_iterations = params_.joint_cold_iterations;
      moved = true;
    }
  }
  return moved;
}

std::vector<JointHeadingPrior> SwarmEstimator::headingPriors(const JointProblem& jp) const {
  std::vector<JointHeadingPrior> priors(jp.ids.size());
  if (!params_.joint_heading_prior) return priors;
  for (size_t a = 0; a < jp.ids.size(); ++a) {
    const auto it = heading_memory_.find(jp.ids[a]);
    if (it != heading_memory_.end()) priors[a] = it->second.prior;
  }
  return priors;
}

void SwarmEstimator::updateHeadingPriors(const JointProblem& jp, const JointResult& res,
                                         const std::vector<JointAgentState>& solution,
                                         const std::vector<NeighbourPose>& out) {
  if (!params_.joint_heading_prior || res.cov.empty()) return;
  const double tau_s = jointTau(), window_s = jointWindowS();
  // The share of the window's information that leaves it per second: the weight at its edge over
  // the sum of the weights.
  const double edge_weight = std::exp(-window_s / tau_s);
  const double leave_per_s = edge_weight / (tau_s * (1.0 - edge_weight));
  const double q = params_.joint_heading_drift_rad_per_sqrt_s * params_.joint_heading_drift_rad_per_sqrt_s;
  for (size_t a = 0; a < jp.ids.size(); ++a) {
    const int id = jp.ids[a];
    const NeighbourPose& n = out[jp.out_index.at(id)];
    // A fallback to pairwise replaced the neighbour's solution: what the old one said of its
    // heading goes. A solve that has not converged yet (a large last step) keeps the prior as it
    // was: dropping it there let a twenty-aircraft observer, whose window's ranges had turned
    // inconsistent for a few seconds, lose every heading at once and jump to another basin
    // (relative error 0.6 -> 5.4 m).
    if (!n.joint) {
      if (n.origin != PoseOrigin::kJointNotConverged) heading_memory_.erase(id);
      continue;
    }
    HeadingMemory& hm = heading_memory_[id];
    if (hm.utime < 0 || jp.t_n <= hm.utime) {
      if (hm.utime < 0) hm = HeadingMemory{JointHeadingPrior{solution[a].yaw_rad, 0.0}, jp.t_n};
      continue;
    }
    const double dt_s = (jp.t_n - hm.utime) * 1e-6;
    hm.utime = jp.t_n;
    const double var = res.cov[a](3, 3);
    if (!(var > 0) || !std::isfinite(var)) continue;
    const double post_info = 1.0 / var, data_info = std::max(0.0, post_info - hm.prior.info_per_rad2);
    double info = hm.prior.info_per_rad2 * std::exp(-dt_s / tau_s);
    if (info > 0) info = 1.0 / (1.0 / info + q * dt_s);
    const double share = std::min(1.0, dt_s * leave_per_s);
    const double total = info + share * data_info;
    // Taken in at the solution. (At the data's own optimum, (I_p + J)·ψ_post − I_p·ψ̄ over J, it
    // did no better on three recorded runs and worse with a 20 s window: 9.9° against 8.3°.)
    const double pull = std::remainder(solution[a].yaw_rad - hm.prior.yaw_rad, 2 * M_PI);
    if (total > 0) hm.prior.yaw_rad += share * data_info * pull / total;
    hm.prior.info_per_rad2 = total;
  }
}

void SwarmEstimator::publishJoint(const JointProblem& jp, const JointRefiner& refiner, const JointResult& res,
                                  const std::vector<JointAgentState>& solution, bool compare,
                                  const std::function<void(size_t)>& ensure_pairwise, std::vector<NeighbourPose>* out) {
  const int m = static_cast<int>(jp.ids.size());
  // The observer's own ranges per neighbour (what the pairwise estimate saw).
  std::vector<std::vector<JointRange>> own(m + 1);
  for (const auto& r : joint_scratch_) {
    if (r.a == 0) own[r.b].push_back(r);
    else if (r.b == 0) own[r.a].push_back(r);
  }
  for (int a = 0; a < m; ++a) {
    const int id = jp.ids[a];
    NeighbourPose& n = (*out)[jp.out_index.at(id)];
    const std::vector<JointRange>& ranges = own[a + 1];
    const double cost_joint = refiner.observerPairCost(ranges, solution, a + 1);
    if (compare && static_cast<int>(ranges.size()) >= params_.joint_fallback_min_own_ranges) {
      std::vector<JointAgentState> pw = solution;
      pw[a] = pairwiseAtTn(jp, a, ensure_pairwise, out);
      const double cost_pairwise = n.pose.valid ? refiner.observerPairCost(ranges, pw, a + 1)
                                                : std::numeric_limits<double>::infinity();
      if (cost_joint > params_.joint_fallback_cost_ratio * cost_pairwise + params_.joint_fallback_cost_slack) {
        n.origin = PoseOrigin::kJointCostWorse;
        // The next solve starts this neighbour from its pairwise estimate and the others from
        // their solution (dropping its memory made the next solve cold for the whole swarm).
        joint_memory_[id] = JointMemory{pw[a].p_m, pw[a].yaw_rad, Eigen::Vector2d::Zero(), jp.t_n, jp.cum_now[0],
                                        jp.cum_now[a + 1], n.pose.cov, cost_pairwise, jp.counts[a + 1]};
        continue;
      }
    }
    // The covariance is computed at checks and for new neighbours (sparse solves of H⁻¹'s
    // columns), kept in between: the information changes slowly.
    const auto old_mem = joint_memory_.find(id);
    const Eigen::Matrix4d cov = !res.cov.empty() ? res.cov[a]
                                : old_mem != joint_memory_.end() ? old_mem->second.cov
                                                                  : Eigen::Matrix4d::Identity();
    joint_memory_[id] = JointMemory{solution[a].p_m, solution[a].yaw_rad, solution[a].bias_mps, jp.t_n,
                                    jp.cum_now[0], jp.cum_now[a + 1], cov, cost_joint, jp.counts[a + 1]};
    // A warm-started solve runs a few iterations per call and so tracks the optimum over calls:
    // only a large last step means it is still far from it.
    if (!res.converged && res.last_step > params_.joint_tracking_step) {
      n.origin = PoseOrigin::kJointNotConverged;
      continue;
    }
    n.joint = true;
    last_joint_ids_.push_back(id);
    n.utime = jp.t_n;
    n.origin = PoseOrigin::kJoint;
    n.pose.valid = true;
    n.pose.p_m = solution[a].p_m;
    n.pose.yaw_rad = std::fmod(solution[a].yaw_rad + 2 * M_PI, 2 * M_PI);
    n.pose.cov = cov;
    n.pose.cost = cost_joint;
    n.pose.num_ranges = jp.counts[a + 1];
    n.pose.heading_margin = 0.0;  // not computed by the joint solve
  }
}

void SwarmEstimator::countDownweighted(const std::vector<JointAgentState>& solution, double scale_m) {
  // Each agent's cos/sin once, not twice per range.
  std::vector<double> c(solution.size()), s(solution.size());
  for (size_t a = 0; a < solution.size(); ++a) {
    c[a] = std::cos(solution[a].yaw_rad);
    s[a] = std::sin(solution[a].yaw_rad);
  }
  for (size_t k = 0; k < joint_scratch_.size() && k < joint_scratch_records_.size(); ++k) {
    JointRangeRecord& rec = *joint_scratch_records_[k];
    if (!rec.counted) {
      rec.counted = true;
      ++robust_counts_.joint_ranges;
    }
    if (!rec.downweighted && std::abs(jointRangeResidual(joint_scratch_[k], solution, c, s)) > scale_m) {
      rec.downweighted = true;
      ++robust_counts_.joint_downweighted;
    }
  }
}

void SwarmEstimator::refineJointly(const std::function<void(size_t)>& ensure_pairwise,
                                   std::vector<NeighbourPose>* out) {
  if (tracks_.find(self_id_) == tracks_.end()) return;
  JointProblem jp;
  selectJointCandidates(ensure_pairwise, out, &jp);
  if (carryJoint(&jp, out)) return;
  gatherJointRanges(out, &jp);
  if (jp.ids.empty()) return;
  gatherJointHeights(&jp);

  // Once per check period (message time) the solution is compared with the pairwise estimates
  // and with other starting points; in between it is only warm-started.
  const int64_t period_us = std::max<int64_t>(1, static_cast<int64_t>(params_.joint_check_period_s * 1e6));
  const bool check = jp.t_n / period_us != last_check_utime_ / period_us || last_check_utime_ < 0;
  if (check) last_check_utime_ = jp.t_n;

  bool cold = false;
  std::vector<JointAgentState> solution = jointStart(jp, ensure_pairwise, out, &cold);
  JointRefinerParams rp;
  rp.range_sigma_m = params_.pairwise.range_sigma_m;
  rp.height_sigma_m = params_.joint_height_sigma_m > 0 ? params_.joint_height_sigma_m : 1.0;
  rp.robust_k_sigma = params_.joint_robust_k_sigma;
  rp.bias_sigma_mps = params_.joint_bias_sigma_mps;
  rp.max_iterations = cold ? params_.joint_cold_iterations : params_.joint_max_iterations;
  // The restarts (other basins) at a lower rate than the checks: each is a few full solves.
  const int64_t restart_us = std::max<int64_t>(1, static_cast<int64_t>(params_.joint_restart_period_s * 1e6));
  if (first_solve_utime_ < 0) first_solve_utime_ = jp.t_n;
  // Early on, a restart at every check (the first solves often start in a wrong basin).
  const bool settling = jp.t_n - first_solve_utime_ < static_cast<int64_t>(params_.joint_restart_settle_s * 1e6);
  const bool restart =
      check && (settling || jp.t_n / restart_us != last_restart_utime_ / restart_us || last_restart_utime_ < 0);
  if (restart) last_restart_utime_ = jp.t_n;
  if (restart && !cold && params_.joint_restarts) {
    const std::vector<JointAgentState> before = solution;
    // Another basin: what the old one said of a heading it moved no longer holds.
    if (restartJoint(jp, ensure_pairwise, out, &rp, &solution))
      for (size_t a = 0; a < solution.size(); ++a)
        if (std::abs(std::remainder(solution[a].yaw_rad - before[a].yaw_rad, 2 * M_PI)) > kHeadingBasinRad)
          heading_memory_.erase(jp.ids[a]);
  }
  bool need_cov = check || cold;
  for (int id : jp.ids) need_cov = need_cov || !joint_memory_.count(id);
  rp.covariance = need_cov;

  const JointRefiner refiner(rp);
  const JointResult res = refiner.solve(joint_scratch_, jp.heights, &solution, headingPriors(jp));
  countDownweighted(solution, rp.robust_k_sigma * rp.range_sigma_m);
  last_solve_utime_ = jp.t_n;
  last_joint_ids_.clear();
  publishJoint(jp, refiner, res, solution, check || cold, ensure_pairwise, out);
  updateHeadingPriors(jp, res, solution, *out);
}

}  // namespace glint::estimator
