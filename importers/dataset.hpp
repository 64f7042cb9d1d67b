// What an importer makes of a recorded dataset, before it becomes glint's messages: per robot its
// odometry (what its flight controller or wheel odometry would hand glint-agent), its UWB tags,
// every inter-robot range once, and motion-capture truth. Plain structs: no LCM.
//
// Frames: W the motion-capture frame (gravity-aligned, z up); L_i robot i's odometry frame
// (gravity-aligned, its heading unknown to everyone else), x_W = Rz(frame_yaw_i)·x_{L_i} + const;
// body frame x forward, y left, z up.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace glint::importers {

struct OdometrySample {
  int64_t utime = 0;                                   // µs, message time
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();   // in L_i
  double height_m = 0.0;                               // above the floor (0 when not measured)
  double yaw_rad = 0.0;                                // body heading in L_i
  double yaw_rate_radps = 0.0;
};

struct RangeSample {
  int64_t utime = 0;  // µs
  int id_a = 0, id_b = 0;  // robots (initiator, responder)
  int tag_a = -1, tag_b = -1;  // their antennas (Robot::tags_m), -1: the body origin
  double range_m = 0.0;
};

struct TruthPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // body origin in W
  double yaw_rad = 0.0;        // body heading in W
  double frame_yaw_rad = 0.0;  // heading of L_i in W
};

struct TruthSample {
  int64_t utime = 0;
  std::map<int, TruthPose> robots;  // robot id → pose (robots without truth at this time absent)
};

struct Robot {
  int id = 0;
  std::string name;                        // the dataset's name, e.g. "turtlebot1", "ifo002"
  std::map<int, Eigen::Vector3d> tags_m;   // tag id → lever arm in the body frame, m (empty: origin)
  std::vector<OdometrySample> odometry;    // ascending utime
};

struct Dataset {
  std::string format;                      // "tiers", "miluv"
  std::string source;                      // the folder read
  std::vector<Robot> robots;               // ascending id
  std::vector<RangeSample> ranges;         // ascending utime, inter-robot only, each once
  std::vector<TruthSample> truth;          // ascending utime
  bool mocap_derived_odometry = false;
  double odometry_noise_mps = 0.0;         // white noise added to mocap-derived velocities
  std::string odometry;                    // in words
  bool heights_measured = false;
  std::string height;                      // in words
  // What was read and what became of it: "uwb_ranges.csv rows" → 4020, "... anchor ranges (not used)" → 3140.
  std::vector<std::pair<std::string, int64_t>> counts;
  std::vector<std::string> notes;          // every adjustment made to the data, in words

  void count(const std::string& what, int64_t n) { counts.emplace_back(what, n); }
};

// The line of counts and notes printed by glint-import and stored in the DATASET message.
std::string describe(const Dataset& d);

}  // namespace glint::importers
