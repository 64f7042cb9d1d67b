// glint-sim-agent as a process, over udpm inside a private network namespace: it reports as
// glint-agent (STATUS_AGENT_<id>), renders its camera from TRUTH and publishes BLOBS_<id> at the
// scenario's 60 Hz of message time, stops on SIGTERM; the onboard glint-agent refuses a scenario.
#include <gtest/gtest.h>

#include <glint/blob_observation_t.hpp>
#include <glint/status_t.hpp>

#include <chrono>
#include <csignal>
#include <thread>

#include "../runtime/process_harness.hpp"
#include "camera_test_scene.hpp"
#include "runtime/bus.hpp"

using glint::testing::Body;
using glint::testing::Child;
using glint::testing::Heartbeats;
using glint::testing::InNamespace;
using glint::testing::spinUntil;
using namespace std::chrono_literals;

namespace {

// Starts argv, waits for its STATUS_AGENT_0 heartbeat, feeds 1 s of ODOM_0 + TRUTH (50 Hz) of
// reflection-indoor's two aircraft and returns the BLOBS_0 it published.
std::vector<glint::blob_observation_t> runCameraAgent(const std::vector<std::string>& argv, const std::string& log,
                                                      glint::status_t* status) {
  glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
  std::vector<glint::blob_observation_t> blobs;
  Heartbeats heartbeats(bus, "STATUS_AGENT_0");
  bus.subscribe<glint::blob_observation_t>("BLOBS_0", [&](const glint::blob_observation_t& m, const std::string&) {
    blobs.push_back(m);
  }, 1000);
  Child agent(argv, log);
  EXPECT_TRUE(heartbeats.awaitCount(1, 5000ms)) << "no heartbeat\n" << agent.output();
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{2.0, 0.0, 1.0}, M_PI, 0.0}};
  for (int64_t u = 0; u <= 1000000; u += 20000) {
    bus.publish("ODOM_0", glint::testing::odomAt(u + 1, bodies[0], 0));
    bus.publish("TRUTH", glint::testing::truthAt(u, bodies));
    std::this_thread::sleep_for(2ms);  // a paced stream: the agent's queues never fill
    bus.spinOnce(0);
  }
  EXPECT_TRUE(spinUntil(bus, [&] { return blobs.size() >= 61; }, 10000ms)) << blobs.size() << " frames\n" << agent.output();
  heartbeats.awaitNext(2000ms);  // a heartbeat after the stream
  *status = heartbeats.last;
  agent.signal(SIGTERM);
  EXPECT_EQ(agent.waitExit(1000ms), 0) << agent.output();
  return blobs;
}

}  // namespace

TEST_F(InNamespace, SimAgentRendersItsCameraFromTruth) {
  glint::status_t status{};
  const auto blobs = runCameraAgent({glint::testing::binDir() + "/glint-sim-agent", "--id", "0", "--lcm-url",
                                     glint::testing::kTestLcmUrl, "--scenario", "reflection-indoor"},
                                    logPath("sim_agent_camera"), &status);
  ASSERT_EQ(blobs.size(), 61u);
  for (std::size_t k = 0; k < blobs.size(); ++k) {
    EXPECT_EQ(blobs[k].utime, std::llround(k * 1e6 / 60.0));
    EXPECT_EQ(blobs[k].sender_id, 0);
    EXPECT_NEAR(blobs[k].height_m, 1.25, 1e-9);
  }
  int lit = 0;
  for (const auto& m : blobs) lit += m.num_blobs > 0;
  EXPECT_GT(lit, 30);  // the transmitter 2 m ahead, lit in 5 of 8 frames
  EXPECT_EQ(status.process, "glint-agent");
  EXPECT_EQ(status.detail, "camera floor-pvc, compact markers");
  EXPECT_EQ(status.rejected_inputs, 0);
}

TEST_F(InNamespace, OnboardAgentHasNoScenario) {
  // A scenario is the simulator's: the onboard agent refuses it at start-up instead of running
  // without the camera it was asked for.
  Child agent({glint::testing::binDir() + "/glint-agent", "--id", "0", "--lcm-url", glint::testing::kTestLcmUrl,
               "--camera", "--scenario", "reflection-indoor"},
              logPath("agent_scenario"));
  EXPECT_NE(agent.waitExit(3000ms), 0);  // CLI11: "arguments were not expected"
  EXPECT_NE(agent.output().find("--scenario"), std::string::npos) << agent.output();
}
