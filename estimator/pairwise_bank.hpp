// The pairwise estimators of one observer, one per neighbour, each fed the observer's own ranges
// with that neighbour. A range waits in its pair's queue until both ends' broadcast velocity
// covers its time, which keeps the result independent of message arrival order across agents.
// Also how recently each agent was ranged by anyone (what keeps a neighbour fresh). No LCM.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "estimator/pose_estimator.hpp"
#include "estimator/robust_ranges.hpp"
#include "estimator/swarm_types.hpp"
#include "estimator/velocity_history.hpp"

namespace glint::estimator {

class PairwiseBank {
 public:
  struct Pair {
    std::unique_ptr<PairwiseEstimator> estimator;
    int64_t last_range_utime = -1;    // latest range fed to the estimator
    int64_t newest_range_utime = -1;  // latest range seen (queued or used)
    std::deque<RangeSample> queue;    // ranges waiting for both ends' velocity, by utime
    // Lever arms (own frames) of the antennas of the latest range fed: the pairwise estimator
    // tracks the antenna-to-antenna vector, moved to the bodies when it is read.
    Eigen::Vector3d lever_self_m = Eigen::Vector3d::Zero(), lever_other_m = Eigen::Vector3d::Zero();
  };

  // use_heights: each step carries both heights (pins Δz).
  PairwiseBank(int self_id, EstimatorKind kind, PairwiseParams params, bool use_heights);

  // Agent id took part in a range at utime (anyone's): its freshness.
  void noteRanged(int id, int64_t utime);
  // The newest range anyone reported with agent id; -1: none.
  int64_t newestRanged(int id) const;

  // Queues one of the observer's own ranges with neighbour `other` (creating its pair); false
  // when it is not newer than the pair's newest.
  bool enqueue(int other, const RangeSample& r);
  // Feeds every queued range both ends' velocity now covers. A range whose neighbour's broadcast
  // is more than stale_us late is dropped; a pair not ranged for longer than history_us restarts.
  // The reasons of anything refused go to *reasons, the ranges used to *counts.
  void feed(const VelocityHistory& history, int64_t latest_utime, int64_t stale_us, int64_t history_us,
            std::vector<std::string>* reasons, RobustRangeCounts* counts);
  // The earliest velocity a pending or future range can need, at most keep_from: a pair's last
  // range when it is not older than pair_keep_from, a queued range's time.
  int64_t neededFrom(int64_t keep_from, int64_t pair_keep_from) const;

  const std::map<int, Pair>& pairs() const { return pairs_; }
  int64_t lastRangeUtime(int id) const { return pairs_.at(id).last_range_utime; }
  // Pair id's estimate, body to body (the lever arms of the latest range applied): the solve
  // itself (AML: a full heading search), run on every call.
  PoseEstimate estimate(int id) const;
  void forget(int id);

 private:
  Pair& pair(int neighbour_id);

  int self_id_;
  EstimatorKind kind_;
  PairwiseParams params_;
  bool use_heights_;
  std::map<int, Pair> pairs_;
  std::map<int, int64_t> newest_ranged_utime_;  // per agent: its newest range with anyone (heard)
};

}  // namespace glint::estimator
