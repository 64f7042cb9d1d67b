// The names glint-launch gives the processes it starts, and that kill schedules, fault plans,
// faults.json and restarts.json use: "glint-sim", and "glint-<kind>-<aircraft id>" for each
// aircraft's agent, estimator and controller, and its MAVLink bridge (glint-mavlink) when the
// scenario puts the aircraft behind an autopilot.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace glint::swarm {

inline constexpr const char* kSimProcessName = "glint-sim";
inline constexpr std::array<const char*, 3> kAircraftProcessKinds{"agent", "estimator", "controller"};
inline constexpr const char* kBridgeProcessKind = "mavlink";  // glint-mavlink-<id>
// With a scenario's uwb device: the radio's driver (glint-uwb-<id>), started after the simulator
// (which opens the emulated radios' terminals).
inline constexpr const char* kUwbProcessKind = "uwb";

// Every aircraft's process kinds: agent, estimator, controller, with an autopilot its bridge, and
// with a uwb device its driver.
inline std::vector<std::string> aircraftProcessKinds(bool with_bridge, bool with_uwb = false) {
  std::vector<std::string> kinds(kAircraftProcessKinds.begin(), kAircraftProcessKinds.end());
  if (with_bridge) kinds.emplace_back(kBridgeProcessKind);
  if (with_uwb) kinds.emplace_back(kUwbProcessKind);
  return kinds;
}

inline std::string processName(const std::string& kind, int aircraft_id) {
  return "glint-" + kind + "-" + std::to_string(aircraft_id);
}

}  // namespace glint::swarm
