// The UWB driver (uwb/uwb_driver.hpp) on hand-built LinkTrack frames, the capture file's pacing
// (uwb/uwb_source.hpp), and glint-uwb end to end: a capture file written with our encoder, and a
// pseudo-terminal, both to UWB_RANGE over udpm inside the test's private network namespace.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <glint/status_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "process_harness.hpp"
#include "runtime/process.hpp"
#include "uwb/linktrack.hpp"
#include "uwb/uwb_driver.hpp"
#include "uwb/uwb_source.hpp"

namespace {

using glint::linktrack::FrameType;
using glint::linktrack::LinkTrackFrame;
using glint::linktrack::LinkTrackNode;
using glint::uwb::RadioState;
using glint::uwb::UwbDriver;
using glint::uwb::UwbDriverConfig;
using namespace std::chrono_literals;

struct N {
  int id;
  double d;
  double fp = -85.0, rx = -80.0;
};

LinkTrackFrame frame(uint32_t system_ms, const std::vector<N>& nodes, FrameType type = FrameType::kNodeFrame2) {
  LinkTrackFrame f;
  f.type = type;
  f.role = glint::linktrack::role::kTag;
  f.id = 0;
  f.system_time_ms = system_ms;
  f.local_time_ms = system_ms + 17;
  f.supply_voltage_v = 5.0;
  for (const N& n : nodes) {
    LinkTrackNode b;
    b.role = glint::linktrack::role::kAnchor;
    b.id = static_cast<uint8_t>(n.id);
    b.distance_m = n.d;
    b.fp_rssi_dbm = n.fp;
    b.rx_rssi_dbm = n.rx;
    f.nodes.push_back(b);
  }
  return f;
}

UwbDriverConfig deviceClock(int64_t offset_us = 0) {
  UwbDriverConfig c;
  c.clock.mode = glint::sanity::ClockMode::kDevice;
  c.clock.device_offset_us = offset_us;
  return c;
}

void feed(UwbDriver& driver, const LinkTrackFrame& f, int64_t receive_us) {
  driver.onBytes(glint::linktrack::encodeFrame(f), receive_us);
}

TEST(UwbDriver, DefaultMapNodeIdIsAircraftNoTags) {
  UwbDriver driver(deviceClock());
  feed(driver, frame(1000, {{2, 3.5, -84.0, -79.5}, {5, 10.25}}), 0);
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[0].responder_id, 2);
  EXPECT_EQ(ranges[0].responder_tag, -1);
  EXPECT_DOUBLE_EQ(ranges[0].range_m, 3.5);
  EXPECT_DOUBLE_EQ(ranges[0].fp_rssi_dbm, -84.0);
  EXPECT_DOUBLE_EQ(ranges[0].rx_rssi_dbm, -79.5);
  EXPECT_EQ(ranges[0].utime, 1'000'000);
  EXPECT_EQ(ranges[1].responder_id, 5);
  EXPECT_DOUBLE_EQ(ranges[1].range_m, 10.25);
  EXPECT_EQ(driver.counts().ranges, 2);
  EXPECT_EQ(driver.counts().refused, 0);
  EXPECT_TRUE(driver.takeRanges().empty());
}

TEST(UwbDriver, NodeMapGivesAircraftAndTagsAndRefusesOthers) {
  UwbDriverConfig c = deviceClock();
  c.node_map = glint::uwb::parseNodeMap("2:7/1,5:9,8:3/0");
  c.own_aircraft_id = 3;
  UwbDriver driver(c);
  feed(driver, frame(500, {{2, 1.0}, {5, 2.0}, {6, 3.0}, {8, 4.0}}, FrameType::kNodeFrame3), 0);
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[0].responder_id, 7);
  EXPECT_EQ(ranges[0].responder_tag, 1);
  EXPECT_EQ(ranges[0].node_id, 2);
  EXPECT_EQ(ranges[1].responder_id, 9);
  EXPECT_EQ(ranges[1].responder_tag, -1);
  EXPECT_EQ(driver.counts().unmapped, 2) << "node 6 is not in the map, node 8 is this aircraft itself";
  EXPECT_EQ(driver.counts().refused, 2);
  EXPECT_EQ(driver.nodes().at(6).refused, 1);
  EXPECT_FALSE(driver.nodes().at(6).mapped);
  EXPECT_EQ(driver.nodes().at(2).ranges, 1);
}

