// glint-controller --id I [--leader]: the leader-anchored formation controller (paper 001,
// Sec. III-D). Followers compute a command from every REL_POSE_<I> (10 Hz); the leader holds its
// place from its own odometry (ODOM_<I>). The shape comes from FORMATION (it may change during a
// run). No shape, no estimate or a stale one means hover; every command is bounded.
#include <glint/formation_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <cmath>

#include "controller/formation_controller.hpp"
#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

namespace {

struct ControllerOptions {
  bool leader = false;
  double anchor_after_s = 0.0;  // leader: message time after its first odometry before it anchors
  bool leader_hold = true;
  glint::controller::ControllerParams params;
};

class ControllerProcess {
 public:
  ControllerProcess(Process& process, const ControllerOptions& options)
      : process_(process), options_(options), controller_(process.id(), options.params),
        cmd_channel_(glint::runtime::channel("CMD_VEL", process.id())) {
    auto& bus = process.bus();
    bus.subscribe<glint::formation_t>("FORMATION", [this](const glint::formation_t& m, const std::string& c) { onFormation(m, c); }, 10);
    bus.subscribe<glint::relative_poses_t>(glint::runtime::channel("REL_POSE", process.id()),
                                           [this](const glint::relative_poses_t& m, const std::string& c) { onPoses(m, c); }, 100);
    bus.subscribe<glint::odometry_t>(glint::runtime::channel("ODOM", process.id()),
                                     [this](const glint::odometry_t& m, const std::string& c) { onOdometry(m, c); }, 500);
  }

 private:
  void onFormation(const glint::formation_t& msg, const std::string& channel) {
    if (msg.num_agents != static_cast<int>(msg.agent_id.size()) || msg.offset_m.size() != msg.agent_id.size())
      return process_.bus().reject(channel, "formation with inconsistent counts");
    glint::controller::FormationShape shape;
    shape.leader_id = options_.leader ? process_.id() : msg.leader_id;
    for (int k = 0; k < msg.num_agents; ++k) {
      const Eigen::Vector3d offset(msg.offset_m[k][0], msg.offset_m[k][1], msg.offset_m[k][2]);
      if (!offset.allFinite()) return process_.bus().reject(channel, "formation offset not finite");
      shape.offsets_m[msg.agent_id[k]] = offset;
    }
    if (options_.leader && msg.leader_id != process_.id() && !warned_leader_) {
      spdlog::warn("FORMATION names leader {}, but this controller was started with --leader", msg.leader_id);
      warned_leader_ = true;
    }
    if (controller_.hasShape() && sameShape(controller_.shape(), shape)) return;
    controller_.setShape(shape);
    spdlog::info("formation: {} agents, leader {}", shape.offsets_m.size(), shape.leader_id);
  }

  static bool sameShape(const glint::controller::FormationShape& a, const glint::controller::FormationShape& b) {
    if (a.leader_id != b.leader_id || a.offsets_m.size() != b.offsets_m.size()) return false;
    for (const auto& [id, off] : a.offsets_m) {
      auto it = b.offsets_m.find(id);
      if (it == b.offsets_m.end() || (it->second - off).norm() > 1e-9) return false;
    }
    return true;
  }

  void onOdometry(const glint::odometry_t& msg, const std::string& channel) {
    const Eigen::Vector3d vel(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);
    if (!vel.allFinite() || !std::isfinite(msg.height_m)) return process_.bus().reject(channel, "odometry not finite");
    if (msg.utime <= last_odom_utime_) return process_.bus().reject(channel, "odometry out of order");
    if (first_odom_utime_ < 0) first_odom_utime_ = msg.utime;
    if (last_odom_utime_ >= 0) own_position_m_.head<2>() += vel.head<2>() * ((msg.utime - last_odom_utime_) * 1e-6);
    own_position_m_.z() = msg.height_m;
    last_odom_utime_ = msg.utime;
    if (!options_.leader) return;
    if (msg.utime < next_leader_utime_) return;  // the leader commands at 10 Hz of message time
    next_leader_utime_ = msg.utime + 100000;
    const bool anchoring = (msg.utime - first_odom_utime_) * 1e-6 < options_.anchor_after_s;
    if (anchoring) controller_.resetLeaderAnchor();  // e.g. during take-off: anchor once it is up
    publish(controller_.compute(msg.utime, {}, options_.leader_hold ? std::optional<Eigen::Vector3d>(own_position_m_) : std::nullopt),
            msg.utime);
  }

  void onPoses(const glint::relative_poses_t& msg, const std::string& channel) {
    if (options_.leader) return;
    std::vector<glint::controller::NeighbourEstimate> estimates;
    for (const auto& p : msg.poses) {
      if (p.stale) continue;
      glint::controller::NeighbourEstimate e;
      e.id = p.target_id;
      e.rel_position_m = Eigen::Vector3d(p.position_m[0], p.position_m[1], p.position_m[2]);
      e.utime = p.utime;
      e.valid = p.valid;
      estimates.push_back(e);
    }
    if (msg.num_poses != static_cast<int>(msg.poses.size())) return process_.bus().reject(channel, "inconsistent pose count");
    publish(controller_.compute(msg.utime, estimates), msg.utime);
  }

  void publish(const glint::controller::VelocityCommand& cmd, int64_t utime) {
    glint::velocity_cmd_t msg{};
    msg.utime = utime;
    msg.sender_id = process_.id();
    msg.target_id = process_.id();
    msg.mode = cmd.hovering() ? glint::velocity_cmd_t::MODE_HOVER : glint::velocity_cmd_t::MODE_VELOCITY;
    for (int a = 0; a < 3; ++a) msg.vel_mps[a] = cmd.vel_mps[a];
    msg.yaw_rate_radps = 0.0;
    process_.bus().publish(cmd_channel_, msg);
    if (cmd.hovering() && cmd.reason != last_reason_) spdlog::info("hover: {}", cmd.reason);
    last_reason_ = cmd.hovering() ? cmd.reason : std::string();
    process_.setDegraded(cmd.hovering() && !options_.leader);
    process_.setDetail(cmd.hovering() ? "hover: " + cmd.reason : std::string(glint::controller::toString(cmd.mode)));
  }

  Process& process_;
  ControllerOptions options_;
  glint::controller::FormationController controller_;
  std::string cmd_channel_;
  Eigen::Vector3d own_position_m_ = Eigen::Vector3d::Zero();  // integrated odometry, L_i; z = height
  int64_t first_odom_utime_ = -1, last_odom_utime_ = -1, next_leader_utime_ = -1;
  std::string last_reason_;
  bool warned_leader_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  ControllerOptions options;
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
      [&](Process& process) {
        options.params.leader_hold_position = options.leader && options.leader_hold;
        controller = std::make_unique<ControllerProcess>(process, options);
      });
}
