// glint-mavlink end to end against a fake PX4 that is not ours: test/autopilot/node/fake_autopilot.mjs,
// a scripted autopilot written with node-mavlink (its own framing, CRC and field tables), over UDP
// loopback. The real process runs as it would on an aircraft (`--link udp://127.0.0.1:PORT
// --autopilot px4 --clock host`) on an LCM udpm bus with ttl=0, inside this test's private network
// namespace (test/runtime/process_harness.hpp: nothing leaves the machine, parallel tests cannot
// hear each other). The test publishes CMD_VEL_0 at 10 Hz, hears ODOM_0 and STATUS_MAVLINK_0, and
// judges the bridge by the fake's JSON report (what arrived, when, in which order) and what it heard:
//   Handshake        setpoints stream >= 0.25 s before DO_SET_MODE(1, 6); OFFBOARD engaged; >= 10 Hz;
//                    type mask 0x5C7, LOCAL_NED; no arm; ODOM_0 = the fake's trajectory in glint's
//                    frames, to float precision; the command reaches the fake converted back to NED;
//   ArmsOnlyAfterOffboard   with --arm: COMPONENT_ARM_DISARM(1) only once OFFBOARD shows;
//   PilotTakeover    the pilot's POSCTL: released, never DO_SET_MODE again;
//   Failsafe         an uplink dropout trips the fake's offboard-loss failsafe (AUTO.LOITER): released,
//                    never DO_SET_MODE again;
//   StoppedCommandStream   the test stops CMD_VEL: zero-velocity setpoints go on (the fake's failsafe
//                    never trips), the bridge asks for hold itself and takes OFFBOARD back when
//                    commands return (it left offboard itself);
//   SilentAutopilot  HEARTBEATs stop, telemetry goes on: ODOM_0 stops within 2 s, "autopilot lost".
// Without node or test/autopilot/node/node_modules (scripts/setup), or without root for the
// network namespace, the tests skip and say why.
#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>
#include <glint/status_t.hpp>
#include <glint/velocity_cmd_t.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process_harness.hpp"
#include "runtime/bus.hpp"

using nlohmann::json;
using namespace std::chrono_literals;

namespace {

const std::string kPeerDir = GLINT_MAVLINK_PEER_DIR;
const std::string kNode = GLINT_NODE_EXECUTABLE;

// The command the test sends, in L_0 (north-west-up of the autopilot's local frame).
constexpr double kCmdVel[3] = {0.4, 0.3, 0.2};
constexpr double kCmdYawRate = 0.1;

int64_t steadyUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
int64_t wallUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string whyNoPeer() {
  if (kNode.empty() || access(kNode.c_str(), X_OK) != 0) return "node is not installed";
  if (access((kPeerDir + "/node_modules/node-mavlink/package.json").c_str(), R_OK) != 0)
    return "node-mavlink is not installed in " + kPeerDir + "/node_modules";
  return {};
}

// A key=value of a status detail ("state=offboard mode=OFFBOARD ..."); empty when absent.
std::string detailValue(const std::string& detail, const std::string& key) {
  const std::string needle = key + "=";
  for (std::size_t pos = detail.find(needle); pos != std::string::npos; pos = detail.find(needle, pos + 1)) {
    if (pos != 0 && detail[pos - 1] != ' ') continue;
    const std::size_t start = pos + needle.size();
    return detail.substr(start, detail.find(' ', start) - start);
  }
  return {};
}

struct Heard {
  int64_t at_us;  // steady clock (= the fake's CLOCK_MONOTONIC)
  glint::odometry_t odom;
};
struct Status {
  int64_t at_us;
  glint::status_t status;
  std::string state() const { return detailValue(status.detail, "state"); }
};

struct PeerRun {
  json report;                       // the fake's
  std::vector<Heard> odom;           // ODOM_0 as heard
  std::vector<Status> statuses;      // STATUS_MAVLINK_0 as heard
  std::vector<int64_t> commands_us;  // when each CMD_VEL_0 was published
  int64_t bridge_started_us = 0;     // when glint-mavlink was started
  int bridge_exit = -1000;
  std::string bridge_log, fake_log;
  double seconds = 0;

