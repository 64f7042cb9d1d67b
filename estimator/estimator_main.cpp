// glint-estimator --id I [--estimator aml|ekf] [--tau S]: the relative poses of every neighbour
// of aircraft I. Subscribes every AGENT_STATE_<j> (velocity, height, yaw, ranges) and publishes
// REL_POSE_<I> (source uwb) each time its own broadcast arrives (10 Hz, message time). A
// neighbour that falls silent is reported stale.
#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/relative_poses_t.hpp>

#include <cmath>

#include "estimator/swarm_estimator.hpp"
#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

namespace {

glint::estimator::AgentStateSample toSample(const glint::agent_state_t& msg) {
  glint::estimator::AgentStateSample s;
  s.utime = msg.utime;
  s.id = msg.sender_id;
  s.vel_mps = Eigen::Vector3d(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);
  s.height_m = msg.height_m;
  s.yaw_rad = msg.yaw_rad;
  s.yaw_rate_radps = msg.yaw_rate_radps;
  for (const auto& r : msg.ranges) s.ranges.push_back({r.utime, r.initiator_id, r.responder_id, r.range_m});
  return s;
}

glint::relative_poses_t toMessage(int self_id, int64_t utime, const std::vector<glint::estimator::NeighbourPose>& poses) {
  glint::relative_poses_t msg{};
  msg.utime = utime;
  msg.sender_id = self_id;
  for (const auto& n : poses) {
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
    msg.poses.push_back(p);
  }
  msg.num_poses = static_cast<int32_t>(msg.poses.size());
  return msg;
}

}  // namespace

int main(int argc, char** argv) {
  glint::estimator::SwarmEstimatorParams params;
  std::unique_ptr<glint::estimator::SwarmEstimator> swarm;
  return glint::runtime::processMain(
      "glint-estimator", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--estimator", params.kind, "UWB pose estimator: aml (paper 001) or ekf (baseline)")
            ->check(CLI::IsMember({"aml", "ekf"}));
        app.add_option("--tau", params.pairwise.tau_s, "forgetting time constant, s")->check(CLI::PositiveNumber);
        app.add_option("--stale-after", params.stale_after_s, "message time without data before a neighbour is stale, s");
      },
      [&](Process& process) {
        const int self_id = process.id();
        swarm = std::make_unique<glint::estimator::SwarmEstimator>(self_id, params);
        auto& bus = process.bus();
        const std::string out_channel = glint::runtime::channel("REL_POSE", self_id);
        bus.subscribe<glint::agent_state_t>("AGENT_STATE_[0-9]+", [&, self_id, out_channel](const glint::agent_state_t& msg, const std::string& channel) {
          if (channel != glint::runtime::channel("AGENT_STATE", msg.sender_id)) {
            return bus.reject(channel, "sender id does not match the channel");
          }
          for (const auto& why : swarm->addAgentState(toSample(msg))) bus.reject(channel, why);
          if (msg.sender_id == self_id) bus.publish(out_channel, toMessage(self_id, msg.utime, swarm->estimates(msg.utime)));
        }, 2000);
        process.setDetail("estimator " + params.kind);
      });
}
