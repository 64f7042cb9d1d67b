// The bridge's rules (autopilot/bridge.hpp), each against a scripted autopilot written here with
// the codec: what the bridge sends, and when, on the test's own clock.
#include <gtest/gtest.h>

#include <cmath>

#include "autopilot/bridge.hpp"

namespace ap = glint::autopilot;
namespace mav = glint::mavlink;

namespace {

constexpr int64_t kMs = 1000;
constexpr int64_t kS = 1000 * kMs;

// A scripted autopilot: sysid 1, comp 1; what the bridge sent is decoded and kept.
class ScriptedAutopilot {
 public:
  explicit ScriptedAutopilot(ap::BridgeConfig config = {}) : bridge(std::move(config)) {}

  void heartbeat(uint32_t custom_mode, bool armed = true, uint8_t autopilot = mav::mav_autopilot::kPx4) {
    mav::Heartbeat hb;
    hb.type = mav::mav_type::kQuadrotor;
    hb.autopilot = autopilot;
    hb.base_mode = mav::mav_mode_flag::kCustomModeEnabled | (armed ? mav::mav_mode_flag::kSafetyArmed : 0);
    hb.custom_mode = custom_mode;
    hb.system_status = mav::mav_state::kActive;
    deliver(enc.encode(hb));
  }
  void ack(uint16_t command, uint8_t result) {
    mav::CommandAck a;
    a.command = command;
    a.result = result;
    deliver(enc.encode(a));
  }
  void attitude(float roll, float pitch, float yaw, float yawspeed = 0) {
    mav::Attitude a;
    a.time_boot_ms = static_cast<uint32_t>(now / kMs);
    a.roll = roll; a.pitch = pitch; a.yaw = yaw; a.yawspeed = yawspeed;
    deliver(enc.encode(a));
  }
  void distance(uint16_t cm) {
    mav::DistanceSensor d;
    d.time_boot_ms = static_cast<uint32_t>(now / kMs);
    d.min_distance = 5; d.max_distance = 4000; d.current_distance = cm;
    d.orientation = mav::mav_sensor_orientation::kPitch270;
    deliver(enc.encode(d));
  }
  void position(float x, float y, float z, float vx = 0, float vy = 0, float vz = 0) {
    mav::LocalPositionNed p;
    p.time_boot_ms = static_cast<uint32_t>(now / kMs);
    p.x = x; p.y = y; p.z = z; p.vx = vx; p.vy = vy; p.vz = vz;
    deliver(enc.encode(p));
  }
  void deliver(const std::vector<uint8_t>& f) { bridge.onBytes(f.data(), f.size(), now, now); collect(); }

  // Advances the clock in 10 ms ticks, with a HEARTBEAT every second while `beating`.
  void run(int64_t duration_us, bool beating = true) {
    const int64_t end = now + duration_us;
    while (now < end) {
      now += 10 * kMs;
      if (beating && now - last_beat >= kS) {
        heartbeat(mode, armed);
        last_beat = now;
      }
      bridge.tick(now);
      collect();
    }
  }
  void command(double vx, double vy, double vz, double yaw_rate = 0, bool hover = false) {
    ap::VelocityCommand c;
    c.vel_mps = {vx, vy, vz};
    c.yaw_rate_radps = yaw_rate;
    c.hover = hover;
    bridge.onCommand(c, now);
    collect();
  }
  // Commands at 10 Hz for a while (the controller alive).
  void commanding(int64_t duration_us, double vx = 0.5) {
    const int64_t end = now + duration_us;
    while (now < end) {
      command(vx, 0, 0);
      run(100 * kMs);
    }
  }

  void collect() {
    for (const auto& f : bridge.takeFrames()) parser.feed(f.data(), f.size());
    for (auto& s : bridge.takeOdometry()) odometry.push_back(s);
  }
  int countCommands(uint16_t command) const {
    int n = 0;
    for (const auto& c : commands) n += c.second.command == command;
    return n;
  }
  std::vector<std::pair<int64_t, mav::CommandLong>> modeRequests() const {
    std::vector<std::pair<int64_t, mav::CommandLong>> out;
    for (const auto& c : commands)
      if (c.second.command == mav::mav_cmd::kDoSetMode) out.push_back(c);
    return out;
  }

