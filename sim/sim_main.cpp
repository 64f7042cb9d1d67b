// glint-sim: the simulated world (truth, UWB ranges, odometry); applies CMD_VEL_<id>.
#include <glint/velocity_cmd_t.hpp>

#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

int main(int argc, char** argv) {
  return glint::runtime::processMain(
      "glint-sim", argc, argv, nullptr,
      [](Process& process) {
        process.bus().subscribe<glint::velocity_cmd_t>(
            "CMD_VEL_[0-9]+", [](const glint::velocity_cmd_t&, const std::string&) {}, 1000);
      },
      /*with_id=*/false);
}
