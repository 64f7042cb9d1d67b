// glint-agent --id I: the onboard front end. Gathers the aircraft's odometry (ODOM_<id>) and the
// UWB ranges it takes part in (UWB_RANGE), and broadcasts its state (AGENT_STATE_<id>).
#include <glint/agent_state_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/uwb_range_t.hpp>

#include "lcmtypes/runtime/process.hpp"

using glint::runtime::Process;

int main(int argc, char** argv) {
  return glint::runtime::processMain("glint-agent", argc, argv, nullptr, [](Process& process) {
    const int id = process.id();
    process.bus().subscribe<glint::odometry_t>(
        glint::runtime::channel("ODOM", id), [](const glint::odometry_t&, const std::string&) {}, 200);
    process.bus().subscribe<glint::uwb_range_t>(
        "UWB_RANGE", [](const glint::uwb_range_t&, const std::string&) {}, 2000);
  });
}
