#include "estimator/swarm_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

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
    : self_id_(self_id),
      params_(std::move(params)),
      history_(params_.lever_arms),
      bank_(self_id, params_.kind, params_.pairwise, params_.use_heights),
      window_(self_id, params_.joint, params_.jointTauS()),
      headings_(params_.joint.heading_prior, params_.jointTauS()),
      scheduler_(self_id, params_.joint, params_.pairwise.range_sigma_m) {}

std::vector<std::string> SwarmEstimator::addAgentState(const AgentStateSample& state) {
  std::vector<std::string> reasons;
  if (!state.vel_mps.allFinite() || !std::isfinite(state.height_m)) {
    reasons.push_back("agent state with a non-finite velocity or height");
    return reasons;
  }
  if (!history_.add(state)) {
    reasons.push_back("agent state out of order");
    return reasons;
  }
  latest_utime_ = std::max(latest_utime_, state.utime);

  for (const auto& r : state.ranges) {
    if (r.id_a != state.id && r.id_b != state.id) continue;  // not the sender's: ignore quietly
    if (r.id_a == r.id_b) continue;
    if (!std::isfinite(r.range_m) || r.range_m <= 0) {
      reasons.push_back("range not finite or not positive");
      continue;
    }
    for (const int id : {r.id_a, r.id_b}) bank_.noteRanged(id, r.utime);
    if (params_.joint.enabled) window_.store(r);
    if (state.id != self_id_) continue;  // the pairwise estimators take the observer's own ranges
    if (!bank_.enqueue(r.id_a == self_id_ ? r.id_b : r.id_a, r)) reasons.push_back("range out of order");
  }
  processQueue(&reasons);
  return reasons;
}

void SwarmEstimator::forgetAgent(int id) {
  if (id == self_id_) return;
  history_.forget(id);
  bank_.forget(id);
  scheduler_.forget(id);
  headings_.forget(id);
  window_.forget(id);
}

double SwarmEstimator::jointWindowS() const {
  const AgentTrack* self = history_.find(self_id_);
  const int64_t fresh_from =
      (self != nullptr ? self->covered_utime : latest_utime_) - static_cast<int64_t>(params_.stale_after_s * 1e6);
  int fresh = 0;
  for (const auto& [id, track] : history_.tracks()) fresh += id != self_id_ && track.covered_utime >= fresh_from;
  const double neighbours = static_cast<double>(fresh);
  const double per = params_.joint.window_neighbours;
  return params_.joint.window_s * (per > 0 ? std::max(1.0, neighbours / per) : 1.0);
}

int64_t SwarmEstimator::jointKeepUs(double window_s) const {
  return static_cast<int64_t>((window_s + params_.stale_after_s + 1.0) * 1e6);
}

int64_t SwarmEstimator::pairwiseHistoryUs(double window_s) const {
  const double joint_keep_s = params_.joint.enabled ? window_s + params_.stale_after_s + 1.0 : 0.0;
  return static_cast<int64_t>(std::max(60.0, joint_keep_s) * 1e6);
}

void SwarmEstimator::processQueue(std::vector<std::string>* reasons) {
  if (history_.find(self_id_) == nullptr) return;
  const int64_t stale_us = static_cast<int64_t>(params_.stale_after_s * 1e6);
  const double window_s = jointWindowS();  // a walk over every track: once per broadcast
  const int64_t pair_history_us = pairwiseHistoryUs(window_s);
  bank_.feed(history_, latest_utime_, stale_us, pair_history_us, reasons, &robust_counts_);
  // Forget velocity no pending or future range can need (keep 5 s of margin).
  int64_t keep_from = latest_utime_ - 5000000;
  const int64_t joint_keep_us = jointKeepUs(window_s);
  if (params_.joint.enabled) {
    keep_from = std::min(keep_from, latest_utime_ - joint_keep_us);
    // The window's ranges are kept as long as the velocities, so the later drop changes no solve.
    window_.prune(latest_utime_, joint_keep_us);
  }
  // A pair's next range integrates both velocities from its last one, unless that is older than
  // pairwiseHistoryUs (the pair restarts then): a neighbour never ranged again, or gone for
  // good, would make every track's history grow without bound. Queued ranges are at most
  // stale_after_s behind, hence the margin.
  const int64_t pair_keep_from = latest_utime_ - pair_history_us - stale_us - 1000000;
  history_.dropBefore(bank_.neededFrom(keep_from, pair_keep_from));
}

std::vector<NeighbourPose> SwarmEstimator::estimates(int64_t now_utime) {
  std::vector<NeighbourPose> out;
  const int64_t stale_us = static_cast<int64_t>(params_.stale_after_s * 1e6);
  for (const auto& [id, p] : bank_.pairs()) {
    NeighbourPose n;
    n.id = id;
    const int64_t last = p.last_range_utime;
    n.age_s = last >= 0 ? (now_utime - last) * 1e-6 : 0.0;
    const AgentTrack* track = history_.find(id);
    const bool silent = track == nullptr || now_utime - track->covered_utime > stale_us;
    // A schedule ranges far pairs seldom: the neighbour is fresh while anyone ranges it (its
    // broadcasts carry them), not only the observer.
    const int64_t newest = std::max(last, bank_.newestRanged(id));
    n.stale = last < 0 || now_utime - newest > stale_us || silent;
    n.origin = params_.joint.enabled ? PoseOrigin::kPairwise : PoseOrigin::kJointOff;
    out.push_back(n);
  }
  // The pairwise solve (AML: a full heading search) is only run when its result is used: always
  // without the joint refinement, else to start or check the joint solution and for fallbacks.
  std::vector<bool> have_pairwise(out.size(), false);
  const std::function<void(size_t)> ensure_pairwise = [&](size_t k) {
    if (have_pairwise[k]) return;
    out[k].pose = bank_.estimate(out[k].id);
    have_pairwise[k] = true;
  };
  if (params_.joint.enabled) {
    const JointContext ctx{history_, bank_,        window_, headings_, robust_counts_, jointWindowS(), resume_trust_us_ > 0,
                           ensure_pairwise};
    scheduler_.refine(ctx, &out);
  }
  for (size_t k = 0; k < out.size(); ++k)
    if (!out[k].joint) ensure_pairwise(k);
  if (resume_trust_us_ > 0) gateWhileResuming(&out);
  return out;
}

}  // namespace glint::estimator
