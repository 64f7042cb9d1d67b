// The simulator behind emulated autopilots (sim/emulated_fleet.hpp), in one process: the World,
// one EmulatedAutopilot per aircraft, and a stand-in for each bridge that talks MAVLink frames to
// it. Velocity setpoints through the frames move the aircraft as the same commands given to the
// World directly do; without OFFBOARD they move nothing; the odometry comes out as the
// autopilot's telemetry on simulation time. The scenario's `autopilot:` section and the shipped
// mavlink scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "autopilot/frames.hpp"
#include "autopilot/mavlink_codec.hpp"
#include "sim/emulated_fleet.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

namespace ap = glint::autopilot;
namespace mav = glint::mavlink;
using glint::sim::EmulatedFleet;
using glint::sim::Scenario;
using glint::sim::World;

namespace {

const std::string kScenarioDir = std::string(GLINT_SOURCE_DIR) + "/config/scenarios/";
constexpr double kStepS = 0.002;          // glint-sim's integration step
constexpr int64_t kCommandPeriodUs = 50'000;  // the commands at 20 Hz (the bridge's setpoint rate)

Scenario mavlinkScenario() { return glint::sim::loadScenario(kScenarioDir + "mavlink.yaml"); }

// The commands the swarm's controllers might give: per aircraft a slow turn in its own frame L_i.
Eigen::Vector3d commandAt(int id, double t_s) {
  const double a = 0.3 * t_s + id;
  return {0.4 * std::cos(a), 0.4 * std::sin(a), 0.05 * std::sin(0.5 * t_s)};
}

// A bridge's frames to aircraft id's autopilot (sysid id + 1).
struct BridgeStandIn {
  mav::Encoder encoder{245, 191};
  std::vector<uint8_t> setpoint(int id, const Eigen::Vector3d& vel_L_mps) {
    const ap::Vec3 ned = ap::lToNed(ap::Vec3{vel_L_mps.x(), vel_L_mps.y(), vel_L_mps.z()});
    mav::SetPositionTargetLocalNed s;
    s.vx = static_cast<float>(ned[0]);
    s.vy = static_cast<float>(ned[1]);
    s.vz = static_cast<float>(ned[2]);
    s.type_mask = mav::position_target_mask::kVelocityAndYawRate;
    s.target_system = static_cast<uint8_t>(id + 1);
    s.target_component = 1;
    s.coordinate_frame = mav::mav_frame::kLocalNed;
    return encoder.encode(s);
  }
  std::vector<uint8_t> offboard(int id) {
    mav::CommandLong c;
    c.command = mav::mav_cmd::kDoSetMode;
    c.param1 = mav::mav_mode_flag::kCustomModeEnabled;
    c.param2 = ap::px4::kMainOffboard;
    c.target_system = static_cast<uint8_t>(id + 1);
    c.target_component = 1;
    return encoder.encode(c);
  }
};

struct Flight {
  std::vector<Eigen::Vector3d> start_m, end_m;  // world positions
  std::vector<Eigen::Vector3d> end_vel_mps;     // world
  std::vector<uint32_t> modes;
};

// Flies the scenario for duration_s: hover for the first second (the bridge streams zero
// setpoints and asks for OFFBOARD at 0.5 s unless ask_offboard is false), then commandAt at
// 20 Hz until stop_commands_s — through the frames (fleet) or directly (no fleet).
Flight fly(const Scenario& scenario, bool through_autopilots, bool ask_offboard, double duration_s,
        double stop_commands_s = 1e9) {
  World world(scenario, 0);
  std::optional<EmulatedFleet> fleet;
  if (through_autopilots) fleet.emplace(scenario, world.utime());
  BridgeStandIn bridge;
  const int n = world.numAgents();
  Flight run;
  for (int id = 0; id < n; ++id) run.start_m.push_back(world.truth(id).position_m);
  int64_t next_command_us = kCommandPeriodUs;
  while (world.timeSinceStart_s() < duration_s) {
    const auto events = world.step(kStepS);
    if (fleet) fleet->onStep(events, world.utime());
    const double t_s = world.timeSinceStart_s();
    if (world.utime() >= next_command_us) {
      next_command_us += kCommandPeriodUs;
      for (int id = 0; id < n && t_s < stop_commands_s; ++id) {
        const Eigen::Vector3d v = t_s < 1.0 ? Eigen::Vector3d::Zero() : commandAt(id, t_s);
        if (!fleet) {
          if (t_s >= 1.0) world.setVelocityCommand(id, v, world.utime());
          continue;
        }
        const auto f = bridge.setpoint(id, v);
        fleet->onBytes(id, f.data(), f.size(), world.utime());
        if (ask_offboard && world.utime() == 500'000) {
          const auto m = bridge.offboard(id);
          fleet->onBytes(id, m.data(), m.size(), world.utime());
        }
      }
    }
    if (fleet) fleet->applySetpoints(world);
  }
  for (int id = 0; id < n; ++id) {
    run.end_m.push_back(world.truth(id).position_m);
    run.end_vel_mps.push_back(world.truth(id).vel_mps);
    if (fleet) run.modes.push_back(fleet->autopilot(id).customMode());
  }
  return run;
}

}  // namespace

