// The simulated aircraft behind emulated autopilots (a scenario's `autopilot:`): each aircraft's
// odometry goes to its EmulatedAutopilot (autopilot/emulated_autopilot.hpp) as the vehicle's own
// state, instead of ODOM_<i>, and the setpoints the autopilot flies become the world's velocity
// commands, instead of CMD_VEL_<i>. No sockets here: glint-sim moves the bytes (one UDP port per
// aircraft), tests move them by hand. Frames: the samples and setpoints are in L_i on this side;
// MAVLink's NED/FRD stays inside the autopilot.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "autopilot/emulated_autopilot.hpp"
#include "sim/events.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

namespace glint::sim {

// The vehicle's own state an autopilot sees, from the simulator's odometry (both in L_i).
autopilot::VehicleSample vehicleSample(const OdometryEvent& o);

// Aircraft id's autopilot: sysid id + 1, the scenario's flavour and offboard-loss time, armed and
// flying (the pilot took off), booted at boot_utime (its time_boot_ms is simulation time).
autopilot::EmulatedAutopilotConfig autopilotConfig(const Scenario& scenario, int id, int64_t boot_utime);

class EmulatedFleet {
 public:
  // One autopilot per aircraft; throws ScenarioError when the scenario has no autopilot.
  EmulatedFleet(const Scenario& scenario, int64_t boot_utime);

  int size() const { return static_cast<int>(autopilots_.size()); }
  autopilot::EmulatedAutopilot& autopilot(int id) { return *autopilots_.at(static_cast<std::size_t>(id)); }
  const autopilot::EmulatedAutopilot& autopilot(int id) const { return *autopilots_.at(static_cast<std::size_t>(id)); }

  // One world step: its odometry as each aircraft's samples (at their own times), then every
  // autopilot's periodic work at now_utime.
  void onStep(const StepEvents& events, int64_t now_utime);
  // Bytes from aircraft id's link (an unknown id is ignored: false).
  bool onBytes(int id, const uint8_t* data, std::size_t length, int64_t now_utime);
  // The setpoints the autopilots took since the last call, given to the world as commands from
  // its time now (a hold: zero velocity; the world holds every heading, so yaw rates are not
  // flown). Returns how many were given.
  int applySetpoints(World& world);
  // The frames aircraft id's autopilot queued, in order.
  std::vector<std::vector<uint8_t>> takeFrames(int id) { return autopilot(id).takeFrames(); }

 private:
  std::vector<std::unique_ptr<autopilot::EmulatedAutopilot>> autopilots_;
};

}  // namespace glint::sim