  // The last heartbeat heard: the bridge's STOPPING one, with the freshest detail.
  const Status* lastStatus() const { return statuses.empty() ? nullptr : &statuses.back(); }
  // The last heartbeat before it (RUNNING or DEGRADED).
  const Status* lastRunningStatus() const {
    for (auto it = statuses.rbegin(); it != statuses.rend(); ++it)
      if (it->status.state != glint::status_t::STATE_STOPPING) return &*it;
    return nullptr;
  }
  std::optional<int64_t> firstStatusWithState(const std::string& state, int64_t after_us = INT64_MIN) const {
    for (const auto& s : statuses)
      if (s.at_us >= after_us && s.state() == state) return s.at_us;
    return std::nullopt;
  }
  std::string statusTrail() const {
    std::ostringstream out;
    for (const auto& s : statuses) out << "  " << s.status.detail << "\n";
    return out.str();
  }
  std::vector<json> commandsWith(int command) const {
    std::vector<json> out;
    for (const auto& c : report["commands"])
      if (c["command"].get<int>() == command) out.push_back(c);
    return out;
  }
};

constexpr int kDoSetMode = 176, kArmDisarm = 400;

// What the test does with CMD_VEL_0 at a given moment of the run: send it or not.
using CommandPlan = std::function<bool(const PeerRun& so_far, int64_t now_us)>;
const CommandPlan kAlwaysCommand = [](const PeerRun&, int64_t) { return true; };

struct Scenario {
  std::string name;                       // the fake's scenario
  std::vector<std::string> fake_args;     // beyond the scenario and --duration
  std::vector<std::string> bridge_args;   // beyond the common ones
  double duration_s = 6;
  CommandPlan commands = kAlwaysCommand;
};

glint::velocity_cmd_t command() {
  glint::velocity_cmd_t c{};
  c.utime = wallUs();
  c.sender_id = 0;
  c.target_id = 0;
  c.mode = glint::velocity_cmd_t::MODE_VELOCITY;
  for (int a = 0; a < 3; ++a) c.vel_mps[a] = kCmdVel[a];
  c.yaw_rate_radps = kCmdYawRate;
  return c;
}

class BridgePeer : public glint::testing::InNamespace {
 protected:
  void SetUp() override {
    if (const std::string why = whyNoPeer(); !why.empty())
      GTEST_SKIP() << why << " (run scripts/setup to install the conformance peer)";
    InNamespace::SetUp();
  }

  // Runs the fake and glint-mavlink side by side until the fake ends (after duration_s); fails the
  // test (and returns an empty report) when either cannot start or the fake gives no report.
  PeerRun run(const Scenario& sc) {
    PeerRun r;
    const auto started = std::chrono::steady_clock::now();
    std::vector<std::string> fake_argv{kNode, kPeerDir + "/fake_autopilot.mjs", sc.name, "--port", "0", "--duration",
                                       std::to_string(sc.duration_s)};
    fake_argv.insert(fake_argv.end(), sc.fake_args.begin(), sc.fake_args.end());
    // Log files per test (one test binary runs every test in one process: the pid alone repeats).
    const std::string test_name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    glint::testing::Child fake(fake_argv, logPath("fake_autopilot_" + test_name));
    // Its port, once it listens.
    int port = 0;
    const std::string marker = "listening on 127.0.0.1:";
    for (int k = 0; k < 500 && port == 0 && fake.alive(); ++k) {
      const std::string out = fake.output();
      if (const auto at = out.find(marker); at != std::string::npos) port = std::atoi(out.c_str() + at + marker.size());
      if (port == 0) std::this_thread::sleep_for(10ms);
    }
    if (port == 0) {
      ADD_FAILURE() << "the fake autopilot did not start: " << fake.describeExit() << "\n" << fake.output();
      return r;
    }

    glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
    bus.subscribe<glint::odometry_t>("ODOM_0", [&](const glint::odometry_t& m, const std::string&) {
      r.odom.push_back({steadyUs(), m});
    }, 1000);
    bus.subscribe<glint::status_t>("STATUS_MAVLINK_0", [&](const glint::status_t& m, const std::string&) {
      r.statuses.push_back({steadyUs(), m});
    }, 100);

    std::vector<std::string> bridge_argv{glint::testing::binDir() + "/glint-mavlink", "--id", "0", "--link",
                                         "udp://127.0.0.1:" + std::to_string(port), "--autopilot", "px4", "--clock",
                                         "host", "--lcm-url", glint::testing::kTestLcmUrl};
    bridge_argv.insert(bridge_argv.end(), sc.bridge_args.begin(), sc.bridge_args.end());
    r.bridge_started_us = steadyUs();
    glint::testing::Child bridge(bridge_argv, logPath("glint_mavlink_" + test_name));

    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(int64_t(sc.duration_s * 1000) + 5000);
    int64_t next_command_us = steadyUs();
    while (fake.alive() && std::chrono::steady_clock::now() < deadline) {
      const int64_t now = steadyUs();
      if (now >= next_command_us) {
        next_command_us += 100'000;  // 10 Hz
        if (sc.commands(r, now)) {
          bus.publish("CMD_VEL_0", command());
          r.commands_us.push_back(now);
        }
      }
      bus.spinOnce(5);
    }
    if (fake.alive()) ADD_FAILURE() << "the fake autopilot did not end on time";
    fake.stop(1000ms);
    // The bridge next, at once (nothing it does in these few ms can change a state: the shortest
    // timeout is 0.5 s), while the bus is still heard: its STOPPING heartbeat carries the freshest
    // detail (every heartbeat of glint-mavlink carries the detail its status update computed one
    // period earlier: Process's heartbeat timer fires just before BridgeProcess's status timer).
    if (!bridge.alive()) ADD_FAILURE() << "glint-mavlink died: " << bridge.describeExit() << "\n" << bridge.output();
    bridge.signal(SIGTERM);
    const auto stop_deadline = std::chrono::steady_clock::now() + 1500ms;
    while (bridge.alive() && std::chrono::steady_clock::now() < stop_deadline) bus.spinOnce(5);
    std::this_thread::sleep_for(50ms);
    while (bus.spinOnce(0) > 0) {
    }
    r.bridge_exit = bridge.stop(500ms);
    r.bridge_log = bridge.output();
    r.fake_log = fake.output();
    std::istringstream lines(r.fake_log);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("{\"fake_autopilot\"", 0) == 0) r.report = json::parse(line, nullptr, false);
    if (!r.report.is_object()) ADD_FAILURE() << "no report from the fake autopilot:\n" << r.fake_log;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    RecordProperty("seconds", std::to_string(r.seconds));
    std::printf("[ bridge_peer ] %s (%s): %.1f s, %d setpoints, %zu ODOM_0, %zu commands sent\n", test_name.c_str(),
                sc.name.c_str(),
                r.seconds, r.report.is_object() ? r.report["setpoints"].get<int>() : -1, r.odom.size(),
                r.commands_us.size());
    return r;
  }

