// One observer's view of the swarm from UWB and odometry: a pairwise relative pose estimator per
// neighbour, fed from the agents' state broadcasts (velocity, height, yaw, ranges). No LCM: the
// glint-estimator process and the offline replay both drive this class.
//
// Timing: each broadcast carries the mean velocity over the period that ends at its utime, so a
// range taken at t can only be integrated once both ends' broadcasts cover t. Ranges wait in a
// queue until then, which keeps the result independent of message arrival order across agents.
//
// Joint refinement (params.joint.enabled, on by default): the pairwise estimates only use the observer's
// own ranges. Every broadcast also carries the ranges between neighbours (j–k), so estimates()
// refines all neighbours together from every range in a sliding window and the heights
// (JointRefiner: positions, headings and relative odometry biases, Cauchy loss), initialised from
// the pairwise estimates and warm-started from its last solution. Once a second (message time) it
// is checked: restarted from the pairwise estimates and from its mirror image (the lowest cost
// wins: with little motion there are other minima) and compared with the pairwise estimate on the
// observer's own ranges (much worse → that neighbour falls back to pairwise, NeighbourPose::origin
// says why). The pairwise solve itself only runs when its result is needed. This matters most
// when the swarm holds still and the pairwise heading is barely observable.
//
// The pieces, one job each: VelocityHistory (every agent's broadcast velocity), PairwiseBank
// (the pairwise estimators and their range queues), JointWindow (the swarm's ranges and what a
// solve gathers from them), HeadingPriorBook (the heading memory beyond the window) and
// JointScheduler (when to solve, carry, check, restart or fall back). This class routes the
// broadcasts to them and assembles the estimates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "estimator/heading_prior_book.hpp"
#include "estimator/joint_scheduler.hpp"
#include "estimator/joint_window.hpp"
#include "estimator/pairwise_bank.hpp"
#include "estimator/robust_ranges.hpp"
#include "estimator/swarm_estimator_params.hpp"
#include "estimator/swarm_types.hpp"
#include "estimator/velocity_history.hpp"

namespace glint::estimator {

class SwarmEstimator {
 public:
  SwarmEstimator(int self_id, SwarmEstimatorParams params);

  // Adds one broadcast (own or a neighbour's). Returns the reasons of anything refused
  // (empty: all accepted). The pairwise estimators take ranges from the observer's own broadcasts
  // only; the joint refinement keeps every agent's, deduplicated by (utime, pair) since both ends
  // report each range.
  std::vector<std::string> addAgentState(const AgentStateSample& state);

  // Estimates of every neighbour heard so far, at message time now_utime.
  std::vector<NeighbourPose> estimates(int64_t now_utime);

  int selfId() const { return self_id_; }
  // How many ranges were refused or down-weighted as outliers (NLOS), since the start.
  const RobustRangeCounts& robustCounts() const { return robust_counts_; }
  int64_t latestUtime() const { return latest_utime_; }
  // Velocity segments held over all tracks (their history is bounded: 60 s or the joint window's, see
  // pairwiseHistoryUs()).
  size_t velocitySegmentsHeld() const { return history_.segmentsHeld(); }
  // Forgets neighbour id (its clock jumped: what was kept of it is on the old time): its
  // broadcasts, its pairwise estimator and queued ranges, its joint memory and every range of
  // it in the joint window. Nothing of any other neighbour changes; the next broadcast of id
  // starts it afresh. Not for the observer itself (its clock is everyone's reference).
  void forgetAgent(int id);

  // Warm restart (swarm_estimator_warm.cpp). warmState: what is worth resuming from now (nothing
  // without the joint refinement: the pairwise estimators restart cold). warmStart, on a fresh
  // estimator before its first broadcast: the joint window and solutions come back as they were;
  // the broadcasts missed while the process was down are bridged as any late broadcast is (the
  // first one after the gap holds its velocity over it). false and *why when refused (another
  // aircraft's, or not fresh).
  WarmState warmState() const;
  bool warmStart(const WarmState& state, std::string* why = nullptr);
  int warmStartsApplied() const { return warm_applied_; }
  // A restarted estimator (with or without a usable checkpoint): for the first trust_after_s of
  // message time its pairwise estimates, which rest on the few ranges heard since the restart,
  // are published valid = false ("restarted: pairwise not yet trusted") and are no starting
  // point for the joint refinement, so only a neighbour resumed from the checkpoint is published
  // valid meanwhile. Without it (a process's first start) nothing changes.
  void markRestarted(double trust_after_s = 10.0);
  bool resuming() const { return resume_trust_us_ > 0; }

 private:
  // Feeds the pairwise estimators what the velocities now cover, then drops what no range can need.
  void processQueue(std::vector<std::string>* reasons);
  // The joint window (s): joint.window_s, longer for a large swarm (joint.window_neighbours). It
  // counts the neighbours heard within the stale timeout: a dead one's track stays until it is
  // forgotten, and would keep a shrunk swarm's window (and CPU) long.
  double jointWindowS() const;
  // The joint window's ranges and velocities are kept this much longer than the window (µs), so
  // a late drop changes no solve; window_s: jointWindowS().
  int64_t jointKeepUs(double window_s) const;
  // The longest gap between two ranges of a pair over which its pairwise estimator integrates
  // the odometry (µs): 60 s, or the joint window's history when longer; after a longer gap the
  // pair restarts.
  int64_t pairwiseHistoryUs(double window_s) const;
  void gateWhileResuming(std::vector<NeighbourPose>* out);

  int self_id_;
  SwarmEstimatorParams params_;
  VelocityHistory history_;
  PairwiseBank bank_;
  JointWindow window_;
  HeadingPriorBook headings_;
  JointScheduler scheduler_;
  RobustRangeCounts robust_counts_;
  int64_t latest_utime_ = -1;
  int64_t resume_trust_us_ = 0, resume_start_utime_ = -1;
  int warm_applied_ = 0;
};

}  // namespace glint::estimator