  ap::AutopilotBridge bridge;
  mav::Encoder enc{1, 1};
  int64_t now = 0, last_beat = -10 * kS;
  uint32_t mode = ap::px4::kPosition;
  bool armed = true;
  std::vector<std::pair<int64_t, mav::SetPositionTargetLocalNed>> setpoints;
  std::vector<std::pair<int64_t, mav::CommandLong>> commands;
  std::vector<ap::OdometrySample> odometry;
  mav::Parser parser{[this](const mav::Frame& f) {
    if (f.msgid == mav::SetPositionTargetLocalNed::kId) setpoints.emplace_back(now, f.as<mav::SetPositionTargetLocalNed>());
    if (f.msgid == mav::CommandLong::kId) commands.emplace_back(now, f.as<mav::CommandLong>());
  }};
};

ap::BridgeConfig ardupilotConfig() {
  ap::BridgeConfig c;
  c.autopilot = ap::AutopilotKind::kArdupilot;
  return c;
}

}  // namespace

TEST(Bridge, StreamsSetpointsAtTheConfiguredRateWithoutCommands) {
  ScriptedAutopilot v;
  v.run(1 * kS);  // the first heartbeat at 10 ms
  const auto before = v.setpoints.size();
  v.run(5 * kS);
  const double rate_hz = static_cast<double>(v.setpoints.size() - before) / 5.0;
  EXPECT_GE(rate_hz, 19.5);
  EXPECT_LE(rate_hz, 20.5);
  for (const auto& s : v.setpoints) {
    EXPECT_EQ(s.second.type_mask, mav::position_target_mask::kVelocityAndYawRate);
    EXPECT_EQ(s.second.coordinate_frame, mav::mav_frame::kLocalNed);
    EXPECT_EQ(s.second.vx, 0.0f);
    EXPECT_EQ(s.second.target_system, 1);
  }
  EXPECT_TRUE(v.modeRequests().empty());  // no controller, no offboard request
}

TEST(Bridge, NoSetpointsBeforeTheAutopilotIsHeard) {
  ScriptedAutopilot v;
  v.command(1, 0, 0);
  for (int k = 0; k < 100; ++k) { v.now += 10 * kMs; v.bridge.tick(v.now); v.collect(); }
  EXPECT_TRUE(v.setpoints.empty());
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kWaitingForAutopilot);
}

TEST(Bridge, OffboardRequestedOnlyAfterTheStreamRan) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  v.commanding(3 * kS);
  const auto requests = v.modeRequests();
  ASSERT_FALSE(requests.empty());
  const int64_t first_request_us = requests.front().first;
  int before = 0;
  for (const auto& s : v.setpoints) before += s.first < first_request_us;
  const int64_t stream_start = v.setpoints.front().first;
  EXPECT_GE(first_request_us - stream_start, 250 * kMs);
  EXPECT_GE(before, 5);  // ≥ 0.25 s at 20 Hz
  EXPECT_EQ(requests.front().second.param1, mav::mav_mode_flag::kCustomModeEnabled);
  EXPECT_EQ(requests.front().second.param2, 6.0f);  // PX4 main mode OFFBOARD
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kRequestingOffboard);
}

TEST(Bridge, EngagedOnlyWhenTheHeartbeatShowsOffboard) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  v.commanding(2 * kS);
  v.ack(mav::mav_cmd::kDoSetMode, mav::mav_result::kAccepted);
  EXPECT_EQ(v.bridge.lastAck(), "DO_SET_MODE:ACCEPTED");
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kRequestingOffboard);  // an ACK alone is not enough
  v.mode = ap::px4::kOffboard;
  v.heartbeat(v.mode);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kOffboard);
  EXPECT_EQ(v.bridge.modeName(), "OFFBOARD");
}

