// glint-controller --id I [--leader]: velocity commands (CMD_VEL_<id>) from relative poses.
#include <glint/formation_t.hpp>
#include <glint/relative_poses_t.hpp>

#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

int main(int argc, char** argv) {
  bool leader = false;
  return glint::runtime::processMain(
      "glint-controller", argc, argv,
      [&](CLI::App& app) { app.add_flag("--leader", leader, "this aircraft is the formation leader"); },
      [&](Process& process) {
        process.bus().subscribe<glint::relative_poses_t>(
            glint::runtime::channel("REL_POSE", process.id()),
            [](const glint::relative_poses_t&, const std::string&) {}, 100);
        process.bus().subscribe<glint::formation_t>(
            "FORMATION", [](const glint::formation_t&, const std::string&) {}, 10);
      });
}
