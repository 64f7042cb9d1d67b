// The devices scenario (every aircraft behind an emulated autopilot and an emulated LinkTrack)
// with glint-launch --capture, in a private network namespace: every range the simulator drew
// (RUN/capture/ranges.csv) reaches UWB_RANGE through the drivers live, and glint-uwb reading the
// run's captured bytes (RUN/capture/linktrack_<i>.bin) afterwards gives the same ranges again:
// the drawn value to the module's mm, the exchange's time exactly, the other end as responder.
// And a radio driver killed mid-flight is restarted and its aircraft ranges again.
#include <gtest/gtest.h>

#include <glint/status_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "runtime/bus.hpp"
#include "process_harness.hpp"

namespace fs = std::filesystem;
using glint::runtime::LcmBus;
using glint::testing::Child;
using glint::testing::InNamespace;
using namespace std::chrono_literals;

namespace {

struct Range {
  int64_t utime = 0;
  int initiator = 0, responder = 0;
  double range_m = 0.0;
};
using RangesBySender = std::map<int, std::vector<Range>>;  // in arrival order

struct DrawnRange {
  int64_t utime = 0;
  int a = 0, b = 0;
  double range_m = 0.0;
};

std::vector<DrawnRange> readDrawn(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<DrawnRange> out;
  if (!std::getline(in, line) || line != "utime_us,initiator_id,responder_id,range_m,nlos") return out;
  while (std::getline(in, line)) {
    DrawnRange d;
    long long utime = 0;
    int nlos = 0;
    if (std::sscanf(line.c_str(), "%lld,%d,%d,%lf,%d", &utime, &d.a, &d.b, &d.range_m, &nlos) != 5) return {};
    d.utime = utime;
    out.push_back(d);
  }
  return out;
}

// Spins until the child exits (and a little after, for the last datagrams), keeping every range a
// driver (sender_id >= 0) published.
RangesBySender collectRanges(Child& child, LcmBus& bus, RangesBySender* ranges, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (child.alive() && std::chrono::steady_clock::now() < deadline) bus.spinOnce(10);
  const auto drain = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < drain) bus.spinOnce(10);
  return *ranges;
}

}  // namespace

TEST_F(InNamespace, DevicesRunEveryDrawnRangeReachesUwbRangeAndTheCaptureGivesItBack) {
  const std::string dir = ::testing::TempDir() + "/glint_devices_capture_" + std::to_string(getpid());
  fs::remove_all(dir);
  RangesBySender live;
  std::map<std::string, std::string> sim_detail;
  LcmBus bus(glint::testing::launchedBuses(3, ""));  // every aircraft's onboard bus: the radios report there
  RangesBySender* sink = &live;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& m, const std::string&) {
    if (m.sender_id >= 0) (*sink)[m.sender_id].push_back({m.utime, m.initiator_id, m.responder_id, m.range_m});
  }, 100000);

  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario",
                "devices", "--agents", "3", "--duration", "8", "--speed", "2", "--capture", "--no-record", "--out", dir},
               dir + ".log");
  collectRanges(launch, bus, &live, 90s);
  ASSERT_EQ(launch.waitExit(10000ms), 0) << launch.output();
  // Fault-free: nothing restarted, nothing taken for hung by the watchdog.
  const auto restarts = glint::testing::readJson(dir + "/restarts.json");
  EXPECT_EQ(restarts["total"], 0) << restarts.dump();
  EXPECT_EQ(restarts["total_hangs"], 0) << restarts.dump();

  const auto drawn = readDrawn(dir + "/capture/ranges.csv");
  ASSERT_GT(drawn.size(), 1000u) << "no ranges.csv, a bad header or a bad row";
  const auto processes = glint::testing::readJson(dir + "/processes.json");
  ASSERT_TRUE(processes.contains("argv")) << processes.dump();

  int64_t compared = 0;
  double worst_mm = 0.0;
  for (int id = 0; id < 3; ++id) {
    // What aircraft id's radio heard: every exchange it was an end of, in the world's order.
    std::vector<Range> expected;
    for (const auto& d : drawn)
      if (d.a == id || d.b == id) expected.push_back({d.utime, id, d.a == id ? d.b : d.a, d.range_m});

    // Live: the driver on the terminal published them. This test's own subscriber may miss a few
    // on a starved machine (CI saw 1329 of 1334 once), so live is checked range by range where
    // it arrived; the capture below is the exact count.
    std::map<int64_t, const Range*> by_time;
    for (const auto& e : expected) by_time[e.utime] = &e;
    EXPECT_GE(live[id].size() + expected.size() / 100, expected.size()) << "aircraft " << id;
    for (const auto& got : live[id]) {
      const auto it = by_time.find(got.utime);
      ASSERT_NE(it, by_time.end()) << "aircraft " << id << ": a range at " << got.utime << " that was not drawn";
      ASSERT_EQ(got.responder, it->second->responder);
      ASSERT_LE(std::abs(got.range_m - it->second->range_m) * 1e3, 0.5 + 1e-6);
    }

    // Again, from the run's capture: the same driver options, the file instead of the terminal.
    std::vector<std::string> argv;
    for (const auto& a : processes["argv"]["glint-uwb-" + std::to_string(id)]) argv.push_back(a.get<std::string>());
    ASSERT_FALSE(argv.empty()) << "no glint-uwb-" << id << " in processes.json";
    for (std::size_t k = 0; k + 1 < argv.size(); ++k)
      if (argv[k] == "--device") argv[k + 1] = dir + "/capture/linktrack_" + std::to_string(id) + ".bin";
    argv.push_back("--fast");
    RangesBySender replayed;
    sink = &replayed;
    Child uwb(argv, dir + "/uwb_replay_" + std::to_string(id) + ".log");
    collectRanges(uwb, bus, &replayed, 60s);
    ASSERT_EQ(uwb.waitExit(10000ms), 0) << uwb.output();
    sink = &live;
    ASSERT_EQ(replayed[id].size(), expected.size()) << "aircraft " << id << ": " << uwb.output();

    for (std::size_t k = 0; k < expected.size(); ++k) {
      for (const auto* got : {&replayed[id][k]}) {
        ASSERT_EQ(got->utime, expected[k].utime) << id << " #" << k;
        ASSERT_EQ(got->initiator, id) << id << " #" << k;
        ASSERT_EQ(got->responder, expected[k].responder) << id << " #" << k;
        // The module reports whole mm (the encoder rounds).
        const double error_mm = std::abs(got->range_m - expected[k].range_m) * 1e3;
        ASSERT_LE(error_mm, 0.5 + 1e-6) << id << " #" << k << ": " << got->range_m << " m vs " << expected[k].range_m;
        worst_mm = std::max(worst_mm, error_mm);
      }
      ++compared;
    }
  }
  std::printf("%zu drawn exchanges; %lld ranges from the capture compared exactly (live checked where it arrived), worst %.3f mm\n",
              drawn.size(), static_cast<long long>(compared), worst_mm);
  EXPECT_EQ(compared, static_cast<int64_t>(2 * drawn.size()));  // both ends of every exchange
}

