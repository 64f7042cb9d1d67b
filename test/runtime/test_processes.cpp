// Processes over udpm inside a private network namespace: heartbeats cross, malformed input is
// counted and never stops a process, SIGTERM stops every process cleanly within 1 s, a missing
// multicast route gives the fix, and a log written by lcm-logger is read by the file backend.
#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/status_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "runtime/bus.hpp"
#include "runtime/log_bus.hpp"
#include "process_harness.hpp"

using glint::runtime::LcmBus;
using glint::runtime::LogBus;
using glint::runtime::LogBusOptions;
using glint::testing::Child;
using namespace std::chrono_literals;

namespace {

using glint::testing::Heartbeats;  // process_harness.hpp
using glint::testing::InNamespace;
using glint::testing::spinUntil;

glint::odometry_t odometry(int64_t utime) {
  glint::odometry_t o{};
  o.utime = utime;
  o.sender_id = 1;
  o.vel_mps[0] = 0.1;
  o.height_m = 1.0;
  return o;
}

}  // namespace

TEST_F(InNamespace, TwoProcessesOverUdpm) {
  Child agent({glint::testing::binDir() + "/glint-agent", "--id", "1", "--lcm-url", glint::testing::kTestLcmUrl},
              logPath("agent_udpm"));
  LcmBus bus(glint::testing::kTestLcmUrl);
  Heartbeats agent_status(bus, "STATUS_AGENT_1");
  const glint::status_t& last = agent_status.last;
  ASSERT_TRUE(agent_status.awaitCount(1, 3000ms)) << "no heartbeat from glint-agent";
  for (int k = 0; k < 10; ++k) bus.publish("ODOM_1", odometry(1000000 + 10000 * k));
  ASSERT_TRUE(spinUntil(bus, [&] { return last.messages_received >= 10; }, 3000ms))
      << "the agent saw " << last.messages_received << " of 10 odometry messages";
  EXPECT_EQ(last.process, "glint-agent");
  EXPECT_EQ(last.sender_id, 1);
  EXPECT_EQ(last.decode_errors, 0);
  EXPECT_EQ(last.last_message_utime, 1090000);
  agent.signal(SIGTERM);
  EXPECT_EQ(agent.waitExit(1000ms), 0);
}

TEST_F(InNamespace, MalformedMessagesAreCountedLoggedOnceAndSurvived) {
  Child agent({glint::testing::binDir() + "/glint-agent", "--id", "1", "--lcm-url", glint::testing::kTestLcmUrl},
              logPath("agent_malformed"));
  LcmBus bus(glint::testing::kTestLcmUrl);
  Heartbeats agent_status(bus, "STATUS_AGENT_1");
  const glint::status_t& last = agent_status.last;
  ASSERT_TRUE(agent_status.awaitCount(1, 3000ms));
  const uint8_t garbage[5] = {0xde, 0xad, 0xbe, 0xef, 0x00};
  for (int k = 0; k < 5; ++k) bus.publishBytes("ODOM_1", garbage, sizeof(garbage));
  glint::uwb_range_t foreign{};
  bus.publish("ODOM_1", foreign);
  bus.publish("ODOM_1", odometry(5000000));
  ASSERT_TRUE(spinUntil(bus, [&] { return last.decode_errors >= 6 && last.messages_received >= 1; }, 3000ms))
      << "decode errors " << last.decode_errors;
  EXPECT_EQ(last.decode_errors, 6);
  EXPECT_EQ(last.messages_received, 1);
  EXPECT_TRUE(agent.alive());
  agent.signal(SIGTERM);
  EXPECT_EQ(agent.waitExit(1000ms), 0);
  EXPECT_EQ(glint::testing::countOccurrences(agent.output(), "malformed or foreign message on channel ODOM_1"), 1)
      << agent.output();
}

class StopsOnSigterm : public InNamespace, public ::testing::WithParamInterface<std::vector<std::string>> {};

TEST_P(StopsOnSigterm, WithinOneSecond) {
  std::vector<std::string> argv = GetParam();
  const std::string name = argv[0];
  argv[0] = glint::testing::binDir() + "/" + name;
  argv.push_back("--lcm-url");
  argv.push_back(glint::testing::kTestLcmUrl);
  LcmBus bus(glint::testing::kTestLcmUrl);
  Heartbeats heartbeats(bus, "STATUS_.*", name);
  Child child(argv, logPath(name + "_sigterm"));
  ASSERT_TRUE(heartbeats.awaitCount(1, 5000ms)) << name << " never sent a heartbeat\n" << child.output();
  std::this_thread::sleep_for(200ms);
  const auto start = std::chrono::steady_clock::now();
  child.signal(SIGTERM);
  const int code = child.waitExit(1000ms);
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(code, 0) << name << " did not exit 0 within 1 s of SIGTERM\n" << child.output();
  EXPECT_LT(stop_s, 1.0);
}

