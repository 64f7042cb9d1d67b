// ControllerNode: which relative poses the formation controller acts on.
#include <gtest/gtest.h>

#include "controller/controller_node.hpp"
#include "formation_messages.hpp"

namespace {

using glint::testing::threeAircraftFormation;

glint::relative_pose_t pose(int target, int8_t source, double x, double y) {
  glint::relative_pose_t p{};
  p.utime = 1000000;
  p.sender_id = 1;
  p.target_id = target;
  p.source = source;
  p.valid = true;
  p.position_m[0] = x;
  p.position_m[1] = y;
  return p;
}

glint::velocity_cmd_t commandFor(const std::vector<glint::relative_pose_t>& poses) {
  glint::controller::ControllerNode node(1, {});
  EXPECT_TRUE(node.onFormation(threeAircraftFormation()).empty());
  glint::relative_poses_t msg{};
  msg.utime = 1000000;
  msg.sender_id = 1;
  msg.poses = poses;
  msg.num_poses = static_cast<int32_t>(poses.size());
  std::vector<glint::velocity_cmd_t> out;
  EXPECT_TRUE(node.onRelativePoses(msg, &out).empty());
  EXPECT_EQ(out.size(), 1u);
  return out.empty() ? glint::velocity_cmd_t{} : out.front();
}

}  // namespace

TEST(ControllerNode, UsesUwbAndIgnoresCameraOnlySources) {
  using P = glint::relative_pose_t;
  const auto uwb_only = commandFor({pose(0, P::SOURCE_UWB, -1.2, -0.9), pose(2, P::SOURCE_UWB, -2.1, 0.2)});
  const auto with_camera = commandFor({pose(0, P::SOURCE_UWB, -1.2, -0.9), pose(0, P::SOURCE_REFLECTION, 3.0, 3.0),
                                       pose(2, P::SOURCE_UWB, -2.1, 0.2), pose(2, P::SOURCE_MARKER_BASELINE, 5.0, 0.0)});
  EXPECT_EQ(uwb_only.mode, glint::velocity_cmd_t::MODE_VELOCITY);
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(uwb_only.vel_mps[a], with_camera.vel_mps[a]);
}

TEST(ControllerNode, PrefersFusedOverUwb) {
  using P = glint::relative_pose_t;
  const auto fused_only = commandFor({pose(0, P::SOURCE_FUSED, -1.0, -1.0), pose(2, P::SOURCE_FUSED, -2.0, 0.0)});
  const auto both = commandFor({pose(0, P::SOURCE_UWB, -3.0, 2.0), pose(0, P::SOURCE_FUSED, -1.0, -1.0),
                                pose(2, P::SOURCE_FUSED, -2.0, 0.0), pose(2, P::SOURCE_UWB, 1.0, 1.0)});
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(fused_only.vel_mps[a], both.vel_mps[a]);
  // In its place already (the square seen from agent 1): no command to speak of.
  EXPECT_NEAR(std::hypot(fused_only.vel_mps[0], fused_only.vel_mps[1]), 0.0, 1e-9);
}

namespace {

glint::odometry_t leaderOdometry(int64_t utime) {
  glint::odometry_t o{};
  o.utime = utime;
  o.sender_id = 0;
  o.height_m = 1.5;
  return o;
}

}  // namespace

// One far-future ODOM_0 to the leader's controller once left its last command standing (it never
// commanded again): refused, never the reference; the leader keeps commanding at 10 Hz.
TEST(ControllerNode, FarFutureOdometryDoesNotStopTheLeader) {
  glint::controller::ControllerNodeOptions options;
  options.leader = true;
  glint::controller::ControllerNode node(0, options);
  ASSERT_TRUE(node.onFormation(threeAircraftFormation()).empty());
  std::vector<glint::velocity_cmd_t> out;
  for (int64_t u = 0; u < 2000000; u += 20000) ASSERT_TRUE(node.onOdometry(leaderOdometry(u), &out).empty());
  const auto before = out.size();
  EXPECT_EQ(before, 20u);
  const auto refused = node.onOdometry(leaderOdometry(int64_t{3'000'000'000'000'000}), &out);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_NE(refused[0].find("jumped ahead"), std::string::npos) << refused[0];
  for (int64_t u = 2000000; u < 4000000; u += 20000) ASSERT_TRUE(node.onOdometry(leaderOdometry(u), &out).empty());
  EXPECT_EQ(out.size() - before, 20u);
  EXPECT_EQ(out.back().utime, 3900000);
}

// Values beyond the bounds table are refused: a velocity of 1e20, a formation 1e9 m wide, a pose
// 4e18 m away.
TEST(ControllerNode, RefusesAbsurdValues) {
  glint::controller::ControllerNodeOptions options;
  options.leader = true;
  glint::controller::ControllerNode leader(0, options);
  std::vector<glint::velocity_cmd_t> out;
  auto odom = leaderOdometry(100000);
  odom.vel_mps[0] = 1e20;
  EXPECT_EQ(leader.onOdometry(odom, &out).size(), 1u);
  auto wide = threeAircraftFormation();
  wide.offset_m[1][0] = 1e9;
  EXPECT_EQ(leader.onFormation(wide).size(), 1u);
  EXPECT_FALSE(leader.controller().hasShape());

  glint::controller::ControllerNode follower(1, {});
  ASSERT_TRUE(follower.onFormation(threeAircraftFormation()).empty());
  glint::relative_poses_t msg{};
  msg.utime = 1000000;
  msg.sender_id = 1;
  msg.poses = {pose(0, glint::relative_pose_t::SOURCE_FUSED, -4e18, 0.0)};
  msg.num_poses = 1;
  EXPECT_EQ(follower.onRelativePoses(msg, &out).size(), 1u);
  EXPECT_TRUE(out.empty());
}
