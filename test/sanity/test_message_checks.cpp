// The bounds table on every message type: what the simulator and the processes send passes,
// finite but absurd values do not.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sanity/carried_range.hpp"
#include "sanity/message_checks.hpp"

using glint::sanity::check;

namespace {

glint::odometry_t odometry() {
  glint::odometry_t o{};
  o.utime = 12'345'678;
  o.sender_id = 3;
  o.vel_mps[0] = 0.8;
  o.height_m = 1.5;
  o.yaw_rad = -3.1;
  return o;
}

glint::uwb_range_t range(int64_t utime) {
  glint::uwb_range_t r{};
  r.utime = utime;
  r.sender_id = -1;
  r.initiator_id = 2;
  r.responder_id = 0;
  r.range_m = 3.2;
  r.initiator_tag = r.responder_tag = -1;
  return r;
}

glint::agent_state_t state() {
  glint::agent_state_t s{};
  s.utime = 12'345'678;
  s.sender_id = 2;
  s.vel_mps[1] = -0.4;
  s.height_m = 1.0;
  s.ranges = {*glint::sanity::carry(range(s.utime - 50000), s.utime)};
  s.num_ranges = 1;
  return s;
}

}  // namespace

TEST(MessageChecks, HonestMessagesPass) {
  EXPECT_STREQ(check(odometry()), "");
  EXPECT_STREQ(check(state()), "");
  EXPECT_STREQ(check(range(12'000'000)), "");
  EXPECT_STREQ(glint::sanity::checkCarriedRange(state().ranges[0], state().utime), "");
  glint::velocity_cmd_t c{};
  c.utime = 1;
  c.sender_id = c.target_id = 1;
  c.vel_mps[0] = 1.0;
  EXPECT_STREQ(check(c), "");
  glint::formation_t f{};
  f.leader_id = 0;
  f.sender_id = -1;
  f.agent_id = {0, 1};
  f.offset_m = {{0, 0, 0}, {2, -1, 0.5}};
  f.num_agents = 2;
  EXPECT_STREQ(check(f), "");
}

TEST(MessageChecks, AbsurdValuesAreRefused) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {1e20, -51.0, 1.7e308, inf, std::nan("")}) {
    auto o = odometry();
    o.vel_mps[2] = v;
    EXPECT_STRNE(check(o), "") << v;
    auto s = state();
    s.vel_mps[0] = v;
    EXPECT_STRNE(check(s), "") << v;
    glint::velocity_cmd_t c{};
    c.target_id = 1;
    c.vel_mps[1] = v;
    EXPECT_STRNE(check(c), "") << v;
  }
  auto o = odometry();
  o.utime = std::numeric_limits<int64_t>::max();
  EXPECT_STRNE(check(o), "");
  o = odometry();
  o.utime = -1;
  EXPECT_STRNE(check(o), "");
  o = odometry();
  o.height_m = 1e6;
  EXPECT_STRNE(check(o), "");
  o = odometry();
  o.roll_rad = 7.0;
  EXPECT_STRNE(check(o), "");
  auto s = state();
  s.num_ranges = 2;  // disagrees with the array
  EXPECT_STRNE(check(s), "");
  auto r = range(12'000'000);
  r.range_m = 0.0;
  EXPECT_STRNE(check(r), "");
  r.range_m = 5000.0;
  EXPECT_STRNE(check(r), "");
  s = state();
  s.ranges[0].range_mm = 0;
  EXPECT_STRNE(glint::sanity::checkCarriedRange(s.ranges[0], s.utime), "");
  s.ranges[0].range_mm = 1'000'001;
  EXPECT_STRNE(glint::sanity::checkCarriedRange(s.ranges[0], s.utime), "");
  s = state();
  s.ranges[0].age_us = -60'000'000;
  EXPECT_STRNE(glint::sanity::checkCarriedRange(s.ranges[0], s.utime), "");
  glint::relative_poses_t p{};
  p.utime = 1;
  p.sender_id = 1;
  p.poses.resize(1);
  p.poses[0].valid = true;
  p.poses[0].utime = 1;
  p.poses[0].position_m[0] = -5e18;
  p.num_poses = 1;
  EXPECT_STRNE(check(p), "");
}

// Antennas: tag ids in range, distinct, lever arms finite and within 5 m, counts consistent.
TEST(MessageChecks, TagTablesAndRangeTagsAreBounded) {
  glint::agent_state_t s = state();
  s.tag_id = {0, 7};
  s.tag_offset_m = {{0.15, 0.0, -0.05}, {0.0, 0.15, 0.0}};
  s.num_tags = 2;
  s.ranges[0].initiator_tag = 7;
  s.ranges[0].responder_tag = -1;
  EXPECT_STREQ(check(s), "");
  EXPECT_STREQ(glint::sanity::checkCarriedRange(s.ranges[0], s.utime), "");
  auto bad = s;
  bad.num_tags = 3;
  EXPECT_STRNE(check(bad), "");
  bad = s;
  bad.tag_id[1] = 0;
  EXPECT_STREQ(check(bad), "agent state tag ids not distinct");
  bad = s;
  bad.tag_id[0] = 5000;
  EXPECT_STREQ(check(bad), "agent state tag id out of bounds");
  bad = s;
  bad.tag_offset_m[1][2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_STREQ(check(bad), "agent state tag offset not finite or beyond 5 m");
  bad = s;
  bad.tag_offset_m[0][0] = 6.0;
  EXPECT_STREQ(check(bad), "agent state tag offset not finite or beyond 5 m");
  auto r = range(12'000'000);
  r.responder_tag = -2;
  EXPECT_STREQ(check(r), "range tag id out of bounds");
  r.responder_tag = 1024;
  EXPECT_STREQ(check(r), "range tag id out of bounds");
  auto c = s.ranges[0];
  c.responder_tag = -2;
  EXPECT_STREQ(glint::sanity::checkCarriedRange(c, s.utime), "carried range tag id out of bounds");
  c.responder_tag = 1024;
  EXPECT_STREQ(glint::sanity::checkCarriedRange(c, s.utime), "carried range tag id out of bounds");
}
