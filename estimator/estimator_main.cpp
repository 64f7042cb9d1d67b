// glint-estimator --id I [--estimator aml|ekf] [--tau S]: the relative poses of every neighbour
// of aircraft I. Subscribes every AGENT_STATE_<j> (velocity, height, yaw, ranges) and publishes
// REL_POSE_<I> (source uwb) each time its own broadcast arrives (10 Hz, message time). A
// neighbour that falls silent is reported stale. The logic is EstimatorNode's.
#include "estimator/estimator_node.hpp"
#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

int main(int argc, char** argv) {
  glint::estimator::SwarmEstimatorParams params;
  std::unique_ptr<glint::estimator::EstimatorNode> node;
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
        node = std::make_unique<glint::estimator::EstimatorNode>(self_id, params);
        auto& bus = process.bus();
        const std::string out_channel = glint::runtime::channel("REL_POSE", self_id);
        bus.subscribe<glint::agent_state_t>("AGENT_STATE_[0-9]+", [&, out_channel](const glint::agent_state_t& msg, const std::string& channel) {
          if (channel != glint::runtime::channel("AGENT_STATE", msg.sender_id))
            return bus.reject(channel, "sender id does not match the channel");
          std::vector<glint::relative_poses_t> out;
          for (const auto& why : node->onAgentState(msg, &out)) bus.reject(channel, why);
          for (const auto& poses : out) bus.publish(out_channel, poses);
        }, 2000);
        process.setDetail("estimator " + params.kind);
      });
}
