// Command authority where the command takes effect: glint-sim's gate (sim/command_gate.hpp) and
// the world's handling of what passes it.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/command_gate.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

using glint::sim::commandChannelId;
using glint::sim::commandRefusal;

namespace {

glint::velocity_cmd_t command(int target, double vx) {
  glint::velocity_cmd_t c{};
  c.utime = 1000000;
  c.sender_id = target;
  c.target_id = target;
  c.mode = glint::velocity_cmd_t::MODE_VELOCITY;
  c.vel_mps[0] = vx;
  return c;
}

glint::sim::World world() {
  glint::sim::Scenario s = glint::sim::loadScenario(std::string(GLINT_SOURCE_DIR) + "/config/scenarios/formation-converge.yaml");
  s.takeoff_height_m = 0.0;
  return glint::sim::World(s, 0);
}

}  // namespace

TEST(CommandAuthority, ChannelNamesTheAircraft) {
  EXPECT_EQ(commandChannelId("CMD_VEL_0"), 0);
  EXPECT_EQ(commandChannelId("CMD_VEL_12"), 12);
  EXPECT_EQ(commandChannelId("CMD_VEL_"), -1);
  EXPECT_EQ(commandChannelId("CMD_VEL_1x"), -1);
  EXPECT_EQ(commandChannelId("CMD_VEL_99999"), -1);
  EXPECT_EQ(commandChannelId("ODOM_1"), -1);
}

// CMD_VEL_1 with target_id 2 once moved aircraft 2.
TEST(CommandAuthority, TargetMustMatchTheChannel) {
  Eigen::Vector3d v(7, 7, 7);
  EXPECT_EQ(commandRefusal("CMD_VEL_1", command(2, 0.3), 5, &v), "command target does not match its channel");
  EXPECT_EQ(v, Eigen::Vector3d(7, 7, 7));
  EXPECT_EQ(commandRefusal("CMD_VEL_2", command(2, 0.3), 5, &v), "");
  EXPECT_EQ(v, Eigen::Vector3d(0.3, 0, 0));
  EXPECT_EQ(commandRefusal("CMD_VEL_7", command(7, 0.3), 5, &v), "command for an unknown aircraft");
}

// CMD_VEL_1 of 1.7e308 once turned the world's positions into NaN for good.
TEST(CommandAuthority, AbsurdValuesAreRefusedAtTheGate) {
  Eigen::Vector3d v;
  EXPECT_NE(commandRefusal("CMD_VEL_1", command(1, 1.7e308), 5, &v), "");
  EXPECT_NE(commandRefusal("CMD_VEL_1", command(1, NAN), 5, &v), "");
  auto hover = command(1, 1.7e308);
  hover.mode = 9;
  EXPECT_NE(commandRefusal("CMD_VEL_1", hover, 5, &v), "");
}

TEST(CommandAuthority, WorldStaysFiniteUnderAHugeCommand) {
  auto w = world();
  const auto& d = w.scenario().dynamics;
  ASSERT_TRUE(w.setVelocityCommand(1, Eigen::Vector3d(1.7e308, -1.7e308, 1.7e308), w.utime()));
  for (int step = 0; step < 1000; ++step) {
    w.step(0.002);
    if (step % 100 == 0) w.setVelocityCommand(1, Eigen::Vector3d(1.7e308, -1.7e308, 1.7e308), w.utime());
  }
  for (int id = 0; id < w.numAgents(); ++id) {
    ASSERT_TRUE(w.truth(id).position_m.allFinite()) << id;
    ASSERT_TRUE(w.truth(id).vel_mps.allFinite()) << id;
  }
  EXPECT_LE(std::hypot(w.truth(1).vel_mps.x(), w.truth(1).vel_mps.y()), d.max_speed_xy_mps + 1e-9);
  EXPECT_LE(std::abs(w.truth(1).vel_mps.z()), d.max_speed_z_mps + 1e-9);
}

// A far-future stamp once kept a command standing past the timeout: the timeout runs from now at
// the latest.
TEST(CommandAuthority, FutureStampCannotExtendTheTimeout) {
  auto w = world();
  const double timeout_s = w.scenario().dynamics.command_timeout_s;
  ASSERT_TRUE(w.setVelocityCommand(1, Eigen::Vector3d(0.3, 0, 0), w.utime() + 4'000'000'000'000'000));
  const int steps = static_cast<int>(std::ceil((timeout_s + 0.05) / 0.002));
  for (int step = 0; step < steps; ++step) w.step(0.002);
  EXPECT_FALSE(w.commandActive(1));
}
