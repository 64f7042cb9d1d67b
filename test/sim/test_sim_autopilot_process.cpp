// glint-sim with the mavlink scenario, as a process inside a private network namespace, and this
// test as aircraft 1's bridge on UDP 127.0.0.1:14561: the emulated autopilot answers with PX4's
// heartbeat and its telemetry on simulation time, refuses OFFBOARD before the setpoint stream,
// flies the stream in OFFBOARD (TRUTH shows the aircraft at the commanded speed), falls back to
// Hold when the stream stops; and glint-sim publishes no ODOM_<i> in this mode.
#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>
#include <glint/truth_t.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <functional>
#include <thread>

#include "../runtime/process_harness.hpp"
#include "autopilot/frames.hpp"
#include "autopilot/link.hpp"
#include "autopilot/mavlink_codec.hpp"
#include "runtime/bus.hpp"

namespace ap = glint::autopilot;
namespace mav = glint::mavlink;
using glint::testing::Child;
using glint::testing::Heartbeats;
using glint::testing::InNamespace;
using namespace std::chrono_literals;

namespace {

constexpr uint8_t kSysid = 2;  // aircraft 1

// This test's end of aircraft 1's link: what it heard, and the frames it sends.
struct TestBridge {
  ap::UdpPeerLink link{"127.0.0.1", 14561};
  mav::Encoder encoder{245, 191};
  std::vector<mav::Frame> frames;
  mav::Parser parser{[this](const mav::Frame& f) { frames.push_back(f); }};
  uint32_t mode = 0;
  std::vector<uint8_t> acks;
  std::vector<std::string> texts;
  uint32_t last_boot_ms = 0;
  int positions = 0;

  void read() {
    uint8_t buf[2048];
    for (long n; (n = link.read(buf, sizeof(buf))) > 0;) parser.feed(buf, static_cast<std::size_t>(n));
    for (const auto& f : frames) {
      EXPECT_EQ(f.sysid, kSysid);
      if (f.msgid == mav::Heartbeat::kId) mode = f.as<mav::Heartbeat>().custom_mode;
      if (f.msgid == mav::CommandAck::kId) acks.push_back(f.as<mav::CommandAck>().result);
      if (f.msgid == mav::StatusText::kId) texts.emplace_back(f.as<mav::StatusText>().textView());
      if (f.msgid == mav::LocalPositionNed::kId) {
        last_boot_ms = f.as<mav::LocalPositionNed>().time_boot_ms;
        ++positions;
      }
    }
    frames.clear();
  }
  template <class Msg> void send(const Msg& m) {
    const auto f = encoder.encode(m);
    ASSERT_TRUE(link.write(f.data(), f.size()));
  }
  void heartbeat() {
    mav::Heartbeat h;
    h.type = mav::mav_type::kOnboardController;
    h.autopilot = mav::mav_autopilot::kInvalid;
    send(h);
  }
  void setpoint(const ap::Vec3& vel_L_mps) {
    const ap::Vec3 ned = ap::lToNed(vel_L_mps);
    mav::SetPositionTargetLocalNed s;
    s.vx = static_cast<float>(ned[0]);
    s.vy = static_cast<float>(ned[1]);
    s.vz = static_cast<float>(ned[2]);
    s.type_mask = mav::position_target_mask::kVelocityAndYawRate;
    s.target_system = kSysid;
    s.target_component = 1;
    s.coordinate_frame = mav::mav_frame::kLocalNed;
    send(s);
  }
  void offboard() {
    mav::CommandLong c;
    c.command = mav::mav_cmd::kDoSetMode;
    c.param1 = mav::mav_mode_flag::kCustomModeEnabled;
    c.param2 = ap::px4::kMainOffboard;
    c.target_system = kSysid;
    c.target_component = 1;
    send(c);
  }
};

// Spins the bus and reads the link for `duration`, calling every_50ms every 50 ms.
void pump(glint::runtime::Bus& bus, TestBridge& b, std::chrono::milliseconds duration,
          const std::function<void()>& every_50ms = {}) {
  const auto end = std::chrono::steady_clock::now() + duration;
  auto next = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end) {
    if (every_50ms && std::chrono::steady_clock::now() >= next) {
      every_50ms();
      next += 50ms;
    }
    bus.spinOnce(2);
    b.read();
  }
}

}  // namespace