TEST(EmulatedFleet, SetpointsThroughFramesMoveTheAircraftAsDirectCommands) {
  const Scenario s = mavlinkScenario();
  const Flight direct = fly(s, /*through_autopilots=*/false, true, 6.0);
  const Flight bridged = fly(s, /*through_autopilots=*/true, true, 6.0);
  ASSERT_EQ(bridged.modes.size(), 5u);
  for (int id = 0; id < 5; ++id) {
    EXPECT_EQ(bridged.modes[id], ap::px4::kOffboard) << id;
    const double moved_m = (direct.end_m[id] - direct.start_m[id]).norm();
    EXPECT_GT(moved_m, 1.0) << id;  // the commands flew it somewhere
    // The same path within the setpoints' float rounding (1e-7 m/s over 5 s).
    EXPECT_LT((bridged.end_m[id] - direct.end_m[id]).norm(), 1e-5) << id << ": moved " << moved_m << " m";
  }
}

TEST(EmulatedFleet, WithoutOffboardTheSetpointsMoveNothing) {
  const Scenario s = mavlinkScenario();
  const Flight hover = fly(s, true, /*ask_offboard=*/false, 4.0);
  for (int id = 0; id < 5; ++id) {
    EXPECT_EQ(hover.modes[id], ap::px4::kPosition);
    // Gusts only (the hover loop holds against them): centimetres, not the commands' metre.
    EXPECT_LT((hover.end_m[id] - hover.start_m[id]).norm(), 0.2) << id;
  }
}

TEST(EmulatedFleet, OffboardLossHoldsTheAircraft) {
  const Scenario s = mavlinkScenario();
  // Commands stop at 3 s: after COM_OF_LOSS_T (1 s) every autopilot is in Hold.
  const Flight lost = fly(s, true, true, 5.0, /*stop_commands_s=*/3.0);
  const Flight flying = fly(s, true, true, 5.0);
  for (int id = 0; id < 5; ++id) {
    EXPECT_EQ(lost.modes[id], ap::px4::kHold) << id;
    EXPECT_EQ(flying.modes[id], ap::px4::kOffboard) << id;
    // Held: the gusts' wobble (up to ~0.12 m/s here), against the commands' 0.4 m/s.
    EXPECT_LT(lost.end_vel_mps[id].norm(), 0.2) << id;
    EXPECT_GT(flying.end_vel_mps[id].norm(), 0.3) << id;
  }
}

TEST(EmulatedFleet, OdometryComesOutAsTheAutopilotsTelemetry) {
  const Scenario s = mavlinkScenario();
  World world(s, 0);
  EmulatedFleet fleet(s, world.utime());
  std::vector<mav::Frame> frames;
  mav::Parser parser([&](const mav::Frame& f) { frames.push_back(f); });
  std::vector<glint::sim::OdometryEvent> odometry;
  for (int k = 0; k < 100; ++k) {
    const auto events = world.step(kStepS);
    for (const auto& o : events.odometry)
      if (o.id == 2) odometry.push_back(o);
    fleet.onStep(events, world.utime());
  }
  for (const auto& f : fleet.takeFrames(2)) parser.feed(f.data(), f.size());
  // 0.2 s at 50 Hz, the first at 28 ms (staggered by id): 9 samples, each DISTANCE_SENSOR +
  // ATTITUDE + LOCAL_POSITION_NED; one heartbeat group (HEARTBEAT, SYS_STATUS,
  // EXTENDED_SYS_STATE) from the first tick.
  ASSERT_EQ(odometry.size(), 9u);
  std::vector<mav::LocalPositionNed> positions;
  for (const auto& f : frames) {
    EXPECT_EQ(f.sysid, 3);  // aircraft 2
    if (f.msgid == mav::LocalPositionNed::kId) positions.push_back(f.as<mav::LocalPositionNed>());
  }
  EXPECT_EQ(frames.size(), 3u + 3u * odometry.size());
  ASSERT_EQ(positions.size(), odometry.size());
  for (std::size_t k = 0; k < odometry.size(); ++k) {
    EXPECT_EQ(positions[k].time_boot_ms, static_cast<uint32_t>(odometry[k].utime / 1000));  // simulation time
    const ap::Vec3 v = ap::nedToL(ap::Vec3{positions[k].vx, positions[k].vy, positions[k].vz});
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(v[a], odometry[k].vel_mps[a], 1e-6);
  }
  EXPECT_EQ(fleet.autopilot(2).config().sysid, 3);
  EXPECT_FALSE(fleet.onBytes(5, nullptr, 0, 0));  // no aircraft 5
}