TEST(Bridge, RetriesARefusedRequestThenGivesUp) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  v.commanding(20 * kS);
  EXPECT_EQ(static_cast<int>(v.modeRequests().size()), 5);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kRefused);
}

TEST(Bridge, NeverArmsWithoutTheArmOption) {
  ScriptedAutopilot v;
  v.armed = false;
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.commanding(10 * kS);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kOffboard);
  EXPECT_EQ(v.countCommands(mav::mav_cmd::kComponentArmDisarm), 0);

  ap::BridgeConfig c;
  c.arm = true;
  ScriptedAutopilot w(c);
  w.armed = false;
  w.mode = ap::px4::kOffboard;
  w.run(20 * kMs);
  w.commanding(2 * kS);
  ASSERT_GE(w.countCommands(mav::mav_cmd::kComponentArmDisarm), 1);
  for (const auto& cmd : w.commands)
    if (cmd.second.command == mav::mav_cmd::kComponentArmDisarm) {
      EXPECT_EQ(cmd.second.param1, 1.0f);
    }
}

TEST(Bridge, StaleCommandGivesZeroVelocity) {
  ScriptedAutopilot v;
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.attitude(0, 0, 0);
  v.position(0, 0, -1);  // the fence needs a position
  v.commanding(1 * kS, 0.8);
  const int64_t last_command_us = v.now - 100 * kMs;
  v.run(1 * kS);
  for (const auto& s : v.setpoints) {
    if (s.first <= last_command_us + 500 * kMs) continue;
    EXPECT_EQ(s.second.vx, 0.0f) << "at " << s.first;
  }
  int moving = 0;
  for (const auto& s : v.setpoints) moving += s.second.vx > 0.7f;
  EXPECT_GE(moving, 15);  // while fresh, the command went out
}

TEST(Bridge, HoverIsZeroVelocity) {
  ScriptedAutopilot v;
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.command(1, 1, 1, 0.5, /*hover=*/true);
  ASSERT_FALSE(v.setpoints.empty());
  const auto& s = v.setpoints.back().second;
  EXPECT_EQ(s.vx, 0.0f); EXPECT_EQ(s.vy, 0.0f); EXPECT_EQ(s.vz, 0.0f); EXPECT_EQ(s.yaw_rate, 0.0f);
}

TEST(Bridge, HoldModeAfterCommandsStop) {
  ScriptedAutopilot v;
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.commanding(1 * kS);
  const int64_t last_command_us = v.now - 100 * kMs;
  v.run(3400 * kMs);  // one request (a retry would follow 1 s later)
  const auto requests = v.modeRequests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_GE(requests[0].first - last_command_us, 3 * kS);
  EXPECT_LE(requests[0].first - last_command_us, 3 * kS + 20 * kMs);
  EXPECT_EQ(requests[0].second.param2, 4.0f);  // AUTO
  EXPECT_EQ(requests[0].second.param3, 3.0f);  // LOITER
  v.mode = ap::px4::kHold;
  v.heartbeat(v.mode);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kHolding);
  // The bridge left offboard itself: commands back, it asks again.
  v.commanding(1 * kS);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kRequestingOffboard);
  EXPECT_EQ(v.modeRequests().back().second.param2, 6.0f);
}

TEST(Bridge, ArdupilotGuidedAndLoiter) {
  ScriptedAutopilot v(ardupilotConfig());
  v.mode = ap::ardupilot::kLoiter;
  v.run(20 * kMs);
  v.commanding(2 * kS);
  ASSERT_FALSE(v.modeRequests().empty());
  EXPECT_EQ(v.modeRequests().front().second.param2, 4.0f);  // GUIDED
  v.mode = ap::ardupilot::kGuided;
  v.heartbeat(v.mode, true, mav::mav_autopilot::kArdupilotMega);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kOffboard);
  EXPECT_EQ(v.bridge.modeName(), "GUIDED");
  v.run(4 * kS);
  EXPECT_EQ(v.modeRequests().back().second.param2, 5.0f);  // LOITER
}

