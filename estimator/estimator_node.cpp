#include "estimator/estimator_node.hpp"

#include <cmath>

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg) {
  AgentStateSample s;
  s.utime = msg.utime;
  s.id = msg.sender_id;
  s.vel_mps = Eigen::Vector3d(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);
  s.height_m = msg.height_m;
  s.yaw_rad = msg.yaw_rad;
  s.yaw_rate_radps = msg.yaw_rate_radps;
  for (const auto& r : msg.ranges) s.ranges.push_back({r.utime, r.initiator_id, r.responder_id, r.range_m});
  return s;
}

namespace {

glint::relative_pose_t toPose(int self_id, int64_t utime, const NeighbourPose& n) {
  glint::relative_pose_t p{};
  p.utime = utime;
  p.sender_id = self_id;
  p.target_id = n.id;
  p.source = glint::relative_pose_t::SOURCE_UWB;
  p.valid = n.pose.valid && n.pose.p_m.allFinite() && std::isfinite(n.pose.yaw_rad);
  p.stale = n.stale;
  if (p.valid) {
    for (int a = 0; a < 3; ++a) p.position_m[a] = n.pose.p_m[a];
    p.yaw_rad = n.pose.yaw_rad;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p.covariance[4 * r + c] = n.pose.cov(r, c);
    p.cost = n.pose.cost;
    p.heading_margin = n.pose.heading_margin;
  }
  p.num_measurements = n.pose.num_ranges;
  p.age_s = n.age_s;
  return p;
}

}  // namespace

EstimatorNode::EstimatorNode(int self_id, SwarmEstimatorParams params) : swarm_(self_id, std::move(params)) {}

std::vector<std::string> EstimatorNode::onAgentState(const glint::agent_state_t& msg,
                                                     std::vector<glint::relative_poses_t>* out) {
  auto reasons = swarm_.addAgentState(toSample(msg));
  if (msg.sender_id == swarm_.selfId() && out != nullptr) {
    glint::relative_poses_t poses{};
    poses.utime = msg.utime;
    poses.sender_id = swarm_.selfId();
    for (const auto& n : swarm_.estimates(msg.utime)) poses.poses.push_back(toPose(swarm_.selfId(), msg.utime, n));
    poses.num_poses = static_cast<int32_t>(poses.poses.size());
    out->push_back(std::move(poses));
  }
  return reasons;
}

}  // namespace glint::estimator
