// Every agent's broadcast velocity over time: piecewise constant, one segment per broadcast, with
// the cumulative displacement at each segment's start (own frame) and the body heading at both
// ends. What the pairwise estimators integrate between ranges and what places the joint
// window's ranges and heights. No LCM.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>

#include "estimator/swarm_types.hpp"

namespace glint::estimator {

struct VelocitySegment {
  int64_t start_utime, end_utime;  // µs, the period (start, end] the velocity covers
  Eigen::Vector3d vel_mps;         // mean velocity, own frame
  double height_m;
  Eigen::Vector3d cum_start_m;  // displacement from the first broadcast's start to start_utime, own frame
  double yaw_start_rad = 0.0, yaw_end_rad = 0.0;  // body heading in the own frame at both ends
};

struct AgentTrack {
  std::deque<VelocitySegment> segments;  // contiguous, in time order
  int64_t covered_utime = -1;            // velocity known up to here
  std::map<int, Eigen::Vector3d> tags_m;  // the latest broadcast's antennas
  bool bridge_gap = false;               // restored from a checkpoint: the next broadcast follows a gap
};

class VelocityHistory {
 public:
  // lever_arms: place the antennas by the broadcast lever arms (false: every antenna at the body origin).
  explicit VelocityHistory(bool lever_arms) : lever_arms_(lever_arms) {}

  // Appends the broadcast's velocity to its agent's track; false (nothing changed) when it is not
  // newer than what the track covers. The state must be finite.
  bool add(const AgentStateSample& state);
  // Restores one track from a checkpoint (contiguous segments only): the next broadcast of it
  // bridges the gap. Nothing is kept of an empty one.
  void restore(const WarmTrack& track);

  const AgentTrack* find(int id) const {
    const auto it = tracks_.find(id);
    return it == tracks_.end() ? nullptr : &it->second;
  }
  const AgentTrack& at(int id) const { return tracks_.at(id); }
  const std::map<int, AgentTrack>& tracks() const { return tracks_; }
  bool empty() const { return tracks_.empty(); }
  size_t segmentsHeld() const;

  // Mean velocity of the track over (from, to], and the height of the broadcast covering to.
  static bool meanVelocity(const AgentTrack& track, int64_t from_utime, int64_t to_utime, Eigen::Vector3d* vel_mps,
                           double* height_m);
  // Cumulative own-frame displacement of the track at t (within its segments); false outside.
  static bool cumulativeAt(const AgentTrack& track, int64_t utime, Eigen::Vector3d* cum_m);
  // Where antenna tag of the track sits relative to its body origin at utime, own frame (zero
  // without lever arms, for -1 or an unknown tag).
  Eigen::Vector3d leverAt(const AgentTrack& track, int64_t utime, int tag) const;

  // Drops every track's segments that end before keep_from (two stay, whatever their age).
  void dropBefore(int64_t keep_from);
  void forget(int id) { tracks_.erase(id); }

 private:
  // The broadcasts missed while a restarted estimator was down: the velocity ramps linearly from
  // the last restored one to the first new one (a held velocity would shift every range before
  // the gap by the error of that guess).
  static void bridgeGap(AgentTrack& track, const AgentStateSample& state);

  bool lever_arms_;
  std::map<int, AgentTrack> tracks_;
};

}  // namespace glint::estimator
