// swarm/truth_message.hpp: a TRUTH message as the evaluation's sample -- time, and per agent id
// its position, body heading and frame heading from the arrays at the same index (non-finite
// values passed on for TruthTrack to drop), through an LCM encode/decode as glint-eval reads it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "swarm/truth_message.hpp"

using glint::eval::toTruthSample;

namespace {
glint::truth_t decoded(const glint::truth_t& m) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  glint::truth_t back;
  EXPECT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return back;
}
}  // namespace

TEST(TruthMessage, AgentsById) {
  glint::truth_t m{};
  m.utime = 3'000'000;
  m.sender_id = -1;
  m.num_agents = 3;
  m.agent_id = {4, 1, 9};
  m.position_m = {{1, 2, 3}, {-1, 0, 0.5}, {10, 20, 30}};
  m.vel_mps = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  m.yaw_rad = {0.1, 0.2, 0.3};
  m.frame_yaw_rad = {-0.1, -0.2, -0.3};
  const auto s = toTruthSample(decoded(m));
  EXPECT_EQ(s.utime, 3'000'000);
  ASSERT_EQ(s.agents.size(), 3u);
  EXPECT_EQ(s.agents.at(4).position_m, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.agents.at(4).yaw_rad, 0.1);
  EXPECT_EQ(s.agents.at(4).frame_yaw_rad, -0.1);
  EXPECT_EQ(s.agents.at(1).position_m, Eigen::Vector3d(-1, 0, 0.5));
  EXPECT_EQ(s.agents.at(9).frame_yaw_rad, -0.3);
}

TEST(TruthMessage, EmptyAndNonFinite) {
  glint::truth_t m{};
  m.utime = 5;
  EXPECT_TRUE(toTruthSample(decoded(m)).agents.empty());
  m.num_agents = 1;
  m.agent_id = {0};
  m.position_m = {{std::numeric_limits<double>::quiet_NaN(), 0, 0}};
  m.vel_mps = {{0, 0, 0}};
  m.yaw_rad = {std::numeric_limits<double>::infinity()};
  m.frame_yaw_rad = {0};
  const auto s = toTruthSample(decoded(m));
  ASSERT_EQ(s.agents.size(), 1u);  // passed on as they are
  EXPECT_TRUE(std::isnan(s.agents.at(0).position_m.x()));
  EXPECT_TRUE(std::isinf(s.agents.at(0).yaw_rad));
}
