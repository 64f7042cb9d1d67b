#include "controller/controller_process.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>

#include "runtime/cli_checks.hpp"
#include "runtime/process.hpp"

namespace glint::controller {

void addControllerOptions(CLI::App& app, ControllerNodeOptions& o) {
  app.add_flag("--leader", o.leader, "this aircraft is the formation leader: it holds its place");
  // Bounds: a gain above 20 1/s or a command norm above 20 m/s is no small aircraft's; a negative
  // gain drives the formation apart.
  using runtime::cli::InRange;
  using runtime::cli::Positive;
  app.add_option("--anchor-after", o.anchor_after_s, "leader: seconds of message time before it anchors (take-off)")
      ->check(InRange(0.0, 3600.0));
  app.add_option("--k-xy", o.params.k_xy_1ps, "horizontal gain, 1/s")->check(InRange(0.0, 20.0));
  app.add_option("--k-z", o.params.k_z_1ps, "vertical gain, 1/s")->check(InRange(0.0, 20.0));
  app.add_option("--v-max", o.params.v_sat_mps, "saturation of the command norm, m/s")->check(Positive(20.0));
  app.add_option("--timeout", o.params.estimate_timeout_s, "estimates older than this are ignored, s")
      ->check(Positive(60.0));
  app.add_option("--silent-after", o.silent_after_s, "a neighbour unmeasured this long leaves the computation, s")
      ->check(Positive(60.0));
  app.add_option("--leader-silent-after", o.leader_silent_after_s, "follower: hover when the leader is unmeasured this long, s")
      ->check(Positive(60.0));
  app.add_option_function<std::string>(
         "--leader-weight",
         [&o](const std::string& text) {
           o.params.leader_weight.reset();
           if (text != "auto") o.params.leader_weight = std::stod(text);
         },
         "follower: the leader's weight against each other neighbour's (1: the paper; auto: as much as all the "
         "others in use, the default)")
      ->check(CLI::IsMember({"auto"}) | Positive(1000.0));
}

std::vector<std::string> controllerArgs(const ControllerNodeOptions& o) {
  std::vector<std::string> a;
  if (o.leader) a.insert(a.end(), {"--leader", "--anchor-after", runtime::exactArg(o.anchor_after_s)});
  a.insert(a.end(), {"--k-xy", runtime::exactArg(o.params.k_xy_1ps), "--k-z", runtime::exactArg(o.params.k_z_1ps), "--v-max",
                     runtime::exactArg(o.params.v_sat_mps), "--timeout", runtime::exactArg(o.params.estimate_timeout_s),
                     "--silent-after", runtime::exactArg(o.silent_after_s), "--leader-silent-after",
                     runtime::exactArg(o.leader_silent_after_s), "--leader-weight",
                     o.params.leader_weight ? runtime::exactArg(*o.params.leader_weight) : std::string("auto")});
  return a;
}

ControllerProcess::ControllerProcess(runtime::Bus& bus, int self_id, const ControllerNodeOptions& options,
                                     runtime::Process* process)
    : bus_(bus), process_(process), node_(self_id, options), cmd_channel_(runtime::channel("CMD_VEL", self_id)) {
  if (!bus_.isLog()) node_.setWallClock(sanity::wallClockUs);  // used only when max_wall_skew_us > 0
  bus_.subscribe<glint::formation_t>(
      "FORMATION", [this](const glint::formation_t& m, const std::string& c) { onFormation(m, c); }, 10);
  bus_.subscribe<glint::relative_poses_t>(
      runtime::channel("REL_POSE", self_id),
      [this](const glint::relative_poses_t& m, const std::string& c) {
        std::vector<glint::velocity_cmd_t> out;
        handle(c, node_.onRelativePoses(m, &out), out);
        for (const auto& e : node_.contact().events()) spdlog::info("{} (message time {:.2f} s)", e, m.utime * 1e-6);
      },
      100);
  bus_.subscribe<glint::odometry_t>(
      runtime::channel("ODOM", self_id),
      [this](const glint::odometry_t& m, const std::string& c) {
        std::vector<glint::velocity_cmd_t> out;
        handle(c, node_.onOdometry(m, &out), out);
      },
      500);
}

void ControllerProcess::onFormation(const glint::formation_t& msg, const std::string& channel) {
  FormationUpdate update;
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

void ControllerProcess::handle(const std::string& channel, const std::vector<std::string>& refused,
                               const std::vector<glint::velocity_cmd_t>& out) {
  for (const auto& why : refused) bus_.reject(channel, why);
  for (const auto& msg : out) {
    bus_.publish(cmd_channel_, msg);
    const auto& cmd = node_.lastCommand();
    if (cmd.hovering() && cmd.reason != last_reason_) spdlog::info("hover: {}", cmd.reason);
    last_reason_ = cmd.hovering() ? cmd.reason : std::string();
    if (process_ == nullptr) continue;
    process_->setDegraded(cmd.hovering() && !node_.isLeader());
    std::string detail = cmd.hovering() ? "hover: " + cmd.reason : std::string(toString(cmd.mode));
    const auto silent = node_.contact().silentIds();
    for (size_t k = 0; k < silent.size(); ++k) detail += (k == 0 ? "; silent: " : " ") + std::to_string(silent[k]);
    process_->setDetail(detail);
  }
}

}  // namespace glint::controller