  // What every run must show: the bridge speaks first (HEARTBEAT as an onboard controller), streams
  // only after hearing the autopilot, every setpoint velocity + yaw rate in LOCAL_NED at the
  // autopilot, nothing corrupt or lost on loopback, and a clean stop.
  void expectSound(const PeerRun& r) {
    const json& rep = r.report;
    ASSERT_TRUE(rep.is_object());
    EXPECT_EQ(r.bridge_exit, 0) << r.bridge_log;
    EXPECT_EQ(rep["first_datagram"], "HEARTBEAT");
    EXPECT_EQ(rep["bridge_heartbeat_kinds"], json({{"18/8", rep["bridge_heartbeats"]}}))
        << "HEARTBEAT as MAV_TYPE_ONBOARD_CONTROLLER (18), MAV_AUTOPILOT_INVALID (8)";
    EXPECT_EQ(rep["bridge_sysid"], 245);
    EXPECT_EQ(rep["bridge_compid"], 191);
    EXPECT_FALSE(rep["setpoint_before_bridge_heartbeat"].get<bool>());
    EXPECT_EQ(rep["crc_errors"], 0);
    EXPECT_EQ(rep["unknown_frames"], 0);
    EXPECT_EQ(rep["seq_gaps"], 0);
    ASSERT_GT(rep["setpoints"].get<int>(), 0);
    EXPECT_EQ(rep["type_masks"], json({{"1479", rep["setpoints"]}})) << "0x5C7: velocity + yaw rate only";
    EXPECT_EQ(rep["frames"], json({{"1", rep["setpoints"]}})) << "MAV_FRAME_LOCAL_NED";
    EXPECT_EQ(rep["setpoint_targets"], json({{"1/1", rep["setpoints"]}})) << "to the autopilot heard (1/1)";
    // The first setpoint only after the fake's first HEARTBEAT reached the bridge.
    EXPECT_GT(rep["first_setpoint_us"].get<int64_t>(), rep["first_heartbeat_sent_us"].get<int64_t>());
    for (const auto& c : rep["commands"]) {
      EXPECT_EQ(c["target_system"], 1) << c.dump();
      EXPECT_EQ(c["target_component"], 1) << c.dump();
    }
  }

  // The setpoint rate per whole second of the stream (the last, partial second left out).
  void expectSetpointRate(const PeerRun& r, int from_s = 0, int to_s = 1 << 30) {
    const auto& bins = r.report["setpoint_rate_per_s"];
    std::ostringstream all;
    for (const auto& b : bins) all << b.get<int>() << " ";
    ASSERT_GE(bins.size(), 2u);
    int checked = 0;
    for (int k = from_s; k + 1 < int(bins.size()) && k < to_s; ++k, ++checked)
      EXPECT_GE(bins[k].get<int>(), 10) << "second " << k << " of the stream: " << all.str();
    EXPECT_GT(checked, 0);
    RecordProperty("setpoint_rate_per_s", all.str());
  }
};