INSTANTIATE_TEST_SUITE_P(
    EveryProcess, StopsOnSigterm,
    ::testing::Values(std::vector<std::string>{"glint-sim"},
                      std::vector<std::string>{"glint-agent", "--id", "0"},
                      std::vector<std::string>{"glint-estimator", "--id", "0"},
                      std::vector<std::string>{"glint-controller", "--id", "0", "--leader"}),
    [](const ::testing::TestParamInfo<std::vector<std::string>>& info) {
      std::string n = info.param[0].substr(6);
      for (auto& c : n) if (c == '-') c = '_';
      return n;
    });

TEST_F(InNamespace, MissingMulticastRouteNamesTheFix) {
  // A further namespace of its own: lo down, no route at all.
  Child agent({"unshare", "--net", glint::testing::binDir() + "/glint-agent", "--id", "1", "--lcm-url",
               "udpm://239.255.76.67:7667?ttl=0"},
              logPath("agent_noroute"));
  EXPECT_EQ(agent.waitExit(3000ms), 2);
  EXPECT_NE(agent.output().find("ip route add 224.0.0.0/4 dev lo"), std::string::npos) << agent.output();
}

TEST_F(InNamespace, QueueCapacityBoundsAnUnhandledQueue) {
  glint::runtime::LcmBus receiver(glint::testing::kTestLcmUrl);
  glint::runtime::LcmBus sender(glint::testing::kTestLcmUrl);
  int got = 0;
  receiver.subscribe<glint::odometry_t>("ODOM_9", [&](const glint::odometry_t&, const std::string&) { ++got; }, 5);
  for (int k = 0; k < 50; ++k) sender.publish("ODOM_9", odometry(k));
  std::this_thread::sleep_for(300ms);  // LCM's receive thread queues while nobody handles
  while (receiver.spinOnce(50) > 0) {}
  EXPECT_GE(got, 1);
  EXPECT_LE(got, 6);  // the capacity, plus one in flight
}

TEST_F(InNamespace, FileBackendReadsAnLcmLoggerLog) {
  const std::string log_file = ::testing::TempDir() + "/glint_logger_test_" + std::to_string(getpid()) + ".lcmlog";
  std::remove(log_file.c_str());
  Child logger({"lcm-logger", "-f", "--lcm-url=" + std::string(glint::testing::kTestLcmUrl), "-c", "UWB_RANGE", log_file},
               logPath("lcm_logger"));
  std::this_thread::sleep_for(500ms);  // let it subscribe
  {
    LcmBus bus(glint::testing::kTestLcmUrl);
    for (int k = 0; k < 25; ++k) {
      glint::uwb_range_t r{};
      r.utime = 2000000 + 4000 * k;
      r.initiator_id = k % 5;
      r.responder_id = (k + 1) % 5;
      r.range_m = 1.0 + 0.1 * k;
      bus.publish("UWB_RANGE", r);
      bus.publish("NOT_LOGGED", r);
      std::this_thread::sleep_for(2ms);
    }
  }
  std::this_thread::sleep_for(300ms);
  logger.signal(SIGINT);
  ASSERT_EQ(logger.waitExit(2000ms), 0) << logger.output();

  LogBus bus(LogBusOptions{log_file + "", "", ""});
  std::vector<glint::uwb_range_t> got;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& r, const std::string&) {
    got.push_back(r);
  }, 1000);
  EXPECT_EQ(bus.run(), 1);
  ASSERT_EQ(got.size(), 25u);
  EXPECT_EQ(got.front().utime, 2000000);
  EXPECT_DOUBLE_EQ(got.back().range_m, 1.0 + 0.1 * 24);
  EXPECT_EQ(bus.counters().decode_errors, 0);
}

