// swarm/formation_message.hpp: a FORMATION message as the evaluation's shape -- leader and time
// kept, each agent's offset by id, entries that are not 3 finite numbers left out, and counts that
// disagree with the arrays (hostile or truncated) bounded by the shortest.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "swarm/formation_message.hpp"

using glint::eval::toFormationShape;

TEST(FormationMessage, OffsetsById) {
  glint::formation_t m{};
  m.utime = 42;
  m.leader_id = 2;
  m.num_agents = 3;
  m.agent_id = {2, 0, 5};
  m.offset_m = {{0, 0, 0}, {1.5, -2, 0.25}, {-3, 4, 1}};
  const auto s = toFormationShape(m);
  EXPECT_EQ(s.utime, 42);
  EXPECT_EQ(s.leader_id, 2);
  ASSERT_EQ(s.offsets_m.size(), 3u);
  EXPECT_EQ(s.offsets_m.at(2), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(s.offsets_m.at(0), Eigen::Vector3d(1.5, -2, 0.25));
  EXPECT_EQ(s.offsets_m.at(5), Eigen::Vector3d(-3, 4, 1));
}

TEST(FormationMessage, BadEntriesLeftOut) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  glint::formation_t m{};
  m.num_agents = 5;
  m.agent_id = {0, 1, 2, 3, 4};
  m.offset_m = {{1, 0, 0}, {nan, 0, 0}, {0, std::numeric_limits<double>::infinity(), 0}, {1, 2}, {0, 0, 3}};
  const auto s = toFormationShape(m);
  ASSERT_EQ(s.offsets_m.size(), 2u);
  EXPECT_EQ(s.offsets_m.count(0), 1u);
  EXPECT_EQ(s.offsets_m.count(4), 1u);
  EXPECT_EQ(s.offsets_m.at(4).z(), 3.0);
}

TEST(FormationMessage, CountsBoundedByTheShortestArray) {
  glint::formation_t m{};
  m.agent_id = {0, 1, 2};
  m.offset_m = {{1, 0, 0}, {2, 0, 0}};
  m.num_agents = 10;  // more than either array
  EXPECT_EQ(toFormationShape(m).offsets_m.size(), 2u);
  m.num_agents = 1;  // fewer: only the first
  auto s = toFormationShape(m);
  ASSERT_EQ(s.offsets_m.size(), 1u);
  EXPECT_EQ(s.offsets_m.at(0).x(), 1.0);
  m.num_agents = -4;  // negative: none
  EXPECT_TRUE(toFormationShape(m).offsets_m.empty());
  m.num_agents = 3;
  m.agent_id = {7};  // ids shorter than offsets
  s = toFormationShape(m);
  ASSERT_EQ(s.offsets_m.size(), 1u);
  EXPECT_EQ(s.offsets_m.at(7).x(), 1.0);
}

TEST(FormationMessage, DuplicateIdKeepsTheLast) {
  glint::formation_t m{};
  m.num_agents = 2;
  m.agent_id = {3, 3};
  m.offset_m = {{1, 0, 0}, {2, 0, 0}};
  const auto s = toFormationShape(m);
  ASSERT_EQ(s.offsets_m.size(), 1u);
  EXPECT_EQ(s.offsets_m.at(3).x(), 2.0);
}
