// The emulated autopilot (autopilot/emulated_autopilot.hpp) against the rules it keeps, each on
// numbers: OFFBOARD refused before the setpoint stream and accepted after it, setpoints flown only
// in OFFBOARD/GUIDED and armed, the offboard-loss failsafe to Hold after COM_OF_LOSS_T, the
// ArduPilot flavour, the acknowledgements, and its telemetry back through frames.hpp (and through
// the bridge's own telemetry assembler) to the vehicle's state within float precision / 1 cm.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "autopilot/emulated_autopilot.hpp"
#include "autopilot/telemetry.hpp"

namespace ap = glint::autopilot;
namespace mav = glint::mavlink;

namespace {

constexpr int64_t kS = 1'000'000;  // µs per s
constexpr uint8_t kSysid = 3;      // aircraft 2

// The companion computer's side: frames to the autopilot, and what comes back.
struct Companion {
  mav::Encoder encoder{245, 191};
  std::vector<mav::Frame> received;
  mav::Parser parser{[this](const mav::Frame& f) { received.push_back(f); }};

  void send(ap::EmulatedAutopilot& a, const std::vector<uint8_t>& frame, int64_t t) { a.onBytes(frame.data(), frame.size(), t); }

  void setMode(ap::EmulatedAutopilot& a, float p2, float p3, int64_t t, uint8_t target = kSysid) {
    mav::CommandLong c;
    c.command = mav::mav_cmd::kDoSetMode;
    c.param1 = mav::mav_mode_flag::kCustomModeEnabled;
    c.param2 = p2;
    c.param3 = p3;
    c.target_system = target;
    c.target_component = 1;
    send(a, encoder.encode(c), t);
  }
  void command(ap::EmulatedAutopilot& a, uint16_t command, float p1, float p2, int64_t t) {
    mav::CommandLong c;
    c.command = command;
    c.param1 = p1;
    c.param2 = p2;
    c.target_system = kSysid;
    c.target_component = 1;
    send(a, encoder.encode(c), t);
  }
  // A velocity + yaw-rate setpoint in NED, as the bridge sends it.
  void setpoint(ap::EmulatedAutopilot& a, const ap::Vec3& vel_ned, float yaw_rate_ned, int64_t t,
                uint8_t target = kSysid, uint8_t frame = mav::mav_frame::kLocalNed,
                uint16_t mask = mav::position_target_mask::kVelocityAndYawRate) {
    mav::SetPositionTargetLocalNed s;
    s.vx = static_cast<float>(vel_ned[0]);
    s.vy = static_cast<float>(vel_ned[1]);
    s.vz = static_cast<float>(vel_ned[2]);
    s.yaw_rate = yaw_rate_ned;
    s.type_mask = mask;
    s.target_system = target;
    s.target_component = 1;
    s.coordinate_frame = frame;
    send(a, encoder.encode(s), t);
  }
  // Everything the autopilot queued, parsed; returns the new frames.
  std::vector<mav::Frame> drain(ap::EmulatedAutopilot& a) {
    const std::size_t before = received.size();
    for (const auto& f : a.takeFrames()) parser.feed(f.data(), f.size());
    return {received.begin() + static_cast<long>(before), received.end()};
  }
};

template <class Msg> std::vector<Msg> only(const std::vector<mav::Frame>& frames) {
  std::vector<Msg> out;
  for (const auto& f : frames)
    if (f.msgid == Msg::kId) out.push_back(f.as<Msg>());
  return out;
}

ap::EmulatedAutopilotConfig px4Config() {
  ap::EmulatedAutopilotConfig c;
  c.sysid = kSysid;
  c.kind = ap::AutopilotKind::kPx4;
  return c;
}

ap::EmulatedAutopilotConfig ardupilotConfig() {
  ap::EmulatedAutopilotConfig c = px4Config();
  c.kind = ap::AutopilotKind::kArdupilot;
  return c;
}

// Setpoints at rate_hz over [t0, t1): returns the time of the last.
int64_t stream(Companion& g, ap::EmulatedAutopilot& a, int64_t t0, int64_t t1, double rate_hz, const ap::Vec3& v = {0.5, 0.2, -0.1}) {
  const auto period = static_cast<int64_t>(1e6 / rate_hz);
  int64_t last = t0;
  for (int64_t t = t0; t < t1; t += period) {
    g.setpoint(a, v, 0.3f, t);
    last = t;
  }
  return last;
}

}  // namespace