// Mirrors fake_autopilot.mjs's trajectoryAt (same double expressions, then float32 as MAVLink
// carries them) and checks each ODOM_0 against it in glint's frames: v_L = (v_N, -v_E, -v_D),
// height = -z_D, roll_L = roll, pitch_L = -pitch, yaw_L = -yaw, yaw rate_L = -(Euler yaw rate).
// The sample's time since the fake's boot is read back from its height (1 ms = 0.1 mm, far above
// float precision), so its stamp can be checked too: the fake's wall clock at that boot time plus
// the loopback latency.
struct OdomCheck {
  int samples = 0, mismatches = 0;
  double max_err = 0;      // the largest difference of any value (m/s, m, rad, rad/s)
  double stamp_min_ms = 1e9, stamp_max_ms = -1e9;  // utime - the fake's wall time of the sample
  std::string first_mismatch;
};

OdomCheck checkOdometry(const PeerRun& r) {
  OdomCheck out;
  const json& tr = r.report["trajectory"];
  const double vx = tr["vx"], vy = tr["vy"], vz = tr["vz"], z0 = tr["z0"], yaw0 = tr["yaw0"], yaw_rate = tr["yaw_rate"],
               roll = tr["roll"], pitch = tr["pitch"];
  const int64_t boot_wall_us = r.report["boot_wall_us"];
  const auto f = [](double v) { return static_cast<double>(static_cast<float>(v)); };
  for (const auto& h : r.odom) {
    const auto& m = h.odom;
    const double t_est = (m.height_m + z0) / -vz;  // height = -(z0 + vz t)
    const int64_t tms = std::llround(t_est * 1000.0);
    const double t = static_cast<double>(tms) / 1000;
    const double roll_f = f(roll), pitch_f = f(pitch);
    const double r_f = f(yaw_rate * std::cos(pitch) / std::cos(roll));
    const double euler_rate_ned = (0.0 * std::sin(roll_f) + r_f * std::cos(roll_f)) / std::cos(pitch_f);
    const double expected[9] = {f(vx), -f(vy), -f(vz), -f(z0 + vz * t), roll_f, -pitch_f, -f(yaw0 + yaw_rate * t),
                                -euler_rate_ned, 0};
    const double got[9] = {m.vel_mps[0], m.vel_mps[1], m.vel_mps[2], m.height_m, m.roll_rad, m.pitch_rad, m.yaw_rad,
                           m.yaw_rate_radps, 0};
    const char* names[9] = {"vx", "vy", "vz", "height", "roll", "pitch", "yaw", "yaw_rate", ""};
    ++out.samples;
    bool ok = m.sender_id == 0;
    std::string why = ok ? "" : "sender_id " + std::to_string(m.sender_id);
    for (int k = 0; k < 8; ++k) {
      const double e = std::fabs(got[k] - expected[k]);
      out.max_err = std::max(out.max_err, e);
      // float precision: half an ulp of the float32 at these magnitudes is < 1.2e-7; 1e-6 leaves
      // room for the last bit of a cos() on either side.
      if (!(e <= 1e-6)) {
        ok = false;
        char text[160];
        std::snprintf(text, sizeof text, "%s %.9g, expected %.9g (t = %.3f s); ", names[k], got[k], expected[k], t);
        why += text;
      }
    }
    const double stamp_ms = 1e-3 * static_cast<double>(m.utime - (boot_wall_us + tms * 1000));
    out.stamp_min_ms = std::min(out.stamp_min_ms, stamp_ms);
    out.stamp_max_ms = std::max(out.stamp_max_ms, stamp_ms);
    if (!ok && out.mismatches++ == 0) out.first_mismatch = why;
  }
  return out;
}

double secondsBetween(const json& a, const json& b) {
  return 1e-6 * static_cast<double>(b.get<int64_t>() - a.get<int64_t>());
}

}  // namespace

