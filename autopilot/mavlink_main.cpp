// glint-mavlink: the bridge between one aircraft's autopilot (PX4 or ArduPilot, MAVLink 2) and
// glint. Publishes ODOM_<I> from the autopilot's telemetry, streams CMD_VEL_<I> to it as
// velocity setpoints, and reports the link on STATUS_MAVLINK_<I> (autopilot/bridge.hpp: the rules).
#include "autopilot/bridge_process.hpp"

int main(int argc, char** argv) {
  glint::autopilot::BridgeSettings settings;
  std::unique_ptr<glint::autopilot::BridgeProcess> bridge;
  return glint::runtime::processMain(
      "glint-mavlink", argc, argv, [&](CLI::App& app) { glint::autopilot::addBridgeOptions(app, settings); },
      [&](glint::runtime::Process& process) {
        bridge = std::make_unique<glint::autopilot::BridgeProcess>(process, settings);
      });
}
