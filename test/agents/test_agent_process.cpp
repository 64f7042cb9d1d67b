// AgentProcess over a memq:// bus: own odometry and ranges in, AGENT_STATE_<id> out at 10 Hz of
// message time; bad input refused and counted. No camera, no simulator.
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <cmath>

#include "agent_test_images.hpp"
#include "agents/agent_process.hpp"

using glint::testing::drain;
using glint::testing::odometry;
using glint::testing::range;

TEST(AgentProcess, PublishesAgentStateAtTenHertzOfMessageTime) {
  glint::runtime::LcmBus bus("memq://");
  glint::agents::AgentSettings settings;
  settings.id = 3;
  glint::agents::AgentProcess agent(bus, settings);
  EXPECT_EQ(agent.camera(), nullptr);
  std::vector<glint::agent_state_t> states;
  bus.subscribe<glint::agent_state_t>("AGENT_STATE_3", [&](const glint::agent_state_t& s, const std::string&) {
    states.push_back(s);
  }, 100);
  // 2 s of 50 Hz odometry, published as fast as the loop takes it: only message time counts.
  for (int64_t u = 0; u <= 2000000; u += 20000) {
    bus.publish("ODOM_3", odometry(u, 3, 1.5));
    if (u % 40000 == 0) bus.publish("UWB_RANGE", range(u + 5, 3, 1, 4.0));
    if (u % 40000 == 20000) bus.publish("UWB_RANGE", range(u + 5, 0, 1, 4.0));  // not ours
    drain(bus);
  }
  ASSERT_EQ(states.size(), 20u);
  for (std::size_t k = 0; k < states.size(); ++k) {
    EXPECT_EQ(states[k].utime, static_cast<int64_t>(k + 1) * 100000);
    EXPECT_EQ(states[k].sender_id, 3);
    EXPECT_NEAR(states[k].vel_mps[0], 0.5, 1e-12);
    EXPECT_NEAR(states[k].height_m, 1.5, 1e-12);
    EXPECT_EQ(states[k].num_ranges, static_cast<int>(states[k].ranges.size()));
    for (const auto& r : states[k].ranges) EXPECT_EQ(r.initiator_id, 3);
  }
  // The ranges of a period go out with it: all 50 of ours taken before the last broadcast.
  int ranges = 0;
  for (const auto& s : states) ranges += s.num_ranges;
  EXPECT_EQ(ranges, 50);
  EXPECT_EQ(agent.statesPublished(), 20);
  EXPECT_EQ(bus.counters().rejected, 0);
}

TEST(AgentProcess, RefusesBadOdometryAndRanges) {
  glint::runtime::LcmBus bus("memq://");
  glint::agents::AgentSettings settings;
  settings.id = 2;
  settings.rate_hz = 5.0;
  glint::agents::AgentProcess agent(bus, settings);
  int states = 0;
  bus.subscribe<glint::agent_state_t>("AGENT_STATE_2", [&](const glint::agent_state_t&, const std::string&) { ++states; }, 100);
  bus.publish("ODOM_2", odometry(100000, 2));
  bus.publish("ODOM_2", odometry(100000, 2));  // out of order
  auto bad = odometry(120000, 2);
  bad.vel_mps[1] = NAN;
  bus.publish("ODOM_2", bad);
  bus.publish("UWB_RANGE", range(1000, 2, 0, -1.0));
  for (int64_t u = 140000; u <= 1000000; u += 20000) bus.publish("ODOM_2", odometry(u, 2));
  drain(bus);
  EXPECT_EQ(bus.counters().rejected, 3);
  EXPECT_EQ(states, 5);  // 5 Hz: at 0.2, 0.4, 0.6, 0.8 and 1.0 s
}

TEST(AgentSettings, ArgumentsRoundTripExactly) {
  glint::agents::AgentSettings s;
  s.rate_hz = 1.0 / 3.0 * 20.0;
  s.camera = true;
  const auto args = glint::agents::agentArgs(s);
  CLI::App app;
  glint::agents::AgentSettings parsed;
  glint::agents::addAgentOptions(app, parsed);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  app.parse(reversed);
  EXPECT_EQ(parsed.rate_hz, s.rate_hz);
  EXPECT_TRUE(parsed.camera);
  EXPECT_FALSE(parsed.publish_images);
  EXPECT_EQ(glint::agents::agentArgs(glint::agents::AgentSettings{}), (std::vector<std::string>{"--rate", "10"}));
}
