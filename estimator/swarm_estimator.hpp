// One observer's view of the swarm from UWB and odometry: a pairwise relative pose estimator per
// neighbour, fed from the agents' state broadcasts (velocity, height, yaw, ranges). No LCM: the
// glint-estimator process and the offline replay both drive this class.
//
// Timing: each broadcast carries the mean velocity over the period that ends at its utime, so a
// range taken at t can only be integrated once both ends' broadcasts cover t. Ranges wait in a
// queue until then, which keeps the result independent of message arrival order across agents.
#pragma once

#include <Eigen/Core>

#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "estimator/pose_estimator.hpp"

namespace glint::estimator {

struct RangeSample {
  int64_t utime = 0;  // µs
  int id_a = 0, id_b = 0;
  double range_m = 0.0;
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
};

struct NeighbourPose {
  int id = 0;
  PoseEstimate pose;     // j relative to the observer, in L_observer
  bool stale = false;    // no fresh range or broadcast within the stale timeout
  double age_s = 0.0;    // message time since the newest range with this neighbour
};

struct SwarmEstimatorParams {
  std::string kind = "aml";      // "aml" | "ekf"
  PairwiseParams pairwise;
  double stale_after_s = 2.0;    // message time without ranges / broadcasts → stale
  bool use_heights = true;       // pin Δz from both heights (poor vertical motion)
};

class SwarmEstimator {
 public:
  SwarmEstimator(int self_id, SwarmEstimatorParams params);

  // Adds one broadcast (own or a neighbour's). Returns the reasons of anything refused
  // (empty: all accepted). Ranges are taken from the observer's own broadcasts only, so a range
  // reported by both ends is used once.
  std::vector<std::string> addAgentState(const AgentStateSample& state);

  // Estimates of every neighbour heard so far, at message time now_utime.
  std::vector<NeighbourPose> estimates(int64_t now_utime);

  int selfId() const { return self_id_; }
  int64_t latestUtime() const { return latest_utime_; }

 private:
  struct Segment {
    int64_t start_utime, end_utime;
    Eigen::Vector3d vel_mps;
    double height_m;
  };
  struct AgentTrack {
    std::deque<Segment> segments;
    int64_t covered_utime = -1;  // velocity known up to here
  };
  struct Pair {
    std::unique_ptr<PairwiseEstimator> estimator;
    int64_t last_range_utime = -1;    // latest range fed to the estimator
    int64_t newest_range_utime = -1;  // latest range seen (queued or used)
    std::deque<RangeSample> queue;    // ranges waiting for both ends' velocity, by utime
  };

  // Mean velocity of agent id over (from, to], from its piecewise-constant broadcasts.
  bool meanVelocity(const AgentTrack& track, int64_t from_utime, int64_t to_utime, Eigen::Vector3d* vel_mps,
                    double* height_m) const;
  void processQueue(std::vector<std::string>* reasons);
  Pair& pair(int neighbour_id);

  int self_id_;
  SwarmEstimatorParams params_;
  std::map<int, AgentTrack> tracks_;
  std::map<int, Pair> pairs_;
  int64_t latest_utime_ = -1;
};

}  // namespace glint::estimator