// A radio driver killed mid-flight is restarted by the launcher and its aircraft ranges again:
// the devices scenario with a scheduled SIGKILL of glint-uwb-1 at 4 s.
TEST_F(InNamespace, AKilledRadioDriverIsRestartedAndItsRangesResume) {
  const std::string dir = ::testing::TempDir() + "/glint_devices_kill_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario = dir + "/devices-kill.yaml";
  {
    std::string s = glint::testing::readFile(std::string(GLINT_SOURCE_DIR) + "/config/scenarios/devices.yaml");
    ASSERT_FALSE(s.empty()) << "no config/scenarios/devices.yaml in " << GLINT_SOURCE_DIR;
    s.replace(s.find("name: devices"), 13, "name: devices-kill");
    std::ofstream(scenario) << s << "\nkills:\n  - {at_s: 4, process: glint-uwb-1, signal: KILL}\n";
  }
  std::vector<int64_t> utimes_from_1;
  LcmBus bus(glint::testing::launchedBuses(3, ""));  // every aircraft's onboard bus: the radios report there
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& m, const std::string&) {
    if (m.sender_id == 1) utimes_from_1.push_back(m.utime);
  }, 100000);
  RangesBySender unused;  // collectRanges spins the bus; this test keeps its own list
  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario",
                scenario, "--agents", "3", "--duration", "10", "--speed", "2", "--no-record", "--out", dir + "/run"},
               dir + "/run.log");
  collectRanges(launch, bus, &unused, 90s);
  ASSERT_EQ(launch.waitExit(10000ms), 0) << launch.output();
  const auto restarts = glint::testing::readJson(dir + "/run/restarts.json");
  ASSERT_TRUE(restarts.contains("restarts")) << restarts.dump();
  EXPECT_EQ(restarts["restarts"]["glint-uwb-1"].get<int>(), 1) << restarts.dump();
  // Ranges from aircraft 1's radio before the kill and again after it, to the end.
  ASSERT_FALSE(utimes_from_1.empty());
  int64_t before = 0, after = 0;
  for (const int64_t u : utimes_from_1) {
    if (u < 4000000) ++before;
    if (u >= 6000000) ++after;
  }
  std::printf("aircraft 1's radio: %lld ranges before the kill at 4 s, %lld from 6 s on; last at %.3f s\n",
              static_cast<long long>(before), static_cast<long long>(after), utimes_from_1.back() * 1e-6);
  EXPECT_GT(before, 300);  // 2 of 3 exchanges at 250 Hz for ~4 s
  EXPECT_GT(after, 500);   // 4 s more of them
  EXPECT_GT(utimes_from_1.back(), 9500000);
}
