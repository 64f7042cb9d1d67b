// UwbProcess (uwb/uwb_process.cpp) in this process, over memq://: a capture file written with our
// encoder, played fast, reaches UWB_RANGE exactly (module time + offset, this aircraft as sender
// and initiator with its own tag, the node map's aircraft and tags; zero distances, this
// aircraft's own node and unmapped nodes refused) and stops the process at its end; the last
// heartbeat's detail counts it all. The options and the driver configuration they give, and the
// clear errors for a bad node map, a missing device and no --id.
#include <gtest/gtest.h>
#include <unistd.h>

#include <glint/status_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "uwb/linktrack.hpp"
#include "uwb/uwb_process.hpp"

namespace fs = std::filesystem;
namespace lt = glint::linktrack;
using glint::uwb::UwbSettings;

namespace {

constexpr int kSelf = 4;
constexpr int64_t kOffsetUs = 1'700'000'000'000'000;

struct ExpectedRange {
  int64_t utime;
  int responder, tag;
  double range_m;
};

// 20 frames at 20 Hz of module time: node 1 (aircraft 1), node 2 (aircraft 2, tag 3; a zero
// distance every fourth frame), node 5 (this aircraft: refused) and node 9 (not in the map).
std::string writeCapture(std::vector<ExpectedRange>* expected) {
  const fs::path path = fs::path(::testing::TempDir()) / ("glint_uwb_process_" + std::to_string(getpid()) + ".linktrack");
  std::ofstream out(path, std::ios::binary);
  for (int k = 0; k < 20; ++k) {
    lt::LinkTrackFrame f;
    f.type = k % 2 ? lt::FrameType::kNodeFrame3 : lt::FrameType::kNodeFrame2;
    f.role = lt::role::kTag;
    f.system_time_ms = 1000 + 50 * static_cast<uint32_t>(k);
    f.local_time_ms = f.system_time_ms + 17;
    f.supply_voltage_v = 5.0;
    const double d1_m = 2.0 + 0.125 * k, d2_m = k % 4 == 1 ? 0.0 : 7.5 - 0.25 * k;
    for (const auto& [node, d_m] : std::vector<std::pair<int, double>>{{1, d1_m}, {2, d2_m}, {5, 3.0}, {9, 4.0}}) {
      lt::LinkTrackNode n;
      n.role = lt::role::kAnchor;
      n.id = static_cast<uint8_t>(node);
      n.distance_m = d_m;
      n.fp_rssi_dbm = -85.0;
      n.rx_rssi_dbm = -80.0;
      f.nodes.push_back(n);
    }
    const int64_t utime = int64_t{f.system_time_ms} * 1000 + kOffsetUs;
    expected->push_back({utime, 1, -1, d1_m});
    if (d2_m > 0) expected->push_back({utime, 2, 3, d2_m});
    const auto bytes = lt::encodeFrame(f);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  return path.string();
}

glint::runtime::ProcessOptions options(int id) {
  glint::runtime::ProcessOptions o;
  o.lcm_url = "memq://";
  o.id = id;
  o.log_level = "warn";
  return o;
}

UwbSettings captureSettings(const std::string& path) {
  UwbSettings s;
  s.device = path;
  s.fast = true;
  s.clock = "device";
  s.clock_offset_us = kOffsetUs;
  s.node_map = "1:1,2:2/3,5:4";
  s.own_tag = 2;
  return s;
}

// The command line "glint-uwb ARGS..." parsed into app (CLI11 throws on a bad one).
void parseArgs(CLI::App& app, std::vector<std::string> args) {
  args.insert(args.begin(), "glint-uwb");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
}

}  // namespace

TEST(UwbProcessInProcess, FastCaptureReachesUwbRangeExactlyAndStopsAtItsEnd) {
  std::vector<ExpectedRange> expected;
  const std::string path = writeCapture(&expected);
  ASSERT_EQ(expected.size(), 35u);  // 20 + 15 (five zeros refused)
  glint::runtime::Process process("glint-uwb", options(kSelf));
  std::vector<glint::uwb_range_t> ranges;
  process.bus().subscribe<glint::uwb_range_t>(
      "UWB_RANGE", [&](const glint::uwb_range_t& m, const std::string&) { ranges.push_back(m); }, 1000);
  std::vector<glint::status_t> beats;
  process.bus().subscribe<glint::status_t>(
      "STATUS_UWB_4", [&](const glint::status_t& m, const std::string&) { beats.push_back(m); }, 100);
  glint::uwb::UwbProcess uwb(process, captureSettings(path));
  const auto started = std::chrono::steady_clock::now();
  EXPECT_EQ(process.run(), 0);  // the end of the capture stops it
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(3));
  while (process.bus().spinOnce(0) > 0) {
  }
  ASSERT_EQ(ranges.size(), expected.size());
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const auto& m = ranges[k];
    const auto& e = expected[k];
    EXPECT_EQ(m.utime, e.utime) << k;
    EXPECT_EQ(m.sender_id, kSelf);
    EXPECT_EQ(m.initiator_id, kSelf);
    EXPECT_EQ(m.initiator_tag, 2);
    EXPECT_EQ(m.responder_id, e.responder) << k;
    EXPECT_EQ(m.responder_tag, e.tag) << k;
    EXPECT_NEAR(m.range_m, e.range_m, 5e-4) << k;  // the frame's mm
  }
  EXPECT_EQ(uwb.published(), 35);
  EXPECT_EQ(uwb.driver().counts().frames, 20u);
  ASSERT_FALSE(beats.empty());
  const std::string d = beats.back().detail;  // the stopping heartbeat
  EXPECT_EQ(beats.back().state, glint::status_t::STATE_STOPPING);
  for (const char* part : {"frames=20 ", "nf2=10 ", "nf3=10 ", "ranges=35 ", "checksum_failures=0 ", "unmapped=40 ",
                           "out_of_bounds=5 ", "clock=device ", "capture=done", " n1=20/", " n2=15/", " n2_refused=5 "})
    EXPECT_NE(d.find(part), std::string::npos) << part << " not in: " << d;
  EXPECT_EQ(d.find("clock_offset_us="), std::string::npos) << "host clock only";
  EXPECT_EQ(d.find("device gone"), std::string::npos);
  fs::remove(path);
}

