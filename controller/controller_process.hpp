// The controller process of one aircraft as an object on a bus: FORMATION, REL_POSE_<id> and
// ODOM_<id> in, CMD_VEL_<id> out, through ControllerNode. The same object runs live
// (glint-controller) and offline (glint-replay --controllers).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include <glint/formation_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include "controller/controller_node.hpp"
#include "runtime/bus.hpp"

namespace glint::runtime {
class Process;
}

namespace glint::controller {

// The command-line options of glint-controller, bound to options.
void addControllerOptions(CLI::App& app, ControllerNodeOptions& options);
// The arguments that make glint-controller run with exactly these options.
std::vector<std::string> controllerArgs(const ControllerNodeOptions& options);

class ControllerProcess {
 public:
  // process (may be null): where the status detail and the degraded flag go.
  ControllerProcess(runtime::Bus& bus, int self_id, const ControllerNodeOptions& options,
                    runtime::Process* process = nullptr);

  const ControllerNode& node() const { return node_; }

 private:
  void onFormation(const glint::formation_t& msg, const std::string& channel);
  void handle(const std::string& channel, const std::vector<std::string>& refused,
              const std::vector<glint::velocity_cmd_t>& out);

  runtime::Bus& bus_;
  runtime::Process* process_;
  ControllerNode node_;
  std::string cmd_channel_;
  std::string last_reason_;
  bool warned_leader_ = false;
};

}  // namespace glint::controller
