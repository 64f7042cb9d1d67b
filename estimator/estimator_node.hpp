// The estimator of one aircraft as a message-in, messages-out node: decoded glint messages go in,
// the relative poses to publish come out. No transport: glint-estimator wraps it around the bus,
// glint-replay around a log, tests call it directly — so live, replayed and tested runs agree.
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/relative_poses_t.hpp>

#include <string>
#include <vector>

#include "estimator/swarm_estimator.hpp"

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg);

class EstimatorNode {
 public:
  EstimatorNode(int self_id, SwarmEstimatorParams params);

  // One agent-state broadcast (the observer's own or a neighbour's). Returns why anything was
  // refused; when the broadcast is the observer's own (10 Hz), *out gets the poses to publish.
  std::vector<std::string> onAgentState(const glint::agent_state_t& msg, std::vector<glint::relative_poses_t>* out);

  int selfId() const { return swarm_.selfId(); }

 private:
  SwarmEstimator swarm_;
};

}  // namespace glint::estimator
