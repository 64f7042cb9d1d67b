// Plain event structs the world emits; the sim process turns them into LCM messages.
// Frames: "world" is the simulator's inertial frame (z up, floor at z = 0), never seen by the
// onboard software. "own frame" (L_i) is aircraft i's gravity-aligned odometry frame, rotated
// about z by the aircraft's unknown, drifting frame yaw offset: v_world = Rz(offset) * v_own.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace glint::sim {

// One double-sided two-way ranging exchange; both ends hear the same value.
struct RangeEvent {
  int64_t utime = 0;  // µs, sim time of the exchange
  int id_a = 0;       // initiator (lower id in the paper's schedule)
  int id_b = 0;
  double range_m = 0.0;  // noisy, biased, sometimes an NLOS outlier
  int tag_a = -1, tag_b = -1;  // the antennas (index into Scenario::uwb.tag_offsets_m); -1: body origin
  bool nlos = false;           // the world drew an NLOS outlier (the emulated radio's first path drops)
};

struct OdometryEvent {
  int64_t utime = 0;  // µs, sim time of the sample
  int id = 0;
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();  // own frame L_i, noisy + slowly varying bias
  double height_m = 0.0;        // range finder, above the floor
  double roll_rad = 0.0;        // FLU body, ZYX convention: roll > 0 accelerates to the right
  double pitch_rad = 0.0;       // pitch > 0 (nose down) accelerates forward
  double yaw_rad = 0.0;         // aircraft heading in its own frame L_i (drifts with the frame)
  double yaw_rate_radps = 0.0;  // gyro z, includes the gyro bias that makes the frame drift
};

struct AgentTruth {
  int id = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();     // world
  double yaw_rad = 0.0;                // aircraft heading in the world
  double frame_yaw_offset_rad = 0.0;   // yaw of L_i in the world: x_world = Rz(offset) * x_own
};

struct TruthEvent {
  int64_t utime = 0;
  std::vector<AgentTruth> agents;  // index = agent id
};

// Everything one World::step produced, each vector in time order.
struct StepEvents {
  std::vector<RangeEvent> ranges;
  std::vector<OdometryEvent> odometry;
  std::vector<TruthEvent> truth;
  bool empty() const { return ranges.empty() && odometry.empty() && truth.empty(); }
};

}  // namespace glint::sim