// The main job's launcher: a short swarm run records a log and stops every process cleanly;
// a process that dies stops the run with exit code 1 and its name.
TEST_F(InNamespace, LaunchRunsASwarmAndStopsCleanly) {
  const std::string out = ::testing::TempDir() + "/glint_launch_ok_" + std::to_string(getpid());
  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--agents", "3",
                "--duration", "6", "--speed", "3", "--out", out},
               logPath("launch_ok"));
  ASSERT_EQ(launch.waitExit(30000ms), 0) << launch.output();
  std::ifstream processes(out + "/processes.json");
  std::stringstream text;
  text << processes.rdbuf();
  EXPECT_NE(text.str().find("\"started\": 10"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"crashed\": 0"), std::string::npos) << text.str();
  // The log holds the swarm's traffic: read it back through the file backend.
  LogBus bus(LogBusOptions{out + "/swarm.lcmlog", "", ""});
  int poses = 0, truth = 0;
  bus.subscribe<glint::relative_poses_t>("REL_POSE_[0-9]+", [&](const glint::relative_poses_t&, const std::string&) { ++poses; }, 10000);
  bus.subscribe<glint::truth_t>("TRUTH", [&](const glint::truth_t&, const std::string&) { ++truth; }, 10000);
  EXPECT_EQ(bus.run(), 1);
  EXPECT_GT(truth, 200);   // 50 Hz over 6 s of simulated time
  EXPECT_GT(poses, 120);   // 3 observers at 10 Hz
  EXPECT_EQ(bus.counters().decode_errors, 0);
}

// Without a restart budget a death ends the run (with one, test_supervised_swarm).
TEST_F(InNamespace, LaunchNamesAProcessThatDies) {
  const std::string out = ::testing::TempDir() + "/glint_launch_dies_" + std::to_string(getpid());
  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--agents", "3",
                "--duration", "60", "--speed", "1", "--out", out, "--restart-budget", "0"},
               logPath("launch_dies"));
  LcmBus bus(glint::testing::launchedBuses(3));  // the heartbeats are on the run's telemetry bus
  bool estimator_up = false;
  bus.subscribe<glint::status_t>("STATUS_ESTIMATOR_1", [&](const glint::status_t&, const std::string&) { estimator_up = true; }, 100);
  ASSERT_TRUE(spinUntil(bus, [&] { return estimator_up; }, 10000ms)) << launch.output();
  std::this_thread::sleep_for(1000ms);
  // Only this launcher's child: other tests may run swarms at the same time.
  const std::string kill = "pkill -KILL -P " + std::to_string(launch.pid()) + " -f 'glint-estimato[r] --id 1 '";
  ASSERT_EQ(std::system(kill.c_str()), 0);
  EXPECT_EQ(launch.waitExit(10000ms), 1) << launch.output();
  EXPECT_NE(launch.output().find("glint-estimator-1"), std::string::npos) << launch.output();
  EXPECT_NE(launch.output().find("killed by signal 9"), std::string::npos) << launch.output();
}

// A ground tool started by hand joins a launched run through the run's buses.json: the launched
// swarm's heartbeats are on its telemetry bus, which the swarm URL alone does not reach.
TEST_F(InNamespace, AHandStartedToolJoinsALaunchedRunThroughItsBusesFile) {
  const std::string out = ::testing::TempDir() + "/glint_launch_buses_" + std::to_string(getpid());
  Child launch({glint::testing::binDir() + "/glint-launch", "--lcm-url", glint::testing::kTestLcmUrl, "--agents", "2",
                "--duration", "30", "--speed", "1", "--out", out},
               logPath("launch_buses"));
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!std::ifstream(out + "/buses.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(100ms);
  ASSERT_TRUE(std::ifstream(out + "/buses.json")) << launch.output();
  std::this_thread::sleep_for(2s);  // every process up and beating
  Child joined({glint::testing::binDir() + "/glint-status", "--buses-file", out + "/buses.json", "--duration", "2.5"},
               logPath("status_buses"));
  Child swarm_only({glint::testing::binDir() + "/glint-status", "--lcm-url", glint::testing::kTestLcmUrl, "--duration", "2.5"},
                   logPath("status_swarm_only"));
  ASSERT_EQ(joined.waitExit(10000ms), 0) << joined.output();
  ASSERT_EQ(swarm_only.waitExit(10000ms), 0) << swarm_only.output();
  for (const char* ch : {"STATUS_ESTIMATOR_1", "STATUS_CONTROLLER_0", "STATUS_AGENT_1"}) {
    EXPECT_NE(joined.output().find(ch), std::string::npos) << ch << " not heard with --buses-file:\n" << joined.output();
    EXPECT_EQ(swarm_only.output().find(ch), std::string::npos) << ch << " heard on the swarm bus:\n" << swarm_only.output();
  }
  launch.signal(SIGINT);
  EXPECT_EQ(launch.waitExit(15000ms), 0) << launch.output();
}
