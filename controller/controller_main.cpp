// glint-controller --id I [--leader]: the leader-anchored formation controller (paper 001,
// Sec. III-D). Followers compute a command from every REL_POSE_<I> (10 Hz); the leader holds its
// place from its own odometry (ODOM_<I>). The shape comes from FORMATION (it may change during a
// run). No shape, no estimate or a stale one means hover; every command is bounded. The logic is
// ControllerNode's (controller/controller_node.hpp), which glint-replay --controllers runs too.
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include "controller/controller_node.hpp"
#include "runtime/process.hpp"

using glint::runtime::Process;

namespace {

class ControllerProcess {
 public:
  ControllerProcess(Process& process, const glint::controller::ControllerNodeOptions& options)
      : process_(process), node_(process.id(), options), cmd_channel_(glint::runtime::channel("CMD_VEL", process.id())) {
    auto& bus = process.bus();
    bus.subscribe<glint::formation_t>("FORMATION", [this](const glint::formation_t& m, const std::string& c) { onFormation(m, c); }, 10);
    bus.subscribe<glint::relative_poses_t>(glint::runtime::channel("REL_POSE", process.id()),
                                           [this](const glint::relative_poses_t& m, const std::string& c) {
                                             std::vector<glint::velocity_cmd_t> out;
                                             handle(c, node_.onRelativePoses(m, &out), out);
                                           }, 100);
    bus.subscribe<glint::odometry_t>(glint::runtime::channel("ODOM", process.id()),
                                     [this](const glint::odometry_t& m, const std::string& c) {
                                       std::vector<glint::velocity_cmd_t> out;
                                       handle(c, node_.onOdometry(m, &out), out);
                                     }, 500);
  }

 private:
  void onFormation(const glint::formation_t& msg, const std::string& channel) {
    glint::controller::FormationUpdate update;
    handle(channel, node_.onFormation(msg, &update), {});
    if (update.leader_mismatch && !warned_leader_) {
      spdlog::warn("FORMATION names leader {}, but this controller was started with --leader", msg.leader_id);
      warned_leader_ = true;
    }
    if (update.changed) {
      const auto& shape = node_.controller().shape();
      spdlog::info("formation: {} agents, leader {}", shape.offsets_m.size(), shape.leader_id);
    }
  }

  void handle(const std::string& channel, const std::vector<std::string>& refused,
              const std::vector<glint::velocity_cmd_t>& out) {
    for (const auto& why : refused) process_.bus().reject(channel, why);
    for (const auto& msg : out) {
      process_.bus().publish(cmd_channel_, msg);
      const auto& cmd = node_.lastCommand();
      if (cmd.hovering() && cmd.reason != last_reason_) spdlog::info("hover: {}", cmd.reason);
      last_reason_ = cmd.hovering() ? cmd.reason : std::string();
      process_.setDegraded(cmd.hovering() && !node_.isLeader());
      process_.setDetail(cmd.hovering() ? "hover: " + cmd.reason : std::string(glint::controller::toString(cmd.mode)));
    }
  }

  Process& process_;
  glint::controller::ControllerNode node_;
  std::string cmd_channel_;
  std::string last_reason_;
  bool warned_leader_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  glint::controller::ControllerNodeOptions options;
  std::unique_ptr<ControllerProcess> controller;
  return glint::runtime::processMain(
      "glint-controller", argc, argv,
      [&](CLI::App& app) {
        app.add_flag("--leader", options.leader, "this aircraft is the formation leader: it holds its place");
        app.add_option("--anchor-after", options.anchor_after_s, "leader: seconds of message time before it anchors (take-off)");
        app.add_option("--k-xy", options.params.k_xy_1ps, "horizontal gain, 1/s");
        app.add_option("--k-z", options.params.k_z_1ps, "vertical gain, 1/s");
        app.add_option("--v-max", options.params.v_sat_mps, "saturation of the command norm, m/s");
        app.add_option("--timeout", options.params.estimate_timeout_s, "estimates older than this are ignored, s");
      },
      [&](Process& process) { controller = std::make_unique<ControllerProcess>(process, options); });
}