TEST(EmulatedAutopilot, RefusesOffboardBeforeTheSetpointStreamAndAcceptsAfter) {
  ap::EmulatedAutopilot a(px4Config());
  Companion g;
  EXPECT_EQ(a.customMode(), ap::px4::kPosition);
  // No setpoint yet: TEMPORARILY_REJECTED and a STATUSTEXT, the mode unchanged.
  g.setMode(a, ap::px4::kMainOffboard, 0, 1 * kS);
  auto frames = g.drain(a);
  auto acks = only<mav::CommandAck>(frames);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].command, mav::mav_cmd::kDoSetMode);
  EXPECT_EQ(acks[0].result, mav::mav_result::kTemporarilyRejected);
  EXPECT_EQ(acks[0].target_system, 245);
  EXPECT_EQ(acks[0].target_component, 191);
  ASSERT_EQ(only<mav::StatusText>(frames).size(), 1u);
  EXPECT_NE(only<mav::StatusText>(frames)[0].textView().find("Offboard"), std::string_view::npos);
  EXPECT_EQ(a.customMode(), ap::px4::kPosition);
  EXPECT_EQ(a.counters().mode_switches_refused, 1u);

  // Two setpoints in the last second: below 2 Hz, still refused.
  g.setpoint(a, {0.1, 0, 0}, 0, 2 * kS);
  g.setpoint(a, {0.1, 0, 0}, 0, 2 * kS + 400'000);
  g.setMode(a, ap::px4::kMainOffboard, 0, 2 * kS + 450'000);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kTemporarilyRejected);
  // A third, but the stream stopped 0.6 s ago: refused.
  g.setpoint(a, {0.1, 0, 0}, 0, 2 * kS + 800'000);
  g.setMode(a, ap::px4::kMainOffboard, 0, 3 * kS + 400'000);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kTemporarilyRejected);
  EXPECT_EQ(a.counters().mode_switches_refused, 3u);

  // 10 Hz for 0.3 s (3 setpoints, the last 0.1 s ago): accepted.
  const int64_t last = stream(g, a, 5 * kS, 5 * kS + 300'000, 10.0);
  g.setMode(a, ap::px4::kMainOffboard, 0, last + 100'000);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kAccepted);
  EXPECT_EQ(a.customMode(), ap::px4::kOffboard);
  EXPECT_EQ(a.counters().mode_switches_refused, 3u);
  // The HEARTBEAT says so: custom mode OFFBOARD (6 << 16), custom-mode flag and armed.
  a.tick(last + 200'000);
  const auto hb = only<mav::Heartbeat>(g.drain(a));
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(hb[0].custom_mode, 6u << 16);
  EXPECT_EQ(hb[0].base_mode, mav::mav_mode_flag::kCustomModeEnabled | mav::mav_mode_flag::kSafetyArmed);
  EXPECT_EQ(hb[0].autopilot, mav::mav_autopilot::kPx4);
  EXPECT_EQ(hb[0].type, mav::mav_type::kQuadrotor);
  EXPECT_EQ(hb[0].system_status, mav::mav_state::kActive);
}

TEST(EmulatedAutopilot, FliesSetpointsOnlyInOffboardAndArmed) {
  ap::EmulatedAutopilot a(px4Config());
  Companion g;
  // Position mode: received (they feed the stream check), not flown.
  const int64_t last = stream(g, a, 1 * kS, 2 * kS, 20.0);
  EXPECT_EQ(a.counters().setpoints_received, 20u);
  EXPECT_EQ(a.counters().setpoints_applied, 0u);
  EXPECT_FALSE(a.takeAppliedSetpoint());
  g.setMode(a, ap::px4::kMainOffboard, 0, last + 10'000);
  ASSERT_EQ(a.customMode(), ap::px4::kOffboard);
  g.drain(a);

  // OFFBOARD and armed: flown, converted NED -> L_i (x_L = x_N, y_L = -y_E, z_L = -z_D).
  g.setpoint(a, {0.5, 0.2, -0.1}, 0.3f, last + 50'000);
  g.setpoint(a, {0.7, -0.4, 0.25}, -0.2f, last + 100'000);
  auto sp = a.takeAppliedSetpoint();
  ASSERT_TRUE(sp);
  EXPECT_FALSE(sp->hold);
  EXPECT_EQ(sp->utime, last + 100'000);  // the newest
  EXPECT_NEAR(sp->vel_L_mps[0], 0.7, 1e-6);
  EXPECT_NEAR(sp->vel_L_mps[1], 0.4, 1e-6);
  EXPECT_NEAR(sp->vel_L_mps[2], -0.25, 1e-6);
  EXPECT_NEAR(sp->yaw_rate_L_radps, 0.2, 1e-6);
  EXPECT_FALSE(a.takeAppliedSetpoint());  // once
  EXPECT_EQ(a.counters().setpoints_applied, 2u);

  // Not for it, not LOCAL_NED, not a velocity setpoint: ignored, not even counted for the stream.
  g.setpoint(a, {1, 0, 0}, 0, last + 150'000, /*target=*/kSysid + 1);
  g.setpoint(a, {1, 0, 0}, 0, last + 160'000, kSysid, mav::mav_frame::kBodyFrd);
  g.setpoint(a, {1, 0, 0}, 0, last + 170'000, kSysid, mav::mav_frame::kLocalNed,
             mav::position_target_mask::kIgnoreVx | mav::position_target_mask::kIgnoreVy |
                 mav::position_target_mask::kIgnoreVz);  // a position setpoint
  g.setpoint(a, {NAN, 0, 0}, 0, last + 180'000);
  EXPECT_EQ(a.counters().setpoints_ignored, 4u);
  EXPECT_EQ(a.counters().setpoints_applied, 2u);
  EXPECT_FALSE(a.takeAppliedSetpoint());

  // Disarmed (forced: it flies): it stops following (a hold), and later setpoints are not flown.
  g.command(a, mav::mav_cmd::kComponentArmDisarm, 0.0f, 0.0f, last + 200'000);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kDenied);  // in the air, not forced
  EXPECT_TRUE(a.armed());
  g.command(a, mav::mav_cmd::kComponentArmDisarm, 0.0f, 21196.0f, last + 210'000);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kAccepted);
  EXPECT_FALSE(a.armed());
  sp = a.takeAppliedSetpoint();
  ASSERT_TRUE(sp);
  EXPECT_TRUE(sp->hold);
  EXPECT_EQ(sp->vel_L_mps, (ap::Vec3{0, 0, 0}));
  g.setpoint(a, {0.5, 0, 0}, 0, last + 250'000);
  EXPECT_FALSE(a.takeAppliedSetpoint());
  EXPECT_EQ(a.counters().setpoints_applied, 2u);
  // Armed again: flown again.
  g.command(a, mav::mav_cmd::kComponentArmDisarm, 1.0f, 0.0f, last + 300'000);
  EXPECT_TRUE(a.armed());
  g.setpoint(a, {0.5, 0, 0}, 0, last + 350'000);
  ASSERT_TRUE(a.takeAppliedSetpoint());
  EXPECT_EQ(a.counters().setpoints_applied, 3u);

  // The pilot switches to Position: it holds and flies no more setpoints.
  a.pilotSetMode(ap::px4::kPosition);
  sp = a.takeAppliedSetpoint();
  ASSERT_TRUE(sp);
  EXPECT_TRUE(sp->hold);
  g.setpoint(a, {0.5, 0, 0}, 0, last + 400'000);
  EXPECT_FALSE(a.takeAppliedSetpoint());
}

TEST(EmulatedAutopilot, OffboardLossSwitchesToHoldAfterTheTimeout) {
  ap::EmulatedAutopilot a(px4Config());
  Companion g;
  const int64_t streamed = stream(g, a, 1 * kS, 2 * kS, 10.0);
  g.setMode(a, ap::px4::kMainOffboard, 0, streamed + 50'000);
  ASSERT_EQ(a.customMode(), ap::px4::kOffboard);
  const int64_t last = streamed + 100'000;  // one setpoint flown in OFFBOARD, then none
  g.setpoint(a, {0.5, 0, 0}, 0, last);
  ASSERT_TRUE(a.takeAppliedSetpoint());
  g.drain(a);
  // Ticks every 10 ms after the last setpoint: OFFBOARD for 1.0 s, then Hold (AUTO.LOITER).
  int64_t switched = -1;
  for (int64_t t = last + 10'000; t <= last + 2 * kS; t += 10'000) {
    a.tick(t);
    if (switched < 0 && a.customMode() != ap::px4::kOffboard) switched = t;
  }
  EXPECT_EQ(switched, last + 1'010'000);  // the first tick past COM_OF_LOSS_T = 1.0 s
  EXPECT_EQ(a.customMode(), ap::px4::kHold);
  EXPECT_EQ(ap::px4::mainMode(a.customMode()), ap::px4::kMainAuto);
  EXPECT_EQ(ap::px4::subMode(a.customMode()), ap::px4::kSubAutoLoiter);
  EXPECT_EQ(a.counters().failsafes, 1u);
  const auto frames = g.drain(a);
  const auto texts = only<mav::StatusText>(frames);
  ASSERT_EQ(texts.size(), 1u);
  EXPECT_NE(texts[0].textView().find("Hold"), std::string_view::npos);
  EXPECT_EQ(texts[0].severity, mav::mav_severity::kWarning);
  // The last heartbeat shows Hold; the vehicle holds (zero velocity).
  EXPECT_EQ(only<mav::Heartbeat>(frames).back().custom_mode, ap::px4::kHold);
  const auto sp = a.takeAppliedSetpoint();
  ASSERT_TRUE(sp);
  EXPECT_TRUE(sp->hold);
  EXPECT_EQ(sp->utime, last + 1'010'000);
  // Setpoints in Hold are not flown.
  g.setpoint(a, {0.5, 0, 0}, 0, last + 2'100'000);
  EXPECT_FALSE(a.takeAppliedSetpoint());

  // COM_OF_LOSS_T = 2.5 s: Hold 2.5 s after the last setpoint.
  auto c = px4Config();
  c.offboard_loss_s = 2.5;
  ap::EmulatedAutopilot b(c);
  const int64_t last_b = stream(g, b, 1 * kS, 2 * kS, 10.0);
  g.setMode(b, ap::px4::kMainOffboard, 0, last_b + 50'000);
  b.tick(last_b + 2'500'000);
  EXPECT_EQ(b.customMode(), ap::px4::kOffboard);
  b.tick(last_b + 2'500'001);
  EXPECT_EQ(b.customMode(), ap::px4::kHold);
}

TEST(EmulatedAutopilot, ArdupilotGuidedAnyTimeAndZeroVelocityAfterThreeSeconds) {
  ap::EmulatedAutopilot a(ardupilotConfig());
  Companion g;
  EXPECT_EQ(a.customMode(), ap::ardupilot::kLoiter);
  a.tick(0);
  const auto hb = only<mav::Heartbeat>(g.drain(a));
  ASSERT_EQ(hb.size(), 1u);
  EXPECT_EQ(hb[0].autopilot, mav::mav_autopilot::kArdupilotMega);
  EXPECT_EQ(hb[0].custom_mode, ap::ardupilot::kLoiter);
  // GUIDED (4) without any setpoint: accepted.
  g.setMode(a, ap::ardupilot::kGuided, 0, 1 * kS);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kAccepted);
  EXPECT_EQ(a.customMode(), ap::ardupilot::kGuided);
  EXPECT_TRUE(a.externalControl());
  // A mode ArduCopter has but the emulator does not: FAILED, counted.
  g.setMode(a, 99, 0, 1 * kS + 10'000);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kFailed);
  EXPECT_EQ(a.counters().mode_switches_refused, 1u);
  EXPECT_EQ(a.customMode(), ap::ardupilot::kGuided);

  g.setpoint(a, {0.4, -0.3, 0.0}, 0.1f, 2 * kS);
  auto sp = a.takeAppliedSetpoint();
  ASSERT_TRUE(sp);
  EXPECT_NEAR(sp->vel_L_mps[1], 0.3, 1e-6);
  // No setpoint for 3 s: zero velocity, still GUIDED, no Hold.
  a.tick(5 * kS);
  EXPECT_FALSE(a.takeAppliedSetpoint());
  a.tick(5 * kS + 1);
  sp = a.takeAppliedSetpoint();
  ASSERT_TRUE(sp);
  EXPECT_TRUE(sp->hold);
  EXPECT_EQ(a.customMode(), ap::ardupilot::kGuided);
  EXPECT_EQ(a.counters().failsafes, 1u);
  a.tick(9 * kS);
  EXPECT_FALSE(a.takeAppliedSetpoint());  // once
  EXPECT_EQ(a.counters().failsafes, 1u);
  // The next setpoint is flown at once.
  g.setpoint(a, {0.1, 0, 0}, 0, 9 * kS + 1);
  ASSERT_TRUE(a.takeAppliedSetpoint());
  EXPECT_EQ(a.counters().setpoints_applied, 2u);
  // LOITER: no more setpoints flown.
  g.setMode(a, ap::ardupilot::kLoiter, 0, 10 * kS);
  EXPECT_EQ(a.customMode(), ap::ardupilot::kLoiter);
  EXPECT_TRUE(a.takeAppliedSetpoint()->hold);
  g.setpoint(a, {0.1, 0, 0}, 0, 10 * kS + 1);
  EXPECT_FALSE(a.takeAppliedSetpoint());
}

TEST(EmulatedAutopilot, AcknowledgesEveryCommandAddressedToIt) {
  ap::EmulatedAutopilot a(px4Config());
  Companion g;
  g.command(a, mav::mav_cmd::kSetMessageInterval, 32, 20000, 1 * kS);  // not emulated
  auto acks = only<mav::CommandAck>(g.drain(a));
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].command, mav::mav_cmd::kSetMessageInterval);
  EXPECT_EQ(acks[0].result, mav::mav_result::kUnsupported);
  // Another system's: no answer, not counted; every system's (0): answered.
  g.setMode(a, ap::px4::kMainPosctl, 0, 1 * kS, /*target=*/kSysid + 1);
  EXPECT_TRUE(only<mav::CommandAck>(g.drain(a)).empty());
  g.setMode(a, ap::px4::kMainAuto, ap::px4::kSubAutoLoiter, 1 * kS, /*target=*/0);
  acks = only<mav::CommandAck>(g.drain(a));
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].result, mav::mav_result::kAccepted);
  EXPECT_EQ(a.customMode(), ap::px4::kHold);
  EXPECT_EQ(a.counters().commands, 2u);
  // A mode PX4 has but the emulator does not (ALTCTL, 2), a non-whole mode number, no custom flag.
  g.setMode(a, 2, 0, 2 * kS);
  g.setMode(a, 3.5f, 0, 2 * kS);
  mav::CommandLong c;
  c.command = mav::mav_cmd::kDoSetMode;
  c.param1 = 0;  // no MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
  c.param2 = ap::px4::kMainPosctl;
  c.target_system = kSysid;
  g.send(a, g.encoder.encode(c), 2 * kS);
  acks = only<mav::CommandAck>(g.drain(a));
  ASSERT_EQ(acks.size(), 3u);
  for (const auto& ack : acks) EXPECT_EQ(ack.result, mav::mav_result::kTemporarilyRejected);
  EXPECT_EQ(a.customMode(), ap::px4::kHold);
  EXPECT_EQ(a.counters().mode_switches_refused, 3u);
  // Arm: neither 0 nor 1 is denied.
  g.command(a, mav::mav_cmd::kComponentArmDisarm, 0.5f, 0, 3 * kS);
  EXPECT_EQ(only<mav::CommandAck>(g.drain(a)).at(0).result, mav::mav_result::kDenied);
  EXPECT_EQ(a.counters().commands, 6u);
}

TEST(EmulatedAutopilot, HeartbeatAndStatusAtOneHertz) {
  auto c = px4Config();
  c.armed = false;
  ap::EmulatedAutopilot a(c);
  Companion g;
  for (int64_t t = 0; t < 3 * kS; t += 10'000) a.tick(t);
  const auto frames = g.drain(a);
  const auto hb = only<mav::Heartbeat>(frames);
  ASSERT_EQ(hb.size(), 3u);  // at 0, 1 and 2 s
  EXPECT_EQ(hb[0].base_mode, mav::mav_mode_flag::kCustomModeEnabled);  // disarmed
  EXPECT_EQ(hb[0].custom_mode, ap::px4::kPosition);
  EXPECT_EQ(only<mav::SysStatus>(frames).size(), 3u);
  const auto ext = only<mav::ExtendedSysState>(frames);
  ASSERT_EQ(ext.size(), 3u);
  EXPECT_EQ(ext[0].landed_state, mav::mav_landed_state::kOnGround);
  // Heartbeat, SYS_STATUS, EXTENDED_SYS_STATE, in that order, from its system and component.
  ASSERT_EQ(frames.size(), 9u);
  EXPECT_EQ(frames[0].msgid, mav::Heartbeat::kId);
  EXPECT_EQ(frames[1].msgid, mav::SysStatus::kId);
  EXPECT_EQ(frames[2].msgid, mav::ExtendedSysState::kId);
  EXPECT_EQ(frames[0].sysid, kSysid);
  EXPECT_EQ(frames[0].compid, 1);
  // Armed (the default) and flying: in the air.
  ap::EmulatedAutopilot flying(px4Config());
  flying.tick(0);
  EXPECT_EQ(only<mav::ExtendedSysState>(g.drain(flying)).at(0).landed_state, mav::mav_landed_state::kInAir);
}

TEST(EmulatedAutopilot, TelemetryRoundTripsThroughTheFrames) {
  auto c = px4Config();
  c.boot_utime = 5 * kS;
  ap::EmulatedAutopilot a(c);
  Companion g;
  ap::VehicleSample s;
  s.vel_L_mps = {0.3, -0.4, 0.1};
  s.height_m = 1.234;
  s.roll_rad = 0.1;
  s.pitch_rad = -0.05;
  s.yaw_rad = 2.0;
  s.yaw_rate_radps = 0.2;
  a.onSample(s, 12 * kS + 345'678);
  const auto frames = g.drain(a);
  // DISTANCE_SENSOR, ATTITUDE, LOCAL_POSITION_NED: a reader of the position has the rest.
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].msgid, mav::DistanceSensor::kId);
  EXPECT_EQ(frames[1].msgid, mav::Attitude::kId);
  EXPECT_EQ(frames[2].msgid, mav::LocalPositionNed::kId);
  const auto d = frames[0].as<mav::DistanceSensor>();
  const auto att = frames[1].as<mav::Attitude>();
  const auto lp = frames[2].as<mav::LocalPositionNed>();
  for (uint32_t t : {d.time_boot_ms, att.time_boot_ms, lp.time_boot_ms}) EXPECT_EQ(t, 7345u);  // (now - boot) / 1000

  const ap::EulerRad e = ap::nedToL(ap::EulerRad{att.roll, att.pitch, att.yaw});
  EXPECT_NEAR(e.roll, s.roll_rad, 1e-6);
  EXPECT_NEAR(e.pitch, s.pitch_rad, 1e-6);
  EXPECT_NEAR(e.yaw, s.yaw_rad, 1e-6);
  EXPECT_EQ(att.pitchspeed, 0.0f);
  EXPECT_EQ(att.rollspeed, 0.0f);
  EXPECT_NEAR(-ap::eulerYawRateNed(att.roll, att.pitch, att.pitchspeed, att.yawspeed), s.yaw_rate_radps, 1e-6);

  EXPECT_EQ(d.orientation, mav::mav_sensor_orientation::kPitch270);
  EXPECT_EQ(d.min_distance, 1);
  EXPECT_EQ(d.max_distance, 4000);
  EXPECT_NEAR(ap::heightFromDownwardRange(0.01 * d.current_distance, att.roll, att.pitch), s.height_m, 0.01);

  const ap::Vec3 v = ap::nedToL(ap::Vec3{lp.vx, lp.vy, lp.vz});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(v[k], s.vel_L_mps[k], 1e-6);
  // The local origin on the floor below the first sample.
  EXPECT_NEAR(lp.x, 0.0, 1e-6);
  EXPECT_NEAR(lp.y, 0.0, 1e-6);
  EXPECT_NEAR(-lp.z, s.height_m, 1e-6);

  // The position is the integral of the velocity: 0.5 s later, moved by v * 0.5 s.
  ap::VehicleSample s2 = s;
  s2.vel_L_mps = {-0.2, 0.6, -0.3};
  s2.height_m = 0.0;  // on the floor: the range finder's minimum
  a.onSample(s2, 12 * kS + 845'678);
  const auto f2 = g.drain(a);
  const auto lp2 = f2.at(2).as<mav::LocalPositionNed>();
  const ap::Vec3 p = ap::nedToL(ap::Vec3{lp2.x, lp2.y, lp2.z});
  EXPECT_NEAR(p[0], -0.2 * 0.5, 1e-6);
  EXPECT_NEAR(p[1], 0.6 * 0.5, 1e-6);
  EXPECT_NEAR(p[2], 1.234 - 0.3 * 0.5, 1e-6);
  EXPECT_EQ(f2.at(0).as<mav::DistanceSensor>().current_distance, 1);

  // A non-finite sample gives no telemetry.
  s2.height_m = NAN;
  a.onSample(s2, 13 * kS);
  EXPECT_TRUE(g.drain(a).empty());
  EXPECT_EQ(a.counters().samples_ignored, 1u);
}

// The bridge's own reader (autopilot/telemetry.hpp, autopilot clock: device time + 0) gives the
// sample back from the emulator's frames: what glint-mavlink publishes as ODOM_<i>.
TEST(EmulatedAutopilot, TheBridgesTelemetryReadsTheSampleBack) {
  ap::EmulatedAutopilot a(px4Config());
  ap::TelemetryParams params;
  params.clock.mode = ap::ClockMode::kDevice;
  ap::TelemetryAssembler telemetry(params);
  std::vector<ap::OdometrySample> out;
  mav::Parser parser([&](const mav::Frame& f) {
    if (auto s = telemetry.onFrame(f, 0)) out.push_back(*s);
  });
  ap::VehicleSample s;
  for (int k = 1; k <= 50; ++k) {
    s.vel_L_mps = {0.01 * k, -0.3, 0.02};
    s.height_m = 1.0 + 0.01 * k;
    s.roll_rad = 0.05;
    s.pitch_rad = 0.08;
    s.yaw_rad = -2.5 + 0.01 * k;
    s.yaw_rate_radps = -0.1;
    a.onSample(s, k * 20'000);
    for (const auto& f : a.takeFrames()) parser.feed(f.data(), f.size());
    ASSERT_EQ(out.size(), static_cast<std::size_t>(k));
    const auto& o = out.back();
    EXPECT_EQ(o.utime, k * 20'000);  // time_boot_ms, on the simulator's clock
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(o.vel_mps[i], s.vel_L_mps[i], 1e-6);
    EXPECT_TRUE(o.height_from_range);
    EXPECT_NEAR(o.height_m, s.height_m, 0.01);
    EXPECT_NEAR(o.roll_rad, s.roll_rad, 1e-6);
    EXPECT_NEAR(o.pitch_rad, s.pitch_rad, 1e-6);
    EXPECT_NEAR(o.yaw_rad, s.yaw_rad, 1e-6);
    EXPECT_NEAR(o.yaw_rate_radps, s.yaw_rate_radps, 1e-6);
  }
}

TEST(EmulatedAutopilot, BadInputAndBadConfiguration) {
  ap::EmulatedAutopilot a(px4Config());
  Companion g;
  // A damaged frame: counted as a CRC error, nothing else happens.
  mav::CommandLong c;
  c.command = mav::mav_cmd::kDoSetMode;
  c.param1 = 1;
  c.param2 = ap::px4::kMainAuto;
  c.param3 = ap::px4::kSubAutoLoiter;
  c.target_system = kSysid;
  auto frame = g.encoder.encode(c);
  frame[12] ^= 0x40;
  g.send(a, frame, kS);
  std::vector<uint8_t> garbage(300, 0x55);
  g.send(a, garbage, kS);
  EXPECT_GE(a.counters().crc_errors, 1u);
  EXPECT_EQ(a.counters().commands, 0u);
  EXPECT_EQ(a.customMode(), ap::px4::kPosition);
  EXPECT_TRUE(g.drain(a).empty());
  // Split in pieces of one byte: handled as one frame.
  const auto heartbeat = g.encoder.encode(mav::Heartbeat{});
  for (uint8_t b : heartbeat) a.onBytes(&b, 1, kS);
  EXPECT_EQ(a.counters().heartbeats_in, 1u);

  auto bad = px4Config();
  bad.sysid = 0;
  EXPECT_THROW(ap::EmulatedAutopilot{bad}, std::invalid_argument);
  bad = px4Config();
  bad.offboard_loss_s = 0.0;
  EXPECT_THROW(ap::EmulatedAutopilot{bad}, std::invalid_argument);
  bad.offboard_loss_s = NAN;
  EXPECT_THROW(ap::EmulatedAutopilot{bad}, std::invalid_argument);
  bad = px4Config();
  bad.initial_mode = ap::ardupilot::kGuided;  // 4: not a PX4 custom mode
  EXPECT_THROW(ap::EmulatedAutopilot{bad}, std::invalid_argument);
  bad = ardupilotConfig();
  bad.guided_timeout_s = 100.0;
  EXPECT_THROW(ap::EmulatedAutopilot{bad}, std::invalid_argument);
  EXPECT_THROW(a.pilotSetMode(12345), std::invalid_argument);
}