TEST(Bridge, PilotTakingTheVehicleIsNeverOverruled) {
  ScriptedAutopilot v;
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.commanding(1 * kS);
  ASSERT_EQ(v.bridge.state(), ap::BridgeState::kOffboard);
  v.mode = ap::px4::kPosition;  // the pilot's switch
  v.heartbeat(v.mode);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kReleased);
  EXPECT_NE(v.bridge.notice().find("will not ask"), std::string::npos);
  const auto requests_before = v.modeRequests().size();
  v.commanding(10 * kS);  // the controller keeps commanding
  EXPECT_EQ(v.modeRequests().size(), requests_before);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kReleased);
  EXPECT_EQ(v.bridge.counts().releases, 1);
  // The pilot may hand it back.
  v.mode = ap::px4::kOffboard;
  v.heartbeat(v.mode);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kOffboard);
}

TEST(Bridge, FailsafeOutOfOffboardIsNeverOverruled) {
  ScriptedAutopilot v;
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.commanding(1 * kS);
  v.mode = ap::px4::customMode(ap::px4::kMainAuto, 5);  // the autopilot's own RTL failsafe
  v.heartbeat(v.mode);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kReleased);
  v.commanding(5 * kS);
  EXPECT_TRUE(v.modeRequests().empty());
}

TEST(Bridge, SpeedAndYawRateLimits) {
  ap::BridgeConfig c;
  c.max_speed_mps = 2.0;
  c.max_climb_mps = 0.5;
  c.max_yaw_rate_radps = 0.3;
  ScriptedAutopilot v(c);
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.attitude(0, 0, 0);
  v.position(0, 0, -2);
  v.command(6, 8, 3, -2.0);
  const auto& s = v.setpoints.back().second;
  EXPECT_NEAR(std::hypot(s.vx, s.vy), 2.0, 1e-5);
  EXPECT_NEAR(s.vx, 1.2, 1e-5);    // direction kept: (6, 8) / 10 * 2
  EXPECT_NEAR(s.vy, -1.6, 1e-5);   // L_i y (west) = -east
  EXPECT_NEAR(s.vz, -0.5, 1e-6);   // up 0.5 = NED down -0.5
  EXPECT_NEAR(s.yaw_rate, 0.3, 1e-6);  // L_i -0.3 rad/s (clockwise from above) = NED +0.3
  EXPECT_GE(v.bridge.counts().setpoints_limited, 1);
}

TEST(Bridge, GeofenceStopsMotionOutwardAndNothingMovesWithoutAPosition) {
  ap::BridgeConfig c;
  c.geofence.min_m = {-5, -5, 0};
  c.geofence.max_m = {5, 5, 3};
  ScriptedAutopilot v(c);
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.command(1, 0, 0);  // no position yet
  EXPECT_EQ(v.setpoints.back().second.vx, 0.0f);
  v.position(5.2f, 0, -1);  // north of the box's +x face (L_i x = north)
  v.command(1, 0.5, 0);
  EXPECT_EQ(v.setpoints.back().second.vx, 0.0f);
  EXPECT_NEAR(v.setpoints.back().second.vy, -0.5, 1e-6);  // along the face: allowed
  v.command(-1, 0, 0);
  EXPECT_NEAR(v.setpoints.back().second.vx, -1.0, 1e-6);  // back in: allowed
  v.position(4.5f, 0, -1);  // 0.5 m inside: towards the face at most 0.5 m/s
  v.command(2, 0, 0);
  EXPECT_NEAR(v.setpoints.back().second.vx, 0.5, 1e-5);
  v.position(0, 0, -2.9f);  // 0.1 m under the ceiling (z_L = 2.9)
  v.command(0, 0, 1);
  EXPECT_NEAR(v.setpoints.back().second.vz, -0.1, 1e-5);
  EXPECT_GE(v.bridge.counts().setpoints_fenced, 4);
}

