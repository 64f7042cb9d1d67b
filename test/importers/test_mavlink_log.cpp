// glint-import mavlink: a telemetry log with every message type glint lists (two aircraft, a
// ground station, an unknown message, garbage and a damaged frame between records) becomes the
// ODOM_<i> the live bridge publishes; a raw capture the same on the autopilot's clock.
#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "autopilot/frames.hpp"
#include "autopilot/mavlink_codec.hpp"
#include "importers/mavlink_log.hpp"
#include "runtime/log_file.hpp"

namespace mav = glint::mavlink;
namespace ap = glint::autopilot;
namespace fs = std::filesystem;

namespace {

constexpr int64_t kStartUs = 1'766'000'000'000'000;  // a Unix time in µs (Dec 2025)

struct Capture {
  std::vector<uint8_t> tlog, raw;
  void add(int64_t stamp_us, const std::vector<uint8_t>& frame) {
    for (int k = 7; k >= 0; --k) tlog.push_back(static_cast<uint8_t>((static_cast<uint64_t>(stamp_us) >> (8 * k)) & 0xFF));
    tlog.insert(tlog.end(), frame.begin(), frame.end());
    raw.insert(raw.end(), frame.begin(), frame.end());
  }
  void garbage(const std::vector<uint8_t>& bytes) {
    tlog.insert(tlog.end(), bytes.begin(), bytes.end());
    raw.insert(raw.end(), bytes.begin(), bytes.end());
  }
};

mav::Heartbeat px4Heartbeat() {
  mav::Heartbeat hb;
  hb.type = mav::mav_type::kQuadrotor;
  hb.autopilot = mav::mav_autopilot::kPx4;
  hb.base_mode = mav::mav_mode_flag::kCustomModeEnabled | mav::mav_mode_flag::kSafetyArmed;
  hb.custom_mode = ap::px4::kOffboard;
  return hb;
}

// 20 s of two aircraft: system 1 streams LOCAL_POSITION_NED + ATTITUDE + DISTANCE_SENSOR at 50 Hz
// and falls silent (no HEARTBEAT) between 8 and 11 s; system 3 streams ODOMETRY at 30 Hz; a
// ground station (255) commands; every other listed type and an unknown one appear.
Capture makeCapture(int* lpn_sent, int* odometry_sent) {
  Capture c;
  mav::Encoder a1(1, 1), a3(3, 1), gcs(255, 190);
  *lpn_sent = *odometry_sent = 0;
  const int64_t boot1_us = 5'000'000, boot3_us = 40'000'000;  // the autopilots' time since boot at the start
  for (int64_t t_us = 0; t_us <= 20'000'000; t_us += 1000) {
    const int64_t stamp = kStartUs + t_us + 2000;  // received 2 ms after the sample
    const bool silent1 = t_us >= 8'000'000 && t_us < 11'000'000;
    if (t_us % 1'000'000 == 0) {
      if (!silent1) c.add(stamp, a1.encode(px4Heartbeat()));
      c.add(stamp, a3.encode(px4Heartbeat()));
      mav::SysStatus s; s.voltage_battery = 15800; s.battery_remaining = 80;
      c.add(stamp, a1.encode(s));
      mav::ExtendedSysState e; e.landed_state = mav::mav_landed_state::kInAir;
      c.add(stamp, a1.encode(e));
      mav::Heartbeat g; g.type = mav::mav_type::kGcs; g.autopilot = mav::mav_autopilot::kInvalid;
      c.add(stamp, gcs.encode(g));
    }
    if (t_us % 20'000 == 0) {
      const auto boot_ms = static_cast<uint32_t>((boot1_us + t_us) / 1000);
      mav::DistanceSensor d;
      d.time_boot_ms = boot_ms; d.min_distance = 10; d.max_distance = 4000; d.current_distance = 150;
      d.orientation = mav::mav_sensor_orientation::kPitch270;
      c.add(stamp, a1.encode(d));
      mav::Attitude att;
      att.time_boot_ms = boot_ms; att.yaw = 0.5f; att.yawspeed = 0.1f;
      c.add(stamp, a1.encode(att));
      mav::LocalPositionNed p;
      p.time_boot_ms = boot_ms; p.x = 0.01f * static_cast<float>(t_us / 20'000); p.z = -1.5f; p.vx = 0.5f; p.vy = 0.25f;
      c.add(stamp, a1.encode(p));
      ++*lpn_sent;
    }
    if (t_us % 33'000 == 0) {
      mav::Odometry o;
      o.time_usec = static_cast<uint64_t>(boot3_us + t_us);
      o.frame_id = mav::mav_frame::kLocalNed;
      o.child_frame_id = mav::mav_frame::kLocalNed;
      o.q = {1, 0, 0, 0};
      o.vx = -0.3f; o.z = -2.0f;
      c.add(stamp, a3.encode(o));
      ++*odometry_sent;
    }
    if (t_us % 100'000 == 0) {
      mav::SetPositionTargetLocalNed sp; sp.target_system = 1; sp.vx = 0.5f;
      sp.type_mask = mav::position_target_mask::kVelocityAndYawRate;
      c.add(stamp, gcs.encode(sp));
    }
    if (t_us == 2'000'000) {
      mav::CommandLong cmd; cmd.command = mav::mav_cmd::kDoSetMode; cmd.target_system = 1; cmd.param1 = 1; cmd.param2 = 6;
      c.add(stamp, gcs.encode(cmd));
      mav::CommandAck ack; ack.command = mav::mav_cmd::kDoSetMode; ack.target_system = 255;
      c.add(stamp, a1.encode(ack));
      mav::StatusText text; text.severity = mav::mav_severity::kInfo; text.setText("Offboard mode");
      c.add(stamp, a1.encode(text));
      const uint8_t payload[3] = {1, 2, 3};
      c.add(stamp, a1.frameV2(9000, 0x42, payload, 3));  // a message glint does not know
      c.garbage({0xFD, 0x03, 0x77, 0x00, 0x12, 0x34});    // garbage between records
      auto damaged = a1.encode(mav::Attitude{});
      damaged[10] ^= 0x5A;
      c.add(stamp, damaged);
    }
  }
  return c;
}

std::map<std::string, std::vector<glint::odometry_t>> readOdometry(const std::string& path) {
  std::map<std::string, std::vector<glint::odometry_t>> out;
  glint::runtime::LogReader reader(path);
  glint::runtime::LogRecord r;
  while (reader.next(&r)) {
    glint::odometry_t m;
    EXPECT_GE(m.decode(r.data.data(), 0, static_cast<int>(r.data.size())), 0);
    EXPECT_EQ(r.timestamp_us, m.utime);  // log time = message time
    out[r.channel].push_back(m);
  }
  return out;
}

std::string writeFile(const std::string& name, const std::vector<uint8_t>& bytes) {
  const auto path = (fs::temp_directory_path() / name).string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
  return path;
}

}  // namespace

TEST(MavlinkImport, TlogWithEveryListedMessageType) {
  int lpn = 0, odo = 0;
  const Capture c = makeCapture(&lpn, &odo);
  const auto in = writeFile("glint_mavlink_import.tlog", c.tlog);
  const auto out = (fs::temp_directory_path() / "glint_mavlink_import.lcmlog").string();
  glint::importers::MavlinkImportOptions options;
  options.aircraft = {{3, 7}};
  const auto report = glint::importers::importMavlinkLog(in, options, out);

  for (const char* name : {"HEARTBEAT", "SYS_STATUS", "ATTITUDE", "LOCAL_POSITION_NED", "ODOMETRY", "DISTANCE_SENSOR",
                           "COMMAND_LONG", "COMMAND_ACK", "SET_POSITION_TARGET_LOCAL_NED", "EXTENDED_SYS_STATE",
                           "STATUSTEXT"})
    EXPECT_GT(report.messages.count(name) ? report.messages.at(name) : 0, 0) << name;
  EXPECT_EQ(report.parser.crc_errors, 1u);
  EXPECT_EQ(report.parser.unknown_ids, 1u);
  EXPECT_GT(report.records_corrupt, 0);

  const auto odom = readOdometry(out);
  ASSERT_EQ(odom.count("ODOM_0"), 1u);
  ASSERT_EQ(odom.count("ODOM_7"), 1u);  // system 3 mapped to aircraft 7
  // System 1: every LOCAL_POSITION_NED but those while it was lost (its last HEARTBEAT before the
  // silence at 7 s, lost 1.5 s later: 8.5 s .. 11 s, when it beats again).
  const auto& o0 = odom.at("ODOM_0");
  const int lost_samples = static_cast<int>((11'000'000 - 8'500'000) / 20'000);
  EXPECT_NEAR(static_cast<int>(o0.size()), lpn - lost_samples, 2);
  EXPECT_EQ(report.autopilot_lost.at(0), 1);
  for (const auto& m : o0) {
    EXPECT_NEAR(m.vel_mps[0], 0.5, 1e-6);
    EXPECT_NEAR(m.vel_mps[1], -0.25, 1e-6);
    EXPECT_NEAR(m.height_m, 1.5, 1e-9);   // the range finder, level
    EXPECT_NEAR(m.yaw_rad, -0.5, 1e-6);
    EXPECT_NEAR(m.yaw_rate_radps, -0.1, 1e-6);
  }
  bool gap = false;
  for (std::size_t k = 1; k < o0.size(); ++k) gap = gap || o0[k].utime - o0[k - 1].utime > 1'000'000;
  EXPECT_TRUE(gap);
  // On the tlog's clock: the receipt time of the lowest-latency sample (2 ms after the sample).
  EXPECT_NEAR(static_cast<double>(o0.front().utime - kStartUs), 2000.0, 1.0);
  const auto& o7 = odom.at("ODOM_7");
  EXPECT_EQ(static_cast<int>(o7.size()), odo);
  for (const auto& m : o7) {
    EXPECT_NEAR(m.vel_mps[0], -0.3, 1e-6);
    EXPECT_NEAR(m.height_m, 2.0, 1e-6);  // no range finder: -z
  }
  EXPECT_EQ(report.odometry.at(7), odo);
}

TEST(MavlinkImport, RawCaptureOnTheAutopilotsClock) {
  int lpn = 0, odo = 0;
  const Capture c = makeCapture(&lpn, &odo);
  const auto in = writeFile("glint_mavlink_import.bin", c.raw);
  const auto out = (fs::temp_directory_path() / "glint_mavlink_import_raw.lcmlog").string();
  glint::importers::MavlinkImportOptions options;
  options.format = glint::importers::MavlinkCapture::kRaw;
  const auto report = glint::importers::importMavlinkLog(in, options, out);
  const auto odom = readOdometry(out);
  ASSERT_EQ(odom.count("ODOM_0"), 1u);
  ASSERT_EQ(odom.count("ODOM_2"), 1u);  // system 3, default id 3 - 1
  EXPECT_EQ(odom.at("ODOM_0").front().utime, 5'000'000);  // system 1's boot time of its first sample
  EXPECT_EQ(static_cast<int>(odom.at("ODOM_2").size()), odo);
  EXPECT_EQ(report.parser.crc_errors, 1u);
}

TEST(MavlinkImport, AircraftMapIsChecked) {
  EXPECT_EQ(glint::importers::parseAircraftMap("1:0,2:5").at(2), 5);
  EXPECT_THROW(glint::importers::parseAircraftMap("1:0,1:2"), std::invalid_argument);
  EXPECT_THROW(glint::importers::parseAircraftMap("0:1"), std::invalid_argument);
  EXPECT_THROW(glint::importers::parseAircraftMap("1:2000"), std::invalid_argument);
  EXPECT_THROW(glint::importers::parseAircraftMap("x"), std::invalid_argument);
  EXPECT_TRUE(glint::importers::parseAircraftMap("").empty());
}