TEST_F(BridgePeer, Handshake) {
  const PeerRun r = run({"handshake", {}, {}, 6.0});
  ASSERT_NO_FATAL_FAILURE(expectSound(r));
  const json& rep = r.report;

  // The stream first, then DO_SET_MODE(custom, OFFBOARD).
  ASSERT_FALSE(rep["first_do_set_mode_us"].is_null()) << r.statusTrail();
  const double stream_s = secondsBetween(rep["first_setpoint_us"], rep["first_do_set_mode_us"]);
  // >= 0.25 s on the bridge's clock (its default); 50 ms for the receipt of two datagrams on a
  // shared machine.
  EXPECT_GE(stream_s, 0.2) << "setpoints streamed before the first DO_SET_MODE, s";
  EXPECT_GE(rep["setpoints_before_first_do_set_mode"].get<int>(), 5);
  RecordProperty("stream_before_mode_s", std::to_string(stream_s));
  RecordProperty("setpoints_before_mode", rep["setpoints_before_first_do_set_mode"].dump());
  const auto modes = r.commandsWith(kDoSetMode);
  ASSERT_GE(modes.size(), 1u);
  for (const auto& c : modes) {
    EXPECT_EQ(c["params"][0], 1.0) << c.dump();  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    EXPECT_EQ(c["params"][1], 6.0) << c.dump();  // PX4 main mode OFFBOARD
    EXPECT_EQ(c["params"][2], 0.0) << c.dump();
  }
  EXPECT_EQ(modes[0]["result"], 0) << "accepted: >= 5 setpoints in the last second";
  EXPECT_GE(modes[0]["setpoints_last_1s"].get<int>(), 5);
  EXPECT_LE(modes.size(), 2u) << "one request (a second only if the HEARTBEAT showing OFFBOARD came late)";
  ASSERT_FALSE(rep["offboard_entered_us"].is_null());
  EXPECT_TRUE(rep["offboard_left_us"].is_null());
  EXPECT_EQ(rep["final_mode"], "OFFBOARD");
  EXPECT_TRUE(rep["failsafes"].empty());

  // The bridge says so.
  ASSERT_TRUE(r.firstStatusWithState("offboard")) << r.statusTrail();
  const Status* last = r.lastStatus();
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(last->state(), "offboard") << last->status.detail;
  EXPECT_EQ(detailValue(last->status.detail, "mode"), "OFFBOARD");
  EXPECT_EQ(detailValue(last->status.detail, "armed"), "1");
  EXPECT_EQ(detailValue(last->status.detail, "crc_errors"), "0");
  EXPECT_GE(std::stod(detailValue(last->status.detail, "setpoint_hz")), 10.0) << last->status.detail;
  EXPECT_GE(std::stod(detailValue(last->status.detail, "odom_hz")), 40.0) << last->status.detail;

  expectSetpointRate(r);
  EXPECT_EQ(rep["arm_commands"], 0) << "no --arm: never an arm command";
  EXPECT_FALSE(rep["arm_command_received"].get<bool>());

  // ODOM_0: the fake's trajectory in glint's frames.
  const OdomCheck o = checkOdometry(r);
  EXPECT_GE(o.samples, 200) << "50 Hz for ~5 s";
  EXPECT_EQ(o.mismatches, 0) << o.first_mismatch;
  EXPECT_LE(o.max_err, 1e-6);
  // Stamped on this host's clock at the sample's time (its lowest-latency receipt).
  EXPECT_GE(o.stamp_min_ms, -2.0);
  EXPECT_LE(o.stamp_max_ms, 20.0);
  RecordProperty("odom_samples", o.samples);
  RecordProperty("odom_max_err", std::to_string(o.max_err));
  RecordProperty("odom_stamp_ms", std::to_string(o.stamp_min_ms) + ".." + std::to_string(o.stamp_max_ms));
  std::printf("[ bridge_peer ] ODOM_0: %d samples, max error %.3g, stamp - sample time %.2f..%.2f ms\n", o.samples,
              o.max_err, o.stamp_min_ms, o.stamp_max_ms);

  // The command at the fake, in NED: v_N = v_L,x, v_E = -v_L,y, v_D = -v_L,z, yaw rate about down.
  const auto f = [](double v) { return static_cast<double>(static_cast<float>(v)); };
  int commanded = 0, other = 0;
  std::string others;
  for (const auto& v : rep["setpoint_values"]) {
    const bool is_cmd = v["vx"] == f(kCmdVel[0]) && v["vy"] == f(-kCmdVel[1]) && v["vz"] == f(-kCmdVel[2]) &&
                        v["yaw_rate"] == f(-kCmdYawRate);
    (is_cmd ? commanded : other) += v["count"].get<int>();
    if (!is_cmd) others += v.dump() + " ";
  }
  EXPECT_GE(commanded, rep["setpoints"].get<int>() - 3) << "other setpoints: " << others;
  EXPECT_LE(other, 3) << others;
  std::printf("[ bridge_peer ] setpoints: %d with the command in NED, %d others; %.2f s streamed before DO_SET_MODE "
              "(%d setpoints); per second: %s\n",
              commanded, other, stream_s, rep["setpoints_before_first_do_set_mode"].get<int>(),
              rep["setpoint_rate_per_s"].dump().c_str());
}

