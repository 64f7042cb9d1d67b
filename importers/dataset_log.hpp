// A Dataset as a glint log: what the robots' sensors and agents would have put on the bus.
//   DATASET          dataset_info_t, once, first: format, source, odometry and height kinds, counts
//   ODOM_<i>         odometry_t, the robot's odometry (L_i)
//   UWB_RANGE        uwb_range_t, every inter-robot range once, with its two antennas
//   AGENT_STATE_<i>  agent_state_t at 10 Hz, made by the agents' own AgentStateBuilder from the
//                    two above (mean velocity, height, yaw, ranges, the robot's tag lever arms)
//   TRUTH            truth_t at 50 Hz from motion capture (W; frame_yaw_rad the heading of L_i)
// in message-time order, the log timestamp = the message's utime: glint-replay and glint-eval take
// it like a recorded run.
#pragma once

#include <cstdint>
#include <string>

#include "importers/dataset.hpp"

namespace glint::importers {

struct LogCounts {
  int64_t odometry = 0, ranges = 0, agent_states = 0, truth = 0;
  int64_t refused = 0;  // inputs an agent's builder refused (each printed by the caller)
  std::vector<std::string> refusals;  // "robot 3: range out of order (utime ...)" (first 20)
};

// Throws std::runtime_error when the log cannot be written.
LogCounts writeDatasetLog(const Dataset& dataset, const std::string& out_path);

}  // namespace glint::importers