TEST(UwbProcessInProcess, OptionsAndTheDriverConfigurationTheyGive) {
  CLI::App app;
  UwbSettings s;
  glint::uwb::addUwbOptions(app, s);
  parseArgs(app, {"--device", "/dev/ttyUSB3", "--baud", "115200", "--fast", "--clock", "device", "--clock-offset-us",
                  "-5", "--node-map", "7:1/2,8:6", "--own-tag", "3", "--silent-after", "0.2"});
  EXPECT_EQ(s.device, "/dev/ttyUSB3");
  EXPECT_EQ(s.baud, 115200);
  EXPECT_TRUE(s.fast);
  EXPECT_EQ(s.clock, "device");
  EXPECT_EQ(s.clock_offset_us, -5);
  EXPECT_EQ(s.own_tag, 3);
  EXPECT_DOUBLE_EQ(s.silent_after_s, 0.2);
  const glint::uwb::UwbDriverConfig c = glint::uwb::driverConfig(s, 6);
  EXPECT_EQ(c.own_aircraft_id, 6);
  EXPECT_EQ(c.node_map, (glint::uwb::NodeMap{{7, {1, 2}}, {8, {6, -1}}}));
  EXPECT_EQ(c.clock.mode, glint::sanity::ClockMode::kDevice);
  EXPECT_EQ(c.clock.device_offset_us, -5);
  EXPECT_DOUBLE_EQ(c.silent_after_s, 0.2);
  EXPECT_EQ(glint::uwb::driverConfig(UwbSettings{}, 1).clock.mode, glint::sanity::ClockMode::kHost);

  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {},                                       // --device is required
           {"--device", "x", "--baud", "12345"},     // not a serial rate
           {"--device", "x", "--clock", "gps"},
           {"--device", "x", "--own-tag", "1024"},   // above the tag ids
           {"--device", "x", "--silent-after", "0.01"}}) {
    CLI::App a;
    UwbSettings t;
    glint::uwb::addUwbOptions(a, t);
    EXPECT_THROW(parseArgs(a, bad), CLI::ParseError) << (bad.empty() ? "(none)" : bad.back());
  }
  UwbSettings bad_map;
  bad_map.node_map = "1:1,1:2";
  try {
    (void)glint::uwb::driverConfig(bad_map, 0);
    ADD_FAILURE() << "a node given twice was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--node-map: node 1 given twice");
  }
}

TEST(UwbProcessInProcess, NoIdOrNoDeviceIsAClearError) {
  std::vector<ExpectedRange> expected;
  const std::string path = writeCapture(&expected);
  {
    glint::runtime::Process process("glint-uwb", options(-1));
    try {
      glint::uwb::UwbProcess uwb(process, captureSettings(path));
      ADD_FAILURE() << "started without --id";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "glint-uwb needs --id");
    }
  }
  glint::runtime::Process process("glint-uwb", options(kSelf));
  UwbSettings missing;
  missing.device = "/dev/glint-no-such-tty";
  try {
    glint::uwb::UwbProcess uwb(process, missing);
    ADD_FAILURE() << "started without a device";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/glint-no-such-tty"), std::string::npos) << e.what();
  }
  fs::remove(path);
}
