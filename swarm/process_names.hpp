// The names glint-launch gives the processes it starts, and that kill schedules, fault plans,
// faults.json and restarts.json use: "glint-sim", and "glint-<kind>-<aircraft id>" for each
// aircraft's agent, estimator and controller.
#pragma once

#include <array>
#include <string>

namespace glint::swarm {

inline constexpr const char* kSimProcessName = "glint-sim";
inline constexpr std::array<const char*, 3> kAircraftProcessKinds{"agent", "estimator", "controller"};

inline std::string processName(const std::string& kind, int aircraft_id) {
  return "glint-" + kind + "-" + std::to_string(aircraft_id);
}

}  // namespace glint::swarm