TEST(UwbDriver, NodeMapParsing) {
  using glint::uwb::NodeTarget;
  const auto m = glint::uwb::parseNodeMap("0:0,255:1023/1023,12:4/2");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.at(0), (NodeTarget{0, -1}));
  EXPECT_EQ(m.at(255), (NodeTarget{1023, 1023}));
  EXPECT_EQ(m.at(12), (NodeTarget{4, 2}));
  EXPECT_TRUE(glint::uwb::parseNodeMap("").empty());
  for (const char* bad : {"1:2,1:3", "x:1", "256:1", "1:1024", "1:2/1024", "1", "1:", "1:2/", ",", "1:2,", "-1:2",
                          "1:2/-1", "1:2:3"})
    EXPECT_THROW(glint::uwb::parseNodeMap(bad), std::invalid_argument) << bad;
}

TEST(UwbDriver, RefusesDistancesOutOfBounds) {
  UwbDriver driver(deviceClock());
  feed(driver, frame(100, {{1, 0.0}, {2, -0.5}, {3, 1000.001}, {4, 1000.0}, {5, 0.001}, {6, -8388.0}}), 0);
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[0].responder_id, 4);
  EXPECT_DOUBLE_EQ(ranges[0].range_m, 1000.0);
  EXPECT_EQ(ranges[1].responder_id, 5);
  EXPECT_DOUBLE_EQ(ranges[1].range_m, 0.001);
  EXPECT_EQ(driver.counts().out_of_bounds, 4);
  EXPECT_EQ(driver.counts().refused, 4);
  for (int id : {1, 2, 3, 6}) EXPECT_EQ(driver.nodes().at(id).refused, 1) << id;
}

