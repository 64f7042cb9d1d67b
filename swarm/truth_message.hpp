// A TRUTH message as the evaluation's truth sample, once for glint-eval and the launcher's live
// recovery figures. The arrays are num_agents long (LCM decoding sizes them so); non-finite
// entries are dropped later by TruthTrack.
#pragma once

#include <glint/truth_t.hpp>

#include <Eigen/Core>

#include "swarm/eval.hpp"

namespace glint::eval {

inline TruthSample toTruthSample(const glint::truth_t& msg) {
  TruthSample sample;
  sample.utime = msg.utime;
  for (int k = 0; k < msg.num_agents; ++k) {
    AgentTruth a;
    a.position_m = Eigen::Vector3d(msg.position_m[k][0], msg.position_m[k][1], msg.position_m[k][2]);
    a.yaw_rad = msg.yaw_rad[k];
    a.frame_yaw_rad = msg.frame_yaw_rad[k];
    sample.agents[msg.agent_id[k]] = a;
  }
  return sample;
}

}  // namespace glint::eval
