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

// Every aircraft's process kinds: agent, estimator, controller, and with an autopilot its bridge.
inline std::vector<std::string> aircraftProcessKinds(bool with_bridge) {
  std::vector<std::string> kinds(kAircraftProcessKinds.begin(), kAircraftProcessKinds.end());
  if (with_bridge) kinds.emplace_back(kBridgeProcessKind);
  return kinds;
}

inline std::string processName(const std::string& kind, int aircraft_id) {
  return "glint-" + kind + "-" + std::to_string(aircraft_id);
}

}  // namespace glint::swarm