TEST_F(BridgePeer, ArmsOnlyAfterOffboard) {
  const PeerRun r = run({"handshake", {"--disarmed"}, {"--arm"}, 5.0});
  ASSERT_NO_FATAL_FAILURE(expectSound(r));
  const json& rep = r.report;
  ASSERT_FALSE(rep["offboard_entered_us"].is_null()) << r.statusTrail();
  // The first HEARTBEAT the fake sent in OFFBOARD: the bridge may arm only after it.
  int64_t offboard_heartbeat_us = -1;
  for (const auto& h : rep["heartbeat_log"])
    if (((h["custom_mode"].get<uint32_t>() >> 16) & 0xff) == 6) {
      offboard_heartbeat_us = h["t_us"];
      break;
    }
  ASSERT_GT(offboard_heartbeat_us, 0);
  const auto arms = r.commandsWith(kArmDisarm);
  ASSERT_GE(arms.size(), 1u) << r.statusTrail();
  for (const auto& c : arms) {
    EXPECT_EQ(c["params"][0], 1.0) << c.dump();
    EXPECT_GT(c["t_us"].get<int64_t>(), offboard_heartbeat_us) << "armed before OFFBOARD showed: " << c.dump();
    EXPECT_EQ(c["mode_before_name"], "OFFBOARD") << c.dump();
  }
  EXPECT_FALSE(arms[0]["armed_before"].get<bool>());
  EXPECT_EQ(arms[0]["result"], 0);
  EXPECT_LE(arms.size(), 2u) << "one arm (a second only if the HEARTBEAT showing armed came late)";
  EXPECT_TRUE(rep["final_armed"].get<bool>());
  const Status* last = r.lastStatus();
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(detailValue(last->status.detail, "armed"), "1") << last->status.detail;
  EXPECT_EQ(last->state(), "offboard") << last->status.detail;
  std::printf("[ bridge_peer ] arm: %zu COMPONENT_ARM_DISARM, the first %.3f s after the first OFFBOARD HEARTBEAT\n",
              arms.size(), 1e-6 * double(arms[0]["t_us"].get<int64_t>() - offboard_heartbeat_us));
}

