// The plain data SwarmEstimator and its pieces exchange: what one agent broadcasts, a neighbour's
// estimated pose and where it came from, and what a warm restart resumes from. No LCM.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <vector>

#include "estimator/pose_estimator.hpp"

namespace glint::estimator {

struct RangeSample {
  int64_t utime = 0;  // µs
  int id_a = 0, id_b = 0;
  double range_m = 0.0;
  int tag_a = -1, tag_b = -1;  // antenna at each end (AgentStateSample::tags); -1: the body origin
};

// What one agent broadcasts (agent_state_t without LCM). Frame L_id.
struct AgentStateSample {
  int64_t utime = 0;                                 // µs, end of the period the velocity covers
  int id = 0;
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();  // mean velocity over the period, L_id
  double height_m = 0.0;
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  std::vector<RangeSample> ranges;                   // ranges this agent took part in
  std::map<int, Eigen::Vector3d> tags_m;             // its antennas: tag id → lever arm, body frame (m)
};

// Where a neighbour's pose came from: the joint refinement, or why the pairwise estimate stands.
enum class PoseOrigin {
  kJoint,
  kPairwise,                   // joint on, not (yet) solved for this neighbour
  kJointOff,
  kStale,
  kNeighbourVelocityLate,
  kRestartedNoJointStart,      // a restarted estimator before its first joint solve
  kNoPairwiseStart,            // the joint solve has no pairwise estimate to start from
  kTooFewRanges,
  kJointCostWorse,             // the joint solution fits the own ranges worse than the pairwise one
  kJointNotConverged,
  kRestartedPairwiseNotTrusted,  // a restarted estimator's young pairwise estimate
};
// One name per origin, for logs, status details and tests ("joint", "too few ranges", ...).
const char* toString(PoseOrigin origin);

struct NeighbourPose {
  int id = 0;
  PoseEstimate pose;     // j relative to the observer, in L_observer; joint: at t_N, the latest time
                         // all agents in the solve have velocity for (≤ joint.max_lag_s old)
  bool stale = false;    // no fresh range or broadcast within the stale timeout
  double age_s = 0.0;    // message time since the newest range with this neighbour
  bool joint = false;    // pose from the joint refinement; false: the pairwise estimate
  int64_t utime = -1;    // µs, message time the pose refers to (joint: t_N); -1: the time asked for
  PoseOrigin origin = PoseOrigin::kPairwise;
};

// What a restarted estimator resumes from (estimator/checkpoint.hpp stores it; what is kept and
// why: swarm_estimator_warm.cpp): the joint refinement's window — every agent's broadcast
// velocity history and the swarm's ranges — and its last solution per neighbour. Frames: p_m in
// L_self; the bias and each track's velocities in the agent's own frame.
struct WarmNeighbour {
  int id = 0;
  int64_t utime = 0;                                   // µs, the time p_m refers to (t_N of its solve)
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();       // L_self
  double yaw_rad = 0.0;                                // heading of L_other in L_self
  Eigen::Vector2d bias_mps = Eigen::Vector2d::Zero();  // odometry bias relative to the observer's, L_other
  // Its heading prior (SwarmEstimatorParams::joint.heading_prior): heading of L_other in L_self,
  // information (rad⁻², 0: none) and the time of its last update (µs).
  double heading_prior_yaw_rad = 0.0, heading_prior_info_per_rad2 = 0.0;
  int64_t heading_prior_utime = 0;
};
struct WarmSegment {
  int64_t start_utime = 0, end_utime = 0;              // µs, the period (start, end] the velocity covers
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();   // mean velocity, L_id
  double height_m = 0.0;
};
struct WarmTrack {
  int id = 0;
  std::vector<WarmSegment> segments;  // contiguous, in time order
};
struct WarmRange {
  int64_t utime = 0;
  int id_lo = 0, id_hi = 0;  // id_lo < id_hi
  int tag_lo = -1, tag_hi = -1;  // the antenna at each end (-1: the body origin)
  double range_m = 0.0;
};
struct WarmState {
  int self_id = 0;
  int64_t utime = -1;  // µs, latest message time the estimator had heard
  std::vector<WarmNeighbour> neighbours;
  std::vector<WarmTrack> tracks;
  std::vector<WarmRange> ranges;  // in (utime, lo, hi) order
};

}  // namespace glint::estimator
