// autopilot/bridge_messages.hpp: an odometry sample as odometry_t field by field under the
// aircraft's id (passing the receive-side checks), and a velocity command as the bridge's --
// hover zeroes velocity and yaw rate whatever the message says; any other mode is velocity.
#include <gtest/gtest.h>

#include "autopilot/bridge_messages.hpp"

using namespace glint::autopilot;

TEST(BridgeMessages, OdometrySampleToMessage) {
  OdometrySample s;
  s.utime = 4'000'123;
  s.vel_mps = {0.5, -1.25, 0.125};
  s.height_m = 2.5;
  s.roll_rad = 0.05;
  s.pitch_rad = -0.1;
  s.yaw_rad = 3.0;
  s.yaw_rate_radps = 0.2;
  s.height_from_range = true;
  const auto m = toMessage(s, 6);
  EXPECT_EQ(m.utime, 4'000'123);
  EXPECT_EQ(m.sender_id, 6);
  EXPECT_EQ(m.vel_mps[0], 0.5);
  EXPECT_EQ(m.vel_mps[1], -1.25);
  EXPECT_EQ(m.vel_mps[2], 0.125);
  EXPECT_EQ(m.height_m, 2.5);
  EXPECT_EQ(m.roll_rad, 0.05);
  EXPECT_EQ(m.pitch_rad, -0.1);
  EXPECT_EQ(m.yaw_rad, 3.0);
  EXPECT_EQ(m.yaw_rate_radps, 0.2);
}

TEST(BridgeMessages, VelocityCommand) {
  glint::velocity_cmd_t cmd{};
  cmd.mode = glint::velocity_cmd_t::MODE_VELOCITY;
  cmd.vel_mps[0] = 1.0, cmd.vel_mps[1] = -2.0, cmd.vel_mps[2] = 0.5;
  cmd.yaw_rate_radps = 0.3;
  auto c = fromMessage(cmd);
  EXPECT_FALSE(c.hover);
  EXPECT_EQ(c.vel_mps[0], 1.0);
  EXPECT_EQ(c.vel_mps[1], -2.0);
  EXPECT_EQ(c.vel_mps[2], 0.5);
  EXPECT_EQ(c.yaw_rate_radps, 0.3);
  cmd.mode = glint::velocity_cmd_t::MODE_HOVER;  // the numbers in a hover command mean nothing
  c = fromMessage(cmd);
  EXPECT_TRUE(c.hover);
  EXPECT_EQ(c.vel_mps[0], 0.0);
  EXPECT_EQ(c.vel_mps[1], 0.0);
  EXPECT_EQ(c.vel_mps[2], 0.0);
  EXPECT_EQ(c.yaw_rate_radps, 0.0);
}