TEST(Bridge, AutopilotSilentMeansNoOdometryAndLost) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  v.attitude(0, 0, 0);
  v.position(0, 0, -1);
  EXPECT_EQ(v.odometry.size(), 1u);
  v.run(1600 * kMs, /*beating=*/false);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kLost);
  EXPECT_EQ(v.bridge.counts().autopilot_lost, 1);
  v.attitude(0, 0, 0);
  v.position(0, 0, -1);
  EXPECT_EQ(v.odometry.size(), 1u);  // telemetry without a heartbeat is not published
  v.heartbeat(v.mode);
  v.now += 20 * kMs;
  v.attitude(0, 0, 0);
  v.position(0, 0, -1);
  EXPECT_EQ(v.odometry.size(), 2u);
  EXPECT_NE(v.bridge.state(), ap::BridgeState::kLost);
}

TEST(Bridge, LostWhileInOffboardAndBackInAnotherModeIsReleased) {
  ScriptedAutopilot v;
  v.mode = ap::px4::kOffboard;
  v.run(20 * kMs);
  v.commanding(1 * kS);
  v.run(2 * kS, false);
  ASSERT_EQ(v.bridge.state(), ap::BridgeState::kLost);
  v.mode = ap::px4::kPosition;
  v.heartbeat(v.mode);
  EXPECT_EQ(v.bridge.state(), ap::BridgeState::kReleased);
  v.commanding(3 * kS);
  EXPECT_TRUE(v.modeRequests().empty());
}

TEST(Bridge, TelemetryConvertedToGlintFrames) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  v.distance(200);  // 2.00 m along the body's down axis
  v.attitude(0.1f, 0.2f, 1.0f, 0.3f);
  v.position(1, 2, -1.5f, 0.5f, -0.25f, 0.1f);
  ASSERT_EQ(v.odometry.size(), 1u);
  const auto& o = v.odometry[0];
  EXPECT_NEAR(o.vel_mps[0], 0.5, 1e-6);
  EXPECT_NEAR(o.vel_mps[1], 0.25, 1e-6);   // east -0.25 = west +0.25
  EXPECT_NEAR(o.vel_mps[2], -0.1, 1e-6);   // down +0.1 = up -0.1
  EXPECT_NEAR(o.roll_rad, 0.1, 1e-6);
  EXPECT_NEAR(o.pitch_rad, -0.2, 1e-6);    // MAVLink nose up > 0, glint nose down > 0
  EXPECT_NEAR(o.yaw_rad, -1.0, 1e-6);
  EXPECT_NEAR(o.yaw_rate_radps, -0.3 * std::cos(0.1) / std::cos(0.2), 1e-6);
  EXPECT_NEAR(o.height_m, 2.0 * std::cos(0.1) * std::cos(0.2), 1e-6);
  EXPECT_TRUE(o.height_from_range);
  EXPECT_EQ(o.utime, v.now);  // host clock, no latency in the test: receive time
  // Without a range reading: −z of the local position.
  v.now += 20 * kMs;
  v.distance(0);
  v.attitude(0, 0, 0);
  v.position(0, 0, -1.5f);
  ASSERT_EQ(v.odometry.size(), 2u);
  EXPECT_NEAR(v.odometry[1].height_m, 1.5, 1e-6);
  EXPECT_FALSE(v.odometry[1].height_from_range);
}

TEST(Bridge, ValuesBeyondPhysicalBoundsAreRefused) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  v.attitude(0, 0, 0);
  v.now += 20 * kMs;
  v.position(0, 0, -1, 1e6f, 0, 0);
  v.now += 20 * kMs;
  v.position(0, 0, -1, std::nanf(""), 0, 0);
  v.now += 20 * kMs;
  v.attitude(5.0f, 0, 0);  // roll beyond pi: refused, the last good attitude stays
  v.now += 20 * kMs;
  v.position(0, 0, -2e6f);
  EXPECT_TRUE(v.odometry.empty());
  EXPECT_EQ(v.bridge.telemetryCounts().out_of_bounds, 4);
  v.now += 20 * kMs;
  v.position(0, 0, -1);
  EXPECT_EQ(v.odometry.size(), 1u);
}

