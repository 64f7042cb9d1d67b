#include "sim/emulated_fleet.hpp"

namespace glint::sim {

autopilot::VehicleSample vehicleSample(const OdometryEvent& o) {
  autopilot::VehicleSample s;
  s.vel_L_mps = {o.vel_mps.x(), o.vel_mps.y(), o.vel_mps.z()};
  s.height_m = o.height_m;
  s.roll_rad = o.roll_rad;
  s.pitch_rad = o.pitch_rad;
  s.yaw_rad = o.yaw_rad;
  s.yaw_rate_radps = o.yaw_rate_radps;
  return s;
}

autopilot::EmulatedAutopilotConfig autopilotConfig(const Scenario& scenario, int id, int64_t boot_utime) {
  autopilot::EmulatedAutopilotConfig c;
  c.sysid = static_cast<uint8_t>(id + 1);  // ids 0..63 (kMaxAgents): sysids 1..64
  c.compid = 1;
  c.kind = scenario.autopilot.flavour == "ardupilot" ? autopilot::AutopilotKind::kArdupilot
                                                     : autopilot::AutopilotKind::kPx4;
  c.armed = true;
  c.offboard_loss_s = scenario.autopilot.offboard_loss_s;
  c.boot_utime = boot_utime;
  return c;
}

EmulatedFleet::EmulatedFleet(const Scenario& scenario, int64_t boot_utime) {
  if (!scenario.autopilot.enabled) throw ScenarioError(scenario.name + ": autopilot: the scenario has none");
  for (int id = 0; id < scenario.numAgents(); ++id)
    autopilots_.push_back(std::make_unique<autopilot::EmulatedAutopilot>(autopilotConfig(scenario, id, boot_utime)));
}

void EmulatedFleet::onStep(const StepEvents& events, int64_t now_utime) {
  for (const auto& o : events.odometry)
    if (o.id >= 0 && o.id < size()) autopilot(o.id).onSample(vehicleSample(o), o.utime);
  for (auto& a : autopilots_) a->tick(now_utime);
}

bool EmulatedFleet::onBytes(int id, const uint8_t* data, std::size_t length, int64_t now_utime) {
  if (id < 0 || id >= size()) return false;
  autopilot(id).onBytes(data, length, now_utime);
  return true;
}

int EmulatedFleet::applySetpoints(World& world) {
  int given = 0;
  for (int id = 0; id < size(); ++id) {
    const auto sp = autopilot(id).takeAppliedSetpoint();
    if (!sp) continue;
    const Eigen::Vector3d vel_L_mps =
        sp->hold ? Eigen::Vector3d::Zero() : Eigen::Vector3d(sp->vel_L_mps[0], sp->vel_L_mps[1], sp->vel_L_mps[2]);
    if (world.setVelocityCommand(id, vel_L_mps, world.utime())) ++given;
  }
  return given;
}

}  // namespace glint::sim
