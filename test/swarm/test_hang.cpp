// Hung processes (multi-process, in a private network namespace): a swarm process stopped with
// SIGSTOP at 5 s of simulated time — as a deadlock or a blocked call would stop it — goes silent
// on its watchdog (runtime/service_notify.hpp), and glint-launch kills and restarts it within
// --hang-timeout (2 s) plus a second, counted as a hang; its output comes back. One test per kind
// of process (the simulator aside: it is the swarm's clock).
// And none is taken for hung under a flood.
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "process_harness.hpp"
#include "runtime/bus.hpp"

namespace fs = std::filesystem;
using glint::runtime::LcmBus;
using glint::testing::Child;
using glint::testing::InNamespace;
using namespace std::chrono_literals;

namespace {

constexpr double kStopAtS = 5.0, kSpeed = 2.0, kHangTimeoutS = 2.0;  // simulated s, real-time factor, wall s

struct HangCase {
  const char* kind;     // the process kind (glint-<kind>-1)
  const char* output;   // its output channel
  const char* scenario;
};

class HungProcess : public InNamespace, public ::testing::WithParamInterface<HangCase> {};

}  // namespace

TEST_P(HungProcess, IsRestartedWithinTheHangTimeoutAndItsOutputComesBack) {
  const HangCase c = GetParam();
  const std::string dir = ::testing::TempDir() + "/glint_hang_" + c.kind + "_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scenario = dir + "/hang.yaml";
  std::ofstream(scenario) << glint::testing::readFile(std::string(GLINT_SOURCE_DIR) + "/config/scenarios/" + c.scenario +
                                                      ".yaml")
                          << "\nkills:\n  - {at_s: " << kStopAtS << ", process: glint-" << c.kind << "-1, signal: STOP}\n";
  // When (wall clock) the output of the aircraft whose process hangs arrived, and when the
  // simulation passed the stop.
  std::vector<double> arrivals_s;
  double stop_wall_s = -1;
  const auto t0 = std::chrono::steady_clock::now();
  auto now_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  // Every bus of the run, placed as glint-launch places the scenario's channels.
  const std::string scenario_name(c.scenario);
  LcmBus bus(glint::testing::launchedBuses(3, scenario_name == "devices"   ? ""
                                              : scenario_name == "mavlink" ? "UWB_RANGE=sim"
                                                                           : glint::testing::kDirectSimPlacement));
  const std::string out(c.output);
  const std::string channel = out == "UWB_RANGE" ? out : out + "_1";
  if (out == "REL_POSE")
    bus.subscribe<glint::relative_poses_t>(channel, [&](const glint::relative_poses_t&, const std::string&) { arrivals_s.push_back(now_s()); }, 1000);
  else if (out == "CMD_VEL")
    bus.subscribe<glint::velocity_cmd_t>(channel, [&](const glint::velocity_cmd_t&, const std::string&) { arrivals_s.push_back(now_s()); }, 1000);
  else if (out == "ODOM")
    bus.subscribe<glint::odometry_t>(channel, [&](const glint::odometry_t&, const std::string&) { arrivals_s.push_back(now_s()); }, 1000);
  else if (out == "UWB_RANGE")
    bus.subscribe<glint::uwb_range_t>(channel, [&](const glint::uwb_range_t& m, const std::string&) {
      if (m.sender_id == 1) arrivals_s.push_back(now_s());
    }, 10000);
  else
    bus.subscribe<glint::agent_state_t>(channel, [&](const glint::agent_state_t&, const std::string&) { arrivals_s.push_back(now_s()); }, 1000);
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) {
    if (stop_wall_s < 0 && t.utime >= static_cast<int64_t>(kStopAtS * 1e6)) stop_wall_s = now_s();
  }, 1000);

  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario",
                scenario, "--agents", "3", "--duration", "15", "--speed", "2", "--hang-timeout", "2", "--no-record",
                "--out", dir + "/run"},
               dir + "/run.log");
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  while (launch.alive() && std::chrono::steady_clock::now() < deadline) bus.spinOnce(10);
  ASSERT_EQ(launch.waitExit(10000ms), 0) << launch.output();

  const auto restarts = glint::testing::readJson(dir + "/run/restarts.json");
  const std::string name = std::string("glint-") + c.kind + "-1";
  ASSERT_TRUE(restarts.contains("hangs")) << restarts.dump();
  EXPECT_EQ(restarts["hangs"][name].get<int>(), 1) << restarts.dump(2);
  EXPECT_EQ(restarts["total_hangs"].get<int>(), 1) << restarts.dump(2);  // no false alarm elsewhere
  EXPECT_EQ(restarts["restarts"][name].get<int>(), 1) << restarts.dump(2);
  double silent_s = -1;
  for (const auto& e : restarts["events"])
    if (e["process"] == name && e["event"] == "hung") silent_s = e["silent_s"].get<double>();
  EXPECT_GT(silent_s, kHangTimeoutS);
  EXPECT_LT(silent_s, kHangTimeoutS + 0.5);

  // The output: silent from the stop, back within (hang timeout + 1 s) of wall time after it,
  // and on to the end.
  ASSERT_GT(stop_wall_s, 0);
  ASSERT_FALSE(arrivals_s.empty());
  double last_before = -1, first_after = -1;
  for (std::size_t k = 0; k + 1 < arrivals_s.size(); ++k)
    if (arrivals_s[k] < stop_wall_s + 0.3 && arrivals_s[k + 1] > stop_wall_s + 0.5 && first_after < 0) {
      last_before = arrivals_s[k];
      first_after = arrivals_s[k + 1];
    }
  ASSERT_GE(first_after, 0) << "no gap in " << channel << " after the stop";
  std::printf("%s stopped at %.1f s of simulated time: its %s silent from %.2f s to %.2f s of wall time after the "
              "stop; %.2f s silent on its watchdog\n",
              name.c_str(), kStopAtS, channel.c_str(), last_before - stop_wall_s, first_after - stop_wall_s, silent_s);
  EXPECT_LT(first_after - stop_wall_s, kHangTimeoutS + 1.0);
  EXPECT_GT(arrivals_s.back(), stop_wall_s + (15.0 - kStopAtS) / kSpeed - 1.0);
}