TEST(EmulatedFleet, TheMavlinkScenarioIsFormationConvergeBehindAutopilots) {
  const Scenario m = mavlinkScenario();
  const Scenario f = glint::sim::loadScenario(kScenarioDir + "formation-converge.yaml");
  EXPECT_EQ(m.seed, 7u);
  ASSERT_EQ(m.numAgents(), f.numAgents());
  for (int id = 0; id < m.numAgents(); ++id) {
    EXPECT_EQ(m.agents[id].position_m, f.agents[id].position_m);
    EXPECT_EQ(m.agents[id].yaw_rad, f.agents[id].yaw_rad);
    EXPECT_EQ(m.formation_offsets_m[id], f.formation_offsets_m[id]);
  }
  EXPECT_EQ(m.duration_s, f.duration_s);
  EXPECT_EQ(m.noise.range_sigma_m, f.noise.range_sigma_m);
  EXPECT_EQ(m.noise.gust_sigma_mps2, f.noise.gust_sigma_mps2);
  EXPECT_EQ(m.dynamics.command_timeout_s, f.dynamics.command_timeout_s);
  EXPECT_FALSE(f.autopilot.enabled);
  EXPECT_TRUE(m.autopilot.enabled);
  EXPECT_EQ(m.autopilot.kind, "mavlink");
  EXPECT_EQ(m.autopilot.flavour, "px4");
  EXPECT_EQ(m.autopilot.base_port, 14560);
  EXPECT_EQ(m.autopilot.offboard_loss_s, 1.0);
  EXPECT_EQ(m.autopilot.address, "127.0.0.1");
  EXPECT_THROW(EmulatedFleet(f, 0), glint::sim::ScenarioError);
  // Resized, the section stays (and its ports are checked for the new count).
  EXPECT_TRUE(glint::sim::resizeScenario(m, 8).autopilot.enabled);
}

TEST(EmulatedFleet, TheAutopilotSectionIsChecked) {
  const std::string head =
      "leader_id: 0\nformation: {offsets_m: [[0,0,0],[1,0,0]]}\nagents: [{position_m: [0,0,1]}, {position_m: [1,0,1]}]\n";
  const auto error = [&](const std::string& section) {
    try {
      glint::sim::parseScenario(head + section, "ap.yaml");
    } catch (const glint::sim::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("autopilot: {kind: mavros}\n").find("autopilot.kind"), std::string::npos);
  EXPECT_NE(error("autopilot: {flavour: inav}\n").find("autopilot.flavour"), std::string::npos);
  EXPECT_NE(error("autopilot: {base_port: 80}\n").find("autopilot.base_port"), std::string::npos);
  EXPECT_NE(error("autopilot: {base_port: 65535}\n").find("base_port + 1 <= 65535"), std::string::npos);
  EXPECT_NE(error("autopilot: {base_port: 14560.5}\n").find("expected an integer"), std::string::npos);
  EXPECT_NE(error("autopilot: {offboard_loss_s: 0}\n").find("autopilot.offboard_loss_s"), std::string::npos);
  EXPECT_NE(error("autopilot: {offboard_loss_s: .nan}\n").find("finite"), std::string::npos);
  EXPECT_NE(error("autopilot: {address: localhost}\n").find("autopilot.address"), std::string::npos);
  EXPECT_NE(error("autopilot: {address: 10.0.0.256}\n").find("autopilot.address"), std::string::npos);
  EXPECT_NE(error("autopilot: {speed: 3}\n").find("unknown key"), std::string::npos);
  EXPECT_NE(error("autopilot: mavlink\n").find("expected a mapping"), std::string::npos);
  const Scenario ok = glint::sim::parseScenario(
      head + "autopilot: {flavour: ardupilot, base_port: 15000, offboard_loss_s: 0.5, address: 10.77.0.1}\n");
  EXPECT_TRUE(ok.autopilot.enabled);
  EXPECT_EQ(ok.autopilot.flavour, "ardupilot");
  EXPECT_EQ(ok.autopilot.base_port, 15000);
  EXPECT_EQ(ok.autopilot.address, "10.77.0.1");
  EXPECT_EQ(glint::sim::autopilotConfig(ok, 1, 0).kind, ap::AutopilotKind::kArdupilot);
  EXPECT_EQ(glint::sim::autopilotConfig(ok, 1, 0).offboard_loss_s, 0.5);
}
