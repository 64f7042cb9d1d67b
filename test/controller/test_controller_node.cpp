// ControllerNode: which relative poses the formation controller acts on.
#include <gtest/gtest.h>

#include "controller/controller_node.hpp"

namespace {

glint::formation_t square() {
  glint::formation_t f{};
  f.leader_id = 0;
  f.agent_id = {0, 1, 2};
  f.offset_m = {{0, 0, 0}, {1, 1, 0}, {-1, 1, 0}};
  f.num_agents = 3;
  return f;
}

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
  EXPECT_TRUE(node.onFormation(square()).empty());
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
