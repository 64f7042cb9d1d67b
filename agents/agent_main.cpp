// glint-agent --id I: the onboard front end. Gathers the aircraft's odometry (ODOM_<id>) and the
// UWB ranges it takes part in (UWB_RANGE), and broadcasts its state (AGENT_STATE_<id>) at 10 Hz
// on message time, as the paper's aircraft do. The camera back end (BLOBS_<id>) comes with the
// reflection path.
#include "agents/agent_state_builder.hpp"
#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

int main(int argc, char** argv) {
  double rate_hz = 10.0;
  std::unique_ptr<glint::agents::AgentStateBuilder> builder;
  return glint::runtime::processMain(
      "glint-agent", argc, argv,
      [&](CLI::App& app) { app.add_option("--rate", rate_hz, "agent-state broadcast rate, Hz")->check(CLI::Range(0.5, 100.0)); },
      [&](Process& process) {
        const int id = process.id();
        builder = std::make_unique<glint::agents::AgentStateBuilder>(id, static_cast<int64_t>(1e6 / rate_hz));
        auto& bus = process.bus();
        const std::string out_channel = glint::runtime::channel("AGENT_STATE", id);
        bus.subscribe<glint::odometry_t>(glint::runtime::channel("ODOM", id), [&, out_channel](const glint::odometry_t& odom, const std::string& channel) {
          if (auto why = builder->addOdometry(odom); !why.empty()) return bus.reject(channel, why);
          if (auto state = builder->takeDue()) bus.publish(out_channel, *state);
        }, 500);
        bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& range, const std::string& channel) {
          if (auto why = builder->addRange(range); !why.empty()) bus.reject(channel, why);
        }, 5000);
      });
}