TEST_F(InNamespace, SimBehindEmulatedAutopilotsSpeaksMavlink) {
  glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
  Heartbeats sim_status(bus, "STATUS_SIM_ALL");
  int odometry = 0;
  bus.subscribe<glint::odometry_t>("ODOM_[0-9]+", [&](const glint::odometry_t&, const std::string&) { ++odometry; }, 1000);
  glint::truth_t truth{};
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) { truth = t; }, 1000);
  Child sim({glint::testing::binDir() + "/glint-sim", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario", "mavlink",
             "--duration", "60"},
            logPath("sim_autopilot"));
  ASSERT_TRUE(sim_status.awaitCount(1, 5000ms)) << sim.output();
  TestBridge b;
  // Its first datagram makes this test the autopilot's peer; then PX4's heartbeat and telemetry.
  pump(bus, b, 1500ms, [&] { b.heartbeat(); });
  EXPECT_EQ(b.mode, ap::px4::kPosition);
  EXPECT_GT(b.positions, 40);  // 50 Hz of simulation time (speed 1)
  ASSERT_GT(truth.utime, 0);
  EXPECT_NEAR(b.last_boot_ms * 1000.0, static_cast<double>(truth.utime), 100000.0);  // the simulator's clock

  // OFFBOARD before any setpoint: refused.
  b.offboard();
  pump(bus, b, 200ms);
  ASSERT_EQ(b.acks.size(), 1u);
  EXPECT_EQ(b.acks[0], mav::mav_result::kTemporarilyRejected);
  // The stream at 20 Hz, OFFBOARD after 0.5 s: accepted, flown (0.5 m/s along x of L_1).
  pump(bus, b, 500ms, [&] { b.setpoint({0.5, 0.0, 0.0}); });
  b.offboard();
  pump(bus, b, 2500ms, [&] { b.setpoint({0.5, 0.0, 0.0}); });
  ASSERT_EQ(b.acks.size(), 2u);
  EXPECT_EQ(b.acks[1], mav::mav_result::kAccepted);
  EXPECT_EQ(b.mode, ap::px4::kOffboard);
  ASSERT_EQ(truth.num_agents, 5);
  const auto& v = truth.vel_mps[1];
  EXPECT_NEAR(std::hypot(v[0], v[1]), 0.5, 0.15);  // the world's speed: the setpoint, through gusts
  // The stream stops: Hold after COM_OF_LOSS_T (1 s), said in a STATUSTEXT.
  pump(bus, b, 2500ms, [&] { b.heartbeat(); });
  EXPECT_EQ(b.mode, ap::px4::kHold);
  ASSERT_FALSE(b.texts.empty());
  EXPECT_NE(b.texts.back().find("Hold"), std::string::npos) << b.texts.back();
  EXPECT_LT(std::hypot(truth.vel_mps[1][0], truth.vel_mps[1][1]), 0.2);

  EXPECT_EQ(odometry, 0);  // the bridges publish ODOM_<i>, not the simulator
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.waitExit(2000ms), 0) << sim.output();
}

// Two simulators cannot own the same aircraft's port: the second refuses to start, naming it.
TEST_F(InNamespace, SimRefusesAnAutopilotPortInUse) {
  ap::UdpListenLink taken("127.0.0.1", 14562);
  Child sim({glint::testing::binDir() + "/glint-sim", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario", "mavlink"},
            logPath("sim_autopilot_port"));
  EXPECT_EQ(sim.waitExit(5000ms), 2);
  EXPECT_NE(sim.output().find("udpin://127.0.0.1:14562: bind"), std::string::npos) << sim.output();
}
