// BridgeProcess (autopilot/bridge_process.cpp) in this process: glint-mavlink's object on a
// memq:// bus, its link on loopback UDP to an EmulatedAutopilot (PX4) served from the same loop.
// The vehicle's velocity, height and heading come back on ODOM_<I> in L_i; a CMD_VEL_<I> is
// flown in offboard (the autopilot's applied setpoint is the command); a command for another
// aircraft is refused and counted; the stopping heartbeat's detail counts it all. And the plain
// functions: the MAVLink key file (hex, raw, hostile), the options, the checked configuration.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <glint/odometry_t.hpp>
#include <glint/status_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "autopilot/bridge_process.hpp"
#include "autopilot/emulated_autopilot.hpp"

namespace fs = std::filesystem;
namespace ap = glint::autopilot;

namespace {

constexpr int kAircraft = 3;

fs::path tempFile(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("glint_bridge_process_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string writeKey(const std::string& name, const std::string& bytes) {
  const fs::path path = tempFile(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path.string();
}

std::string errorOf(const std::string& path) {
  try {
    (void)ap::loadMavlinkKey(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

void parseArgs(CLI::App& app, std::vector<std::string> args) {
  args.insert(args.begin(), "glint-mavlink");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
}

int64_t steadyUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

TEST(BridgeProcessKey, HexOrRawBytesAndHostileFilesRefused) {
  const std::string hex = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
  glint::mavlink::SigningKey want{};
  for (int k = 0; k < 32; ++k) want[k] = static_cast<uint8_t>(k);
  EXPECT_EQ(ap::loadMavlinkKey(writeKey("hex.key", hex + "\n")), want);
  // Upper case, spread over lines with blanks: the same key.
  std::string spaced;
  for (std::size_t k = 0; k < hex.size(); k += 8) spaced += " " + hex.substr(k, 8) + (k % 16 ? "\n" : "\t");
  for (auto& c : spaced) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_EQ(ap::loadMavlinkKey(writeKey("spaced.key", spaced)), want);
  // 32 raw bytes (here all printable, one a blank: still raw, not hex).
  std::string raw;
  for (int k = 0; k < 32; ++k) raw.push_back(static_cast<char>(32 + 3 * k));
  glint::mavlink::SigningKey raw_key{};
  for (int k = 0; k < 32; ++k) raw_key[k] = static_cast<uint8_t>(32 + 3 * k);
  EXPECT_EQ(ap::loadMavlinkKey(writeKey("raw.key", raw)), raw_key);

  const std::string missing = tempFile("none.key").string();
  EXPECT_EQ(errorOf(missing), "--mavlink-key: cannot read " + missing);
  const std::string short_hex = writeKey("short.key", hex.substr(0, 62));
  EXPECT_EQ(errorOf(short_hex), "--mavlink-key: " + short_hex + " must hold 64 hex digits or 32 raw bytes");
  const std::string not_hex = writeKey("nothex.key", hex.substr(0, 63) + "g");
  EXPECT_EQ(errorOf(not_hex), "--mavlink-key: " + not_hex + " must hold 64 hex digits or 32 raw bytes");
  const std::string huge = writeKey("huge.key", std::string(5000, '0'));
  EXPECT_EQ(errorOf(huge), "--mavlink-key: " + huge + " is not a key (too long)");
  const std::string zeros = writeKey("zeros.key", std::string(64, '0'));
  EXPECT_EQ(errorOf(zeros), "--mavlink-key: " + zeros + " is not a secret (every byte the same)");
  const std::string same_raw = writeKey("same.key", std::string(32, 'z'));
  EXPECT_EQ(errorOf(same_raw), "--mavlink-key: " + same_raw + " is not a secret (every byte the same)");
}

TEST(BridgeProcessConfig, OptionsGiveTheCheckedConfiguration) {
  CLI::App app;
  ap::BridgeSettings s;
  ap::addBridgeOptions(app, s);
  const std::string key = writeKey("cfg.key", "f0e1d2c3b4a5968778695a4b3c2d1e0f00112233445566778899aabbccddeeff");
  parseArgs(app, {"--link", "udp://127.0.0.1:14560", "--autopilot", "ardupilot", "--clock", "autopilot",
                  "--clock-offset-us", "250", "--geofence", "-10,10,-20,20,0,30", "--target-system", "4",
                  "--system-id", "200", "--component-id", "190", "--max-speed", "2.5", "--mavlink-key", key,
                  "--mavlink-link-id", "7", "--arm", "--no-request-mode", "--time-scale", "2"});
  EXPECT_EQ(s.link_url, "udp://127.0.0.1:14560");
  EXPECT_DOUBLE_EQ(s.time_scale, 2.0);
  const ap::BridgeConfig c = ap::bridgeConfig(s);
  EXPECT_EQ(c.autopilot, ap::AutopilotKind::kArdupilot);
  EXPECT_EQ(c.target_sysid, 4);
  EXPECT_EQ(c.own_sysid, 200);
  EXPECT_EQ(c.own_compid, 190);
  EXPECT_TRUE(c.arm);
  EXPECT_FALSE(c.request_mode);
  EXPECT_DOUBLE_EQ(c.max_speed_mps, 2.5);
  EXPECT_EQ(c.telemetry.clock.mode, ap::ClockMode::kDevice);
  EXPECT_EQ(c.telemetry.clock.device_offset_us, 250);
  EXPECT_EQ(c.geofence.min_m, (ap::Vec3{-10, -20, 0}));
  EXPECT_EQ(c.geofence.max_m, (ap::Vec3{10, 20, 30}));
  ASSERT_TRUE(c.signing.has_value());
  EXPECT_EQ(c.signing->link_id, 7);
  EXPECT_EQ(c.signing->key, ap::loadMavlinkKey(key));
  ASSERT_TRUE(c.verification.has_value());
  EXPECT_TRUE(c.verification->require_signed);
  EXPECT_EQ(c.verification->key, c.signing->key);

  // The defaults: PX4, the host clock, the default fence, no signing.
  ap::BridgeSettings d;
  d.link_url = "udp://127.0.0.1:1";
  const ap::BridgeConfig dc = ap::bridgeConfig(d);
  EXPECT_EQ(dc.autopilot, ap::AutopilotKind::kPx4);
  EXPECT_EQ(dc.telemetry.clock.mode, ap::ClockMode::kHost);
  EXPECT_EQ(dc.geofence.max_m, ap::Geofence{}.max_m);
  EXPECT_FALSE(dc.signing || dc.verification);

  ap::BridgeSettings inverted = d;
  inverted.geofence = {-10, 10, 5, -5, 0, 30};  // y's minimum above its maximum
  EXPECT_THROW((void)ap::bridgeConfig(inverted), std::invalid_argument);
  ap::BridgeSettings five = d;
  five.geofence = {-10, 10, -5, 5, 0};
  EXPECT_THROW((void)ap::bridgeConfig(five), std::invalid_argument);

  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {},                                                   // --link is required
           {"--link", "udp://x:1", "--autopilot", "inav"},
           {"--link", "udp://x:1", "--clock", "gps"},
           {"--link", "udp://x:1", "--setpoint-rate", "5"},      // below 10 Hz
           {"--link", "udp://x:1", "--geofence", "1,2,3,4,5"},   // five numbers
           {"--link", "udp://x:1", "--system-id", "0"}}) {
    CLI::App a;
    ap::BridgeSettings t;
    ap::addBridgeOptions(a, t);
    EXPECT_THROW(parseArgs(a, bad), CLI::ParseError) << (bad.empty() ? "(none)" : bad.back());
  }
}

TEST(BridgeProcessLoop, OdometryOutCommandsFlownAndCountedOverLoopbackUdp) {
  // The vehicle's end: a UDP socket on an ephemeral loopback port, answering the bridge.
  ap::UdpListenLink vehicle("127.0.0.1", 0);
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  ASSERT_EQ(::getsockname(vehicle.fd(), reinterpret_cast<sockaddr*>(&bound), &len), 0);
  const int port = ntohs(bound.sin_port);

  glint::runtime::ProcessOptions o;
  o.lcm_url = "memq://";
  o.id = kAircraft;
  o.log_level = "warn";
  glint::runtime::Process process("glint-mavlink", o);
  auto& bus = process.bus();
  std::vector<glint::odometry_t> odom;
  bus.subscribe<glint::odometry_t>("ODOM_3", [&](const glint::odometry_t& m, const std::string&) { odom.push_back(m); },
                                   1000);
  std::vector<glint::status_t> beats;
  std::size_t odom_before_last_beat = 0;  // the bus delivers in publish order
  bus.subscribe<glint::status_t>("STATUS_MAVLINK_3", [&](const glint::status_t& m, const std::string&) {
    beats.push_back(m);
    odom_before_last_beat = odom.size();
  }, 100);

  ap::EmulatedAutopilotConfig ac;
  ac.sysid = kAircraft + 1;
  ac.boot_utime = steadyUs();
  ap::EmulatedAutopilot autopilot(ac);
  ap::VehicleSample sample;
  sample.vel_L_mps = {1.0, -0.5, 0.25};
  sample.height_m = 2.0;
  sample.yaw_rad = 0.3;
  std::optional<ap::Setpoint> applied;
  const auto serve = [&] {
    for (const auto& f : autopilot.takeFrames()) vehicle.write(f.data(), f.size());
    if (auto sp = autopilot.takeAppliedSetpoint()) applied = sp;
  };
  bus.addReadable(vehicle.fd(), [&] {
    uint8_t buf[2048];
    for (long n; (n = vehicle.read(buf, sizeof(buf))) > 0;) autopilot.onBytes(buf, static_cast<std::size_t>(n), steadyUs());
    serve();
  });
  const int64_t start_us = steadyUs();
  glint::velocity_cmd_t cmd{};
  cmd.sender_id = kAircraft;
  cmd.target_id = kAircraft;
  cmd.mode = glint::velocity_cmd_t::MODE_VELOCITY;
  cmd.vel_mps[0] = 0.5;
  cmd.vel_mps[1] = 0.2;
  cmd.vel_mps[2] = 0.1;
  cmd.yaw_rate_radps = 0.05;
  const ap::BridgeProcess* running = nullptr;
  bool sent_foreign = false;
  bus.addTimer(std::chrono::milliseconds(20), [&] {
    const int64_t now = steadyUs();
    if (!vehicle.hasPeer()) return;  // the autopilot speaks once the bridge is heard
    autopilot.onSample(sample, now);
    autopilot.tick(now);
    serve();
    cmd.utime = glint::runtime::wallClockMicros();
    bus.publish("CMD_VEL_3", cmd);
    if (!sent_foreign) {
      glint::velocity_cmd_t foreign = cmd;
      foreign.target_id = kAircraft + 1;  // on our channel, for another aircraft
      bus.publish("CMD_VEL_3", foreign);
      sent_foreign = true;
    }
    // Offboard is confirmed by the autopilot's next 1 Hz heartbeat: about a second in.
    const bool done = running && running->bridge().state() == ap::BridgeState::kOffboard && applied;
    if ((done && now - start_us > 500'000) || now - start_us > 4'000'000) bus.requestStop();
  });

  ap::BridgeSettings s;
  s.link_url = "udp://127.0.0.1:" + std::to_string(port);
  ap::BridgeProcess bridge(process, s);
  running = &bridge;
  EXPECT_EQ(process.run(), 0);
  // What is still queued (the draining also serves the link and the timers: more may follow).
  while (bus.spinOnce(0) > 0) {
  }

  EXPECT_LT(steadyUs() - start_us, 3'000'000) << "offboard took too long";
  ASSERT_GE(odom.size(), 20u) << "telemetry at 50 Hz for about a second";
  for (const auto& m : odom) {
    EXPECT_EQ(m.sender_id, kAircraft);
    EXPECT_NEAR(m.vel_mps[0], 1.0, 1e-6);  // back in L_i from the autopilot's NED
    EXPECT_NEAR(m.vel_mps[1], -0.5, 1e-6);
    EXPECT_NEAR(m.vel_mps[2], 0.25, 1e-6);
    EXPECT_NEAR(m.height_m, 2.0, 1e-6);
    EXPECT_NEAR(m.yaw_rad, 0.3, 1e-6);
  }
  EXPECT_EQ(bridge.bridge().state(), ap::BridgeState::kOffboard);
  EXPECT_TRUE(autopilot.externalControl());
  ASSERT_TRUE(applied.has_value()) << "no setpoint flown";
  EXPECT_NEAR(applied->vel_L_mps[0], 0.5, 1e-6);
  EXPECT_NEAR(applied->vel_L_mps[1], 0.2, 1e-6);
  EXPECT_NEAR(applied->vel_L_mps[2], 0.1, 1e-6);
  EXPECT_NEAR(applied->yaw_rate_L_radps, 0.05, 1e-6);
  EXPECT_FALSE(applied->hold);
  EXPECT_GE(bus.counters().rejected, 1);  // the foreign command
  ASSERT_FALSE(beats.empty());
  const std::string d = beats.back().detail;
  for (const std::string& part : {std::string("state=offboard "), std::string("armed=1 "),
                                 " odom=" + std::to_string(odom_before_last_beat) + " ", std::string("crc_errors=0 "),
                                 std::string("signature_failures=0 "), std::string("lost=0 ")})
    EXPECT_NE(d.find(part), std::string::npos) << part << " not in: " << d;
  EXPECT_EQ(beats.back().state, glint::status_t::STATE_STOPPING);
}