TEST(UwbDriver, RefusesTimeThatDoesNotAdvance) {
  UwbDriver driver(deviceClock());
  feed(driver, frame(100, {{1, 2.0}}), 0);
  feed(driver, frame(100, {{1, 2.1}}), 0);  // the same time
  feed(driver, frame(90, {{1, 2.2}}), 0);   // back (not a reboot)
  feed(driver, frame(110, {{1, 2.3}}), 0);
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_DOUBLE_EQ(ranges[1].range_m, 2.3);
  EXPECT_EQ(ranges[1].utime, 110'000);
  EXPECT_EQ(driver.counts().stale, 2);
  EXPECT_EQ(driver.counts().stale_frames, 2);
  EXPECT_EQ(driver.nodes().at(1).refused, 2);
}

TEST(UwbDriver, ModuleRebootStartsTheMappingAfresh) {
  UwbDriver driver(deviceClock(10'000'000));
  feed(driver, frame(100'000, {{1, 1.0}}), 0);
  feed(driver, frame(500, {{1, 1.0}}), 0);  // back by 99.5 s: a reboot, not a stale frame
  feed(driver, frame(600, {{1, 1.0}}), 0);
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 3u);
  EXPECT_EQ(ranges[1].utime, 10'500'000);
  EXPECT_EQ(ranges[2].utime, 10'600'000);
  EXPECT_EQ(driver.clock().resets(), 1);
  EXPECT_EQ(driver.counts().stale, 0);
}

TEST(UwbDriver, SystemTimeWrapsAroundU32) {
  UwbDriver driver(deviceClock());
  const uint32_t before = 0xFFFFFF00u;  // 256 ms before the wrap
  feed(driver, frame(before, {{1, 1.0}}), 0);
  feed(driver, frame(before + 200u, {{1, 1.0}}), 0);
  feed(driver, frame(before + 356u, {{1, 1.0}}), 0);  // wrapped: 100
  feed(driver, frame(1100u, {{1, 1.0}}), 0);
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 4u);
  const int64_t base = int64_t{0xFFFFFF00} * 1000;
  EXPECT_EQ(ranges[0].utime, base);
  EXPECT_EQ(ranges[1].utime, base + 200'000);
  EXPECT_EQ(ranges[2].utime, base + 356'000);
  EXPECT_EQ(ranges[3].utime, int64_t{0x100000000} * 1000 + 1'100'000);
  EXPECT_EQ(driver.counts().stale, 0);
}

TEST(UwbDriver, HostClockAcrossTheWrap) {
  UwbDriver driver(UwbDriverConfig{});
  const int64_t host0 = 1'700'000'000'000'000;
  for (int k = 0; k < 20; ++k) {
    const uint32_t t = 0xFFFFFC18u + static_cast<uint32_t>(k) * 100u;  // wraps after 10 frames
    feed(driver, frame(t, {{1, 1.0}}), host0 + k * 100'000 + 2000);
  }
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 20u);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(ranges[k].utime, host0 + k * 100'000 + 2000) << k;
}

TEST(UwbDriver, DeviceClockIsExactWithItsOffset) {
  UwbDriver driver(deviceClock(1'700'000'000'000'000));
  for (uint32_t t : {5u, 105u, 205u, 123456u}) feed(driver, frame(t, {{1, 1.0}}), 999);  // receive time ignored
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 4u);
  EXPECT_EQ(ranges[0].utime, 1'700'000'000'005'000);
  EXPECT_EQ(ranges[3].utime, 1'700'000'123'456'000);
}

// A module clock running 200 ppm fast or slow against the host, ranges at 10 Hz for 120 s, each
// delivered 1..5 ms late: the mapped time stays within a few ms of the true time plus the least
// latency (without following the drift it would be 24 ms off at the end).
TEST(UwbDriver, HostClockFollowsDrift) {
  for (double ppm : {200.0, -200.0}) {
    UwbDriver driver(UwbDriverConfig{});
    const int64_t host0 = 1'700'000'000'000'000;
    double worst_ms = 0.0;
    int64_t last = 0;
    for (int k = 0; k < 1200; ++k) {
      const int64_t true_us = k * 100'000;
      const auto module_ms = static_cast<uint32_t>(std::llround(5000.0 + 1e-3 * true_us * (1.0 + ppm * 1e-6)));
      const int64_t latency_us = 1000 + (k * 7 % 5) * 1000;
      feed(driver, frame(module_ms, {{1, 1.0}}), host0 + true_us + latency_us);
      const auto r = driver.takeRanges();
      ASSERT_EQ(r.size(), 1u);
      ASSERT_GT(r[0].utime, last);
      last = r[0].utime;
      if (k >= 50) worst_ms = std::max(worst_ms, std::abs(1e-3 * static_cast<double>(r[0].utime - (host0 + true_us + 1000))));
    }
    EXPECT_LT(worst_ms, 4.0) << ppm << " ppm";
  }
}

TEST(UwbDriver, RadioLostAfterSilence) {
  UwbDriverConfig c = deviceClock();
  c.silent_after_s = 1.0;
  UwbDriver driver(c);
  EXPECT_EQ(driver.tick(0), RadioState::kWaiting);
  EXPECT_EQ(driver.tick(900'000), RadioState::kWaiting);
  EXPECT_EQ(driver.tick(1'100'000), RadioState::kLost) << "never heard within --silent-after";
  feed(driver, frame(100, {{1, 1.0}}), 1'200'000);
  EXPECT_EQ(driver.radioState(), RadioState::kOk);
  EXPECT_EQ(driver.tick(2'100'000), RadioState::kOk);
  EXPECT_EQ(driver.tick(2'300'000), RadioState::kLost);
  EXPECT_EQ(driver.tick(5'000'000), RadioState::kLost);
  EXPECT_EQ(driver.counts().radio_lost, 2);
  feed(driver, frame(200, {{1, 1.0}}), 5'100'000);
  EXPECT_EQ(driver.tick(5'200'000), RadioState::kOk);
}

TEST(UwbDriver, SignalStatisticsPerNode) {
  UwbDriver driver(deviceClock());
  driver.report(0);
  // Node 1: rx - fp of 8, 2, 10, 0 dB: two of four above 6 dB.
  feed(driver, frame(100, {{1, 5.0, -88.0, -80.0}, {2, 6.0, -70.0, -70.0}}), 0);
  feed(driver, frame(200, {{1, 5.0, -82.0, -80.0}, {2, 0.0, -70.0, -70.0}}), 0);
  feed(driver, frame(300, {{1, 5.0, -90.0, -80.0}}), 0);
  feed(driver, frame(400, {{1, 5.0, -76.0, -76.0}}), 0);
  const auto& nodes = driver.report(2'000'000);
  const auto& n1 = nodes.at(1);
  EXPECT_EQ(n1.ranges, 4);
  EXPECT_EQ(n1.nlos, 2);
  EXPECT_DOUBLE_EQ(n1.nlosShare(), 0.5);
  EXPECT_DOUBLE_EQ(n1.meanRxDbm(), -79.0);
  EXPECT_DOUBLE_EQ(n1.meanGapDb(), 5.0);
  EXPECT_DOUBLE_EQ(n1.ranges_per_s, 2.0);
  const auto& n2 = nodes.at(2);
  EXPECT_EQ(n2.ranges, 1);
  EXPECT_EQ(n2.refused, 1);
  EXPECT_DOUBLE_EQ(n2.nlosShare(), 0.0);
  EXPECT_DOUBLE_EQ(driver.report(3'000'000).at(1).ranges_per_s, 0.0);
}

TEST(UwbDriver, BytesInPiecesWithGarbageAndDamage) {
  UwbDriver driver(deviceClock());
  std::vector<uint8_t> stream{0x00, 0x55, 0x13, 0x37};
  std::vector<LinkTrackFrame> sent;
  for (int k = 0; k < 30; ++k) {
    sent.push_back(frame(1000 + 50 * k, {{1, 1.0 + 0.001 * k}, {2, 20.0 - 0.001 * k}},
                         k % 2 ? FrameType::kNodeFrame3 : FrameType::kNodeFrame2));
    auto bytes = glint::linktrack::encodeFrame(sent.back());
    if (k == 7) bytes[bytes.size() / 2] ^= 0x40;  // damaged: its checksum fails
    stream.insert(stream.end(), bytes.begin(), bytes.end());
  }
  for (std::size_t at = 0; at < stream.size(); at += 7)
    driver.onBytes(stream.data() + at, std::min<std::size_t>(7, stream.size() - at), 0);
  driver.endOfInput(0);
  const auto ranges = driver.takeRanges();
  ASSERT_EQ(ranges.size(), 58u);
  EXPECT_EQ(driver.parserCounts().checksum_failures, 1u);
  EXPECT_EQ(driver.counts().frames, 29);
  EXPECT_DOUBLE_EQ(ranges[0].range_m, 1.0);
  EXPECT_EQ(ranges.back().utime, (1000 + 50 * 29) * 1000);
}

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + name + "_" + std::to_string(getpid()) + ".bin";
}

void writeFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

TEST(CaptureFile, ReleasesFramesAtTheirOwnPace) {
  std::vector<uint8_t> bytes;
  for (uint32_t t : {1000u, 1100u, 1350u, 1340u, 1400u}) {  // one step back: at once
    const auto b = glint::linktrack::encodeFrame(frame(t, {{1, 1.0}}));
    bytes.insert(bytes.end(), b.begin(), b.end());
  }
  const std::string path = tempPath("pace");
  writeFile(path, bytes);
  glint::uwb::CaptureFile paced(path, false);
  std::vector<uint32_t> got;
  auto take = [&](const LinkTrackFrame& f) { got.push_back(f.system_time_ms); };
  EXPECT_EQ(paced.release(5'000'000, 100, take), 1u);  // the first at once
  EXPECT_EQ(paced.release(5'099'000, 100, take), 0u);
  EXPECT_EQ(paced.waitUs(5'099'000), 1000);
  EXPECT_EQ(paced.release(5'100'000, 100, take), 1u);
  EXPECT_EQ(paced.release(5'349'999, 100, take), 0u);
  EXPECT_EQ(paced.release(5'350'000, 100, take), 2u) << "the frame stepping back comes at once";
  EXPECT_FALSE(paced.finished());
  EXPECT_EQ(paced.release(5'409'000, 100, take), 0u) << "60 ms after the one before the step back";
  EXPECT_EQ(paced.release(5'410'000, 100, take), 1u);
  EXPECT_TRUE(paced.finished());
  EXPECT_EQ(got, (std::vector<uint32_t>{1000, 1100, 1350, 1340, 1400}));

  glint::uwb::CaptureFile fast(path, true);
  EXPECT_EQ(fast.release(0, 3, take), 3u);
  EXPECT_EQ(fast.release(0, 100, take), 2u);
  EXPECT_TRUE(fast.finished());
  EXPECT_EQ(fast.counts().frames, 5u);
  std::remove(path.c_str());
}

// ---- glint-uwb end to end ----

struct Expected {
  int64_t utime;
  int responder, tag;
  int64_t range_mm;
};

// A capture: NodeFrame2 and 3 alternating, three mapped nodes and one unmapped, a few refused
// distances, garbage between frames; the ranges glint-uwb must publish (--clock device with an offset).
std::vector<uint8_t> captureBytes(int frames, uint32_t t0_ms, uint32_t step_ms, int64_t offset_us,
                                  std::vector<Expected>* expected) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> mm(1, 250'000);
  std::vector<uint8_t> bytes;
  const std::vector<std::tuple<int, int, int>> map{{1, 1, -1}, {2, 2, 3}, {3, 7, -1}};  // node, aircraft, tag
  for (int k = 0; k < frames; ++k) {
    const uint32_t t = t0_ms + static_cast<uint32_t>(k) * step_ms;
    std::vector<N> nodes;
    for (const auto& [node, aircraft, tag] : map) {
      const int d_mm = k % 10 == 3 && node == 2 ? 0 : mm(rng);  // a zero now and then: refused
      nodes.push_back(N{node, d_mm / 1000.0, -90.0 + 0.5 * (k % 20), -80.0});
      if (d_mm > 0)
        expected->push_back(Expected{static_cast<int64_t>(t) * 1000 + offset_us, aircraft, tag, d_mm});
    }
    nodes.push_back(N{9, 5.0});  // not in the map
    const auto b = glint::linktrack::encodeFrame(frame(t, nodes, k % 2 ? FrameType::kNodeFrame3 : FrameType::kNodeFrame2));
    bytes.insert(bytes.end(), b.begin(), b.end());
    if (k % 5 == 0) bytes.insert(bytes.end(), {0x55, 0x02, 0xff, 0x01, 0x00});  // garbage
  }
  return bytes;
}

struct Received {
  std::vector<glint::uwb_range_t> ranges;
  glint::status_t last_status{};
  int statuses = 0;
  int exit_code = -100;
  std::string log;
  double seconds = 0.0;
};

Received runUwb(const std::vector<std::string>& args, const std::string& log_path) {
  Received r;
  glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& m, const std::string&) {
    r.ranges.push_back(m);
  }, 100000);
  bus.subscribe<glint::status_t>("STATUS_UWB_4", [&](const glint::status_t& m, const std::string&) {
    r.last_status = m;
    ++r.statuses;
  }, 100);
  std::vector<std::string> argv{glint::testing::binDir() + "/glint-uwb", "--id", "4", "--lcm-url",
                                glint::testing::kTestLcmUrl};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto started = std::chrono::steady_clock::now();
  glint::testing::Child uwb(argv, log_path);
  const auto deadline = started + 20s;
  while (uwb.alive() && std::chrono::steady_clock::now() < deadline) bus.spinOnce(5);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto drain = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < drain) bus.spinOnce(5);
  r.exit_code = uwb.stop(500ms);
  r.log = uwb.output();
  return r;
}

void expectExactly(const Received& r, const std::vector<Expected>& expected) {
  ASSERT_EQ(r.ranges.size(), expected.size()) << r.log;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const auto& m = r.ranges[k];
    const auto& e = expected[k];
    EXPECT_EQ(m.utime, e.utime) << k;
    EXPECT_EQ(m.sender_id, 4);
    EXPECT_EQ(m.initiator_id, 4);
    EXPECT_EQ(m.initiator_tag, 2);
    EXPECT_EQ(m.responder_id, e.responder) << k;
    EXPECT_EQ(m.responder_tag, e.tag) << k;
    EXPECT_EQ(std::llround(m.range_m * 1000.0), e.range_mm) << k;
    EXPECT_EQ(m.range_m, e.range_mm / 1000.0) << k;
  }
}

class UwbProcess : public glint::testing::InNamespace {};

TEST_F(UwbProcess, FastCaptureReachesUwbRangeExactlyAndExitsAtItsEnd) {
  std::vector<Expected> expected;
  const int64_t offset = 1'700'000'000'000'000;
  const std::string path = tempPath("capture_fast");
  writeFile(path, captureBytes(120, 0xFFFFF000u, 50, offset, &expected));  // wraps on the way
  for (auto& e : expected)  // the u32 wrap: the times go on rising
    if (e.utime < offset + int64_t{0xFFFFF000} * 1000) e.utime += int64_t{0x100000000} * 1000;
  const Received r = runUwb({"--device", path, "--fast", "--clock", "device", "--clock-offset-us", std::to_string(offset),
                             "--node-map", "1:1,2:2/3,3:7", "--own-tag", "2"},
                            logPath("glint_uwb_fast"));
  EXPECT_EQ(r.exit_code, 0) << r.log;
  expectExactly(r, expected);
  ASSERT_GT(r.statuses, 0);
  const std::string d = r.last_status.detail;
  EXPECT_NE(d.find("frames=120 "), std::string::npos) << d;
  EXPECT_NE(d.find("unmapped=120 "), std::string::npos) << d;
  EXPECT_NE(d.find("out_of_bounds=12 "), std::string::npos) << d;
  EXPECT_NE(d.find(" n2="), std::string::npos) << d;
  EXPECT_NE(d.find("capture=done"), std::string::npos) << d;
  std::printf("[ uwb ] %zu ranges in %.2f s; %s\n", r.ranges.size(), r.seconds, d.c_str());
  std::remove(path.c_str());
}

TEST_F(UwbProcess, CaptureAtItsOwnPace) {
  std::vector<Expected> expected;
  const std::string path = tempPath("capture_paced");
  writeFile(path, captureBytes(11, 1000, 100, 0, &expected));  // 1 s of frames
  const Received r = runUwb({"--device", path, "--clock", "device", "--node-map", "1:1,2:2/3,3:7", "--own-tag", "2"},
                            logPath("glint_uwb_paced"));
  EXPECT_EQ(r.exit_code, 0) << r.log;
  expectExactly(r, expected);
  EXPECT_GT(r.seconds, 0.95) << "the frames span 1 s";
  EXPECT_LT(r.seconds, 5.0);
  std::remove(path.c_str());
}

TEST_F(UwbProcess, PseudoTerminalHostClockAndRadioLost) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
  std::vector<glint::uwb_range_t> ranges;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& m, const std::string&) {
    ranges.push_back(m);
  }, 10000);
  glint::testing::Heartbeats beats(bus, "STATUS_UWB_4", "glint-uwb");
  glint::testing::Child uwb({glint::testing::binDir() + "/glint-uwb", "--id", "4", "--lcm-url",
                             glint::testing::kTestLcmUrl, "--device", slave, "--baud", "921600", "--silent-after", "0.5"},
                            logPath("glint_uwb_pty"));
  ASSERT_TRUE(beats.awaitCount(1, 5s)) << uwb.output();
  std::this_thread::sleep_for(100ms);  // the device is open and raw once the first heartbeat is out
  const int64_t before = glint::runtime::wallClockMicros();
  for (int k = 0; k < 20; ++k) {
    const auto b = glint::linktrack::encodeFrame(frame(777 + 50 * k, {{1, 2.0 + 0.001 * k}, {6, 3.0}}));
    ASSERT_EQ(::write(master, b.data(), b.size()), static_cast<ssize_t>(b.size()));
    glint::testing::spinUntil(bus, [] { return false; }, 50ms);
  }
  ASSERT_TRUE(glint::testing::spinUntil(bus, [&] { return ranges.size() >= 40; }, 3s)) << ranges.size() << uwb.output();
  const int64_t after = glint::runtime::wallClockMicros();
  int64_t last = 0;
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const auto& m = ranges[k];
    if (k % 2 == 0) EXPECT_GT(m.utime, last) << "a new frame: a later time";
    else EXPECT_EQ(m.utime, last) << "the two ranges of one frame";
    last = m.utime;
    EXPECT_GE(m.utime, before);
    EXPECT_LE(m.utime, after);
    EXPECT_EQ(m.initiator_tag, -1);
    EXPECT_TRUE(m.responder_id == 1 || m.responder_id == 6);
  }
  EXPECT_EQ(ranges.size(), 40u);
  // Silent now: the next heartbeats say so.
  ASSERT_TRUE(glint::testing::spinUntil(bus, [&] {
    return std::string(beats.last.detail).find("radio lost") != std::string::npos;
  }, 4s)) << beats.last.detail;
  EXPECT_EQ(beats.last.state, glint::status_t::STATE_DEGRADED);
  EXPECT_NE(std::string(beats.last.detail).find("n1=20/"), std::string::npos) << beats.last.detail;
  EXPECT_EQ(uwb.stop(2s), 0) << uwb.output();
  ::close(master);
}

}  // namespace