TEST(Bridge, PositionWithoutAttitudeIsNotPublished) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  v.position(0, 0, -1);
  EXPECT_TRUE(v.odometry.empty());
  EXPECT_EQ(v.bridge.telemetryCounts().no_attitude, 1);
}

TEST(Bridge, OnlyTheAutopilotsOwnSystemIsRead) {
  ScriptedAutopilot v;
  v.run(20 * kMs);
  mav::Encoder other(9, 1);
  mav::Attitude a;
  const auto fa = other.encode(a);
  mav::LocalPositionNed p;
  p.time_boot_ms = 50;
  const auto fp = other.encode(p);
  v.deliver(fa);
  v.deliver(fp);
  EXPECT_TRUE(v.odometry.empty());
}

TEST(ClockMapper, DeviceClockWithOffset) {
  ap::ClockMapperParams p;
  p.mode = ap::ClockMode::kDevice;
  p.device_offset_us = 500;
  ap::ClockMapper m(p);
  EXPECT_EQ(*m.map(1000, 0), 1500);
  EXPECT_FALSE(m.map(1000, 0).has_value());  // did not advance
  EXPECT_EQ(*m.map(2000, 0), 2500);
  EXPECT_EQ(m.refused(), 1);
}

TEST(ClockMapper, HostClockTakesTheLowestLatencyAndFollowsDrift) {
  ap::ClockMapperParams p;
  p.mode = ap::ClockMode::kHost;
  p.window_s = 2.0;
  ap::ClockMapper m(p);
  const int64_t host0 = 1'700'000'000'000'000;
  // Device clock runs 100 ppm fast; latencies 1..9 ms, 1 ms every tenth sample.
  double worst_us = 0;
  for (int k = 0; k < 2000; ++k) {
    const int64_t device_us = 20'000 * k;
    const int64_t true_host = host0 + static_cast<int64_t>(std::llround(device_us / 1.0001));
    const int64_t latency_us = 1000 + (k % 10 == 0 ? 0 : 1000 * (k % 9));
    const auto mapped = m.map(device_us, true_host + latency_us);
    ASSERT_TRUE(mapped.has_value());
    if (k > 200) worst_us = std::max(worst_us, std::fabs(static_cast<double>(*mapped - true_host)));
  }
  // The minimum latency (1 ms) plus the drift over one window (2 s * 100 ppm = 200 us).
  EXPECT_LT(worst_us, 1250.0);
  EXPECT_GT(worst_us, 900.0);
}

TEST(ClockMapper, RebootStartsAfresh) {
  ap::ClockMapperParams p;
  p.mode = ap::ClockMode::kDevice;
  ap::ClockMapper m(p);
  EXPECT_TRUE(m.map(100 * kS, 0).has_value());
  EXPECT_FALSE(m.map(100 * kS - 500 * kMs, 0).has_value());  // late, not a reboot
  EXPECT_EQ(*m.map(2 * kS, 0), 2 * kS);                       // a reboot
  EXPECT_EQ(m.resets(), 1);
}

TEST(ClockMapper, WrappingMillisecondCounter) {
  ap::WrapUnwrapper u;
  EXPECT_EQ(u.unwrap(0xFFFFFF00u), 0xFFFFFF00ull);
  EXPECT_EQ(u.unwrap(0x00000010u), 0x100000010ull);
  EXPECT_EQ(u.unwrap(0xFFFFFFF0u), 0xFFFFFFF0ull);  // a late sample from before the wrap
  EXPECT_EQ(u.unwrap(0x00000020u), 0x100000020ull);
}