TEST_F(BridgePeer, PilotTakeover) {
  const PeerRun r = run({"pilot-takeover", {"--after", "2"}, {}, 7.0});
  ASSERT_NO_FATAL_FAILURE(expectSound(r));
  const json& rep = r.report;
  ASSERT_FALSE(rep["offboard_entered_us"].is_null()) << r.statusTrail();
  ASSERT_FALSE(rep["offboard_left_us"].is_null());
  EXPECT_EQ(rep["final_mode"], "POSCTL");
  const int64_t left_us = rep["offboard_left_us"];
  const double after_s = 1e-6 * double(rep["end_mono_us"].get<int64_t>() - left_us);
  EXPECT_GE(after_s, 3.0) << "watched long enough after the takeover";
  // Commands went on all along: the bridge had every reason to ask, and must not.
  EXPECT_GT(r.commands_us.back(), rep["end_mono_us"].get<int64_t>() - 200'000);
  EXPECT_EQ(rep["do_set_mode_after_offboard_left"], 0) << rep["commands"].dump();
  for (const auto& c : rep["commands"])
    EXPECT_LT(c["t_us"].get<int64_t>(), left_us) << "a COMMAND_LONG after the pilot took over: " << c.dump();
  const auto released = r.firstStatusWithState("released", left_us);
  ASSERT_TRUE(released) << r.statusTrail();
  // The fake's next HEARTBEAT (<= 1 s) and the bridge's next heartbeat (<= 1 s; its detail is
  // made right before it is sent), with a margin for a loaded machine.
  EXPECT_LE(1e-6 * double(*released - left_us), 2.4);
  const Status* last = r.lastStatus();
  EXPECT_EQ(last->state(), "released") << last->status.detail;
  EXPECT_EQ(detailValue(last->status.detail, "mode"), "POSCTL");
  EXPECT_EQ(detailValue(last->status.detail, "released"), "1");
  EXPECT_EQ(r.lastRunningStatus()->status.state, glint::status_t::STATE_DEGRADED);
  std::printf("[ bridge_peer ] takeover: released %.2f s after POSCTL, watched %.1f s more, %zu DO_SET_MODE in all\n",
              1e-6 * double(*released - left_us), after_s, r.commandsWith(kDoSetMode).size());
}

TEST_F(BridgePeer, Failsafe) {
  const PeerRun r = run({"failsafe", {"--after", "1.5", "--dropout", "0.8"}, {}, 7.0});
  ASSERT_NO_FATAL_FAILURE(expectSound(r));
  const json& rep = r.report;
  ASSERT_FALSE(rep["offboard_entered_us"].is_null()) << r.statusTrail();
  ASSERT_EQ(rep["failsafes"].size(), 1u) << rep["failsafes"].dump();
  ASSERT_FALSE(rep["offboard_left_us"].is_null());
  const int64_t left_us = rep["offboard_left_us"];
  EXPECT_EQ(rep["failsafes"][0]["t_us"], left_us);
  const double tripped_s = 1e-6 * double(left_us - rep["dropout"]["from_us"].get<int64_t>());
  // 0.5 s after the last setpoint acted on (up to one stream period before the dropout began).
  EXPECT_NEAR(tripped_s, 0.5, 0.15) << "the fake's offboard-loss failsafe, 0.5 s into the dropout";
  EXPECT_EQ(rep["final_mode"], "AUTO.LOITER");
  EXPECT_GE(1e-6 * double(rep["end_mono_us"].get<int64_t>() - left_us), 3.0);
  EXPECT_GT(r.commands_us.back(), rep["end_mono_us"].get<int64_t>() - 200'000) << "commands went on all along";
  EXPECT_EQ(rep["do_set_mode_after_offboard_left"], 0) << rep["commands"].dump();
  for (const auto& c : rep["commands"])
    EXPECT_LT(c["t_us"].get<int64_t>(), left_us) << "a COMMAND_LONG after the failsafe: " << c.dump();
  const auto released = r.firstStatusWithState("released", left_us);
  ASSERT_TRUE(released) << r.statusTrail();
  const Status* last = r.lastStatus();
  EXPECT_EQ(last->state(), "released") << last->status.detail;
  EXPECT_EQ(detailValue(last->status.detail, "mode"), "AUTO.LOITER");
  std::printf("[ bridge_peer ] failsafe: LOITER %.2f s into the dropout, released %.2f s later; %zu DO_SET_MODE in all\n",
              tripped_s, 1e-6 * double(*released - left_us), r.commandsWith(kDoSetMode).size());
}

TEST_F(BridgePeer, StoppedCommandStream) {
  // CMD_VEL_0 for the first 3 s (OFFBOARD is engaged by ~2.2 s at the latest: the fake's HEARTBEAT
  // after the bridge's 0.25 s of stream), then none for 4.5 s, then again to the end.
  constexpr int64_t kStopAfterUs = 3'000'000, kPauseUs = 4'500'000;
  int64_t stop_us = -1;
  const CommandPlan plan = [&](const PeerRun& so_far, int64_t now) {
    if (stop_us < 0 && now >= so_far.bridge_started_us + kStopAfterUs) stop_us = now;
    return stop_us < 0 || now >= stop_us + kPauseUs;
  };
  const PeerRun r = run({"handshake", {}, {}, 10.5, plan});
  ASSERT_NO_FATAL_FAILURE(expectSound(r));
  const json& rep = r.report;
  ASSERT_GT(stop_us, 0) << r.statusTrail();
  int64_t last_before_us = -1, resume_us = -1;
  for (int64_t t : r.commands_us) {
    if (t < stop_us) last_before_us = t;
    if (t >= stop_us + kPauseUs && resume_us < 0) resume_us = t;
  }
  ASSERT_GT(last_before_us, 0);
  ASSERT_GT(resume_us, 0);
  ASSERT_FALSE(rep["offboard_entered_us"].is_null()) << r.statusTrail();
  ASSERT_LT(rep["offboard_entered_us"].get<int64_t>(), stop_us) << "OFFBOARD only after the commands stopped";

  // The stream never stops (zero velocity once the command is 0.5 s old): the fake's
  // offboard-loss failsafe never trips.
  EXPECT_TRUE(rep["failsafes"].empty()) << rep["failsafes"].dump();
  EXPECT_LT(rep["setpoint_gap_max_us"].get<int64_t>(), 200'000);
  expectSetpointRate(r);
  int nonzero_in_pause = 0, zero_in_pause = 0;
  const auto& tl = rep["setpoint_timeline"];
  for (std::size_t k = 0; k < tl.size(); ++k) {
    const int64_t from = tl[k]["t_us"], until = k + 1 < tl.size() ? tl[k + 1]["t_us"].get<int64_t>() : INT64_MAX;
    // A value in force during [last command + 0.6 s, resume].
    if (until <= last_before_us + 600'000 || from >= resume_us) continue;
    const bool zero = tl[k]["vx"] == 0 && tl[k]["vy"] == 0 && tl[k]["vz"] == 0 && tl[k]["yaw_rate"] == 0;
    ++(zero ? zero_in_pause : nonzero_in_pause);
  }
  EXPECT_EQ(nonzero_in_pause, 0) << "a velocity still commanded 0.6 s after the last command: " << tl.dump();
  EXPECT_GE(zero_in_pause, 1);

  // The bridge asks for hold itself, hold_after (3 s) after the last command ...
  const auto modes = r.commandsWith(kDoSetMode);
  std::optional<json> hold, back;
  for (const auto& c : modes) {
    if (!hold && c["params"][1] == 4.0 && c["params"][2] == 3.0) hold = c;
    if (hold && !back && c["params"][1] == 6.0 && c["t_us"].get<int64_t>() > (*hold)["t_us"].get<int64_t>()) back = c;
  }
  ASSERT_TRUE(hold) << "no DO_SET_MODE(AUTO.LOITER): " << rep["commands"].dump() << "\n" << r.statusTrail();
  const double hold_after_s = 1e-6 * double((*hold)["t_us"].get<int64_t>() - last_before_us);
  EXPECT_GE(hold_after_s, 2.95);
  EXPECT_LE(hold_after_s, 3.5);
  EXPECT_EQ((*hold)["result"], 0);
  ASSERT_TRUE(r.firstStatusWithState("holding")) << r.statusTrail();
  // ... and, having left offboard itself, takes it back when commands return.
  ASSERT_TRUE(back) << "no DO_SET_MODE(OFFBOARD) after the commands returned: " << rep["commands"].dump();
  const double back_s = 1e-6 * double((*back)["t_us"].get<int64_t>() - resume_us);
  EXPECT_GE(back_s, -0.05);
  EXPECT_LE(back_s, 0.5);
  EXPECT_EQ((*back)["result"], 0);
  EXPECT_EQ(rep["final_mode"], "OFFBOARD");
  EXPECT_EQ(r.lastStatus()->state(), "offboard") << r.lastStatus()->status.detail;
  std::printf("[ bridge_peer ] stopped commands: zero setpoints in the pause, hold asked %.2f s after the last "
              "command, OFFBOARD asked %.2f s after they returned; longest setpoint gap %.0f ms\n",
              hold_after_s, back_s, 1e-3 * rep["setpoint_gap_max_us"].get<double>());
}

TEST_F(BridgePeer, SilentAutopilot) {
  const PeerRun r = run({"silent", {"--after", "3.5"}, {}, 7.0});
  ASSERT_NO_FATAL_FAILURE(expectSound(r));
  const json& rep = r.report;
  ASSERT_FALSE(rep["heartbeats_stopped_us"].is_null());
  const int64_t last_hb_us = rep["last_heartbeat_sent_us"], end_us = rep["end_mono_us"];
  EXPECT_GE(rep["last_telemetry_us"].get<int64_t>(), end_us - 100'000) << "telemetry went on";
  expectSetpointRate(r);  // the stream goes on while the autopilot is lost
  ASSERT_FALSE(r.odom.empty());
  int before = 0, after = 0;
  int64_t last_odom_us = 0;
  for (const auto& h : r.odom) {
    (h.at_us <= last_hb_us ? before : after)++;
    last_odom_us = std::max(last_odom_us, h.at_us);
  }
  EXPECT_GE(before, 100);
  const double stop_s = 1e-6 * double(last_odom_us - last_hb_us);
  EXPECT_LE(stop_s, 2.0) << "ODOM_0 went on after the HEARTBEATs stopped";
  EXPECT_GE(stop_s, 1.0) << "ODOM_0 stopped before the 1.5 s heartbeat timeout";
  EXPECT_GE(1e-6 * double(end_us - last_odom_us), 1.5) << "and stays stopped";
  const auto lost = r.firstStatusWithState("lost", last_hb_us);
  ASSERT_TRUE(lost) << r.statusTrail();
  // The 1.5 s timeout and the next heartbeat (<= 1 s), with a margin for a loaded machine.
  EXPECT_LE(1e-6 * double(*lost - last_hb_us), 1.5 + 1.4);
  const Status* last = r.lastStatus();
  EXPECT_NE(last->status.detail.find("autopilot lost"), std::string::npos) << last->status.detail;
  EXPECT_EQ(last->state(), "lost");
  EXPECT_EQ(detailValue(last->status.detail, "lost"), "1");
  EXPECT_EQ(r.lastRunningStatus()->status.state, glint::status_t::STATE_DEGRADED);
  std::printf("[ bridge_peer ] silent: last ODOM_0 %.3f s after the last HEARTBEAT (%d after it), \"lost\" in the "
              "status %.2f s after it\n",
              stop_s, after, 1e-6 * double(*lost - last_hb_us));
}