INSTANTIATE_TEST_SUITE_P(EveryKind, HungProcess,
                         ::testing::Values(HangCase{"estimator", "REL_POSE", "formation-converge"},
                                           HangCase{"agent", "AGENT_STATE", "formation-converge"},
                                           HangCase{"controller", "CMD_VEL", "formation-converge"},
                                           HangCase{"mavlink", "ODOM", "mavlink"},
                                           HangCase{"uwb", "UWB_RANGE", "devices"}),
                         [](const auto& info) { return std::string(info.param.kind); });

// No false alarm: a swarm under a flood of 11 000 messages a second on the channels its processes
// read (ranges every reader refuses, states of an aircraft outside the swarm) keeps pinging its
// watchdogs: no process is taken for hung, none restarted.
TEST_F(InNamespace, NoProcessIsTakenForHungUnderAnElevenThousandPerSecondFlood) {
  const std::string dir = ::testing::TempDir() + "/glint_hang_flood_" + std::to_string(getpid());
  fs::remove_all(dir);
  LcmBus bus(glint::testing::launchedBuses(3));  // the flood reaches every bus its readers listen on
  int64_t sim_utime = 0;
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t& t, const std::string&) { sim_utime = t.utime; }, 1000);
  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--agents", "3",
                "--duration", "16", "--speed", "2", "--hang-timeout", "2", "--no-record", "--out", dir},
               dir + ".log");
  glint::uwb_range_t range{};
  range.sender_id = -1;
  range.initiator_id = 0;
  range.responder_id = 1;
  range.range_m = -5.0;  // refused by every reader
  glint::agent_state_t state{};
  state.sender_id = 9;
  int64_t flooded = 0;
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  while (launch.alive() && std::chrono::steady_clock::now() < start + 60s) {
    bus.spinOnce(0);
    if (sim_utime < 1000000 || std::chrono::steady_clock::now() < next) continue;
    next += 10ms;
    for (int k = 0; k < 110; ++k) {  // 11 000 a second
      range.utime = state.utime = sim_utime;
      if (k % 2) bus.publish("UWB_RANGE", range);
      else bus.publish("AGENT_STATE_9", state);
      ++flooded;
    }
  }
  ASSERT_EQ(launch.waitExit(10000ms), 0) << launch.output();
  const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto restarts = glint::testing::readJson(dir + "/restarts.json");
  std::printf("%lld flood messages over %.1f s; hangs %s, restarts %s\n", static_cast<long long>(flooded), flood_s,
              restarts["total_hangs"].dump().c_str(), restarts["total"].dump().c_str());
  EXPECT_GT(flooded, 60000);
  EXPECT_EQ(restarts["total_hangs"].get<int>(), 0) << restarts.dump(2);
  EXPECT_EQ(restarts["total"].get<int>(), 0) << restarts.dump(2);
}
