// Encode -> decode round trip of every message type, in the build type of the suite (Release):
// guards against GCC 12 zeroing decoded doubles without -fno-strict-aliasing (docs/lcm.md).
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/blob_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/relative_pose_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/dataset_info_t.hpp>
#include <glint/status_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include <vector>

namespace {

template <class Msg>
Msg roundTrip(const Msg& in) {
  std::vector<uint8_t> buffer(in.getEncodedSize());
  EXPECT_EQ(in.encode(buffer.data(), 0, static_cast<int>(buffer.size())), static_cast<int>(buffer.size()));
  Msg out;
  EXPECT_EQ(out.decode(buffer.data(), 0, static_cast<int>(buffer.size())), static_cast<int>(buffer.size()));
  return out;
}

glint::carried_range_t carried(int32_t age_us, int a, int b, int32_t range_mm) {
  glint::carried_range_t c{};
  c.age_us = age_us;
  c.initiator_id = static_cast<int16_t>(a);
  c.responder_id = static_cast<int16_t>(b);
  c.range_mm = range_mm;
  c.initiator_tag = c.responder_tag = -1;
  return c;
}

glint::uwb_range_t makeRange(int64_t utime, int a, int b, double range_m) {
  glint::uwb_range_t r;
  r.utime = utime;
  r.sender_id = -1;
  r.initiator_id = a;
  r.responder_id = b;
  r.range_m = range_m;
  r.initiator_tag = -1;
  r.responder_tag = -1;
  return r;
}

glint::relative_pose_t makePose(int target, double x) {
  glint::relative_pose_t p{};
  p.utime = 1234567;
  p.sender_id = 2;
  p.target_id = target;
  p.source = glint::relative_pose_t::SOURCE_FUSED;
  p.valid = true;
  p.stale = false;
  p.position_m[0] = x;
  p.position_m[1] = -2.25;
  p.position_m[2] = 0.125;
  p.yaw_rad = 6.2657;
  for (int k = 0; k < 16; ++k) p.covariance[k] = 0.01 * (k + 1);
  p.cost = 0.0421;
  p.heading_margin = 3.5;
  p.num_measurements = 301;
  p.age_s = 0.04;
  p.sources = glint::relative_pose_t::SOURCE_BIT_UWB | glint::relative_pose_t::SOURCE_BIT_REFLECTION |
              glint::relative_pose_t::SOURCE_BIT_RANGE;
  return p;
}

}  // namespace

TEST(Messages, UwbRangeRoundTrip) {
  const auto out = roundTrip(makeRange(1700000000123456, 3, 4, 2.718281828));
  EXPECT_EQ(out.utime, 1700000000123456);
  EXPECT_EQ(out.initiator_id, 3);
  EXPECT_EQ(out.responder_id, 4);
  EXPECT_DOUBLE_EQ(out.range_m, 2.718281828);
}

TEST(Messages, OdometryRoundTrip) {
  glint::odometry_t in{};
  in.utime = 42;
  in.sender_id = 1;
  in.vel_mps[0] = 0.31;
  in.vel_mps[1] = -0.27;
  in.vel_mps[2] = 0.05;
  in.height_m = 1.23;
  in.roll_rad = 0.01;
  in.pitch_rad = -0.02;
  in.yaw_rad = 3.0;
  in.yaw_rate_radps = -0.1;
  const auto out = roundTrip(in);
  EXPECT_DOUBLE_EQ(out.vel_mps[0], 0.31);
  EXPECT_DOUBLE_EQ(out.vel_mps[1], -0.27);
  EXPECT_DOUBLE_EQ(out.vel_mps[2], 0.05);
  EXPECT_DOUBLE_EQ(out.height_m, 1.23);
  EXPECT_DOUBLE_EQ(out.roll_rad, 0.01);
  EXPECT_DOUBLE_EQ(out.pitch_rad, -0.02);
  EXPECT_DOUBLE_EQ(out.yaw_rad, 3.0);
  EXPECT_DOUBLE_EQ(out.yaw_rate_radps, -0.1);
}

TEST(Messages, AgentStateRoundTrip) {
  glint::agent_state_t in{};
  in.utime = 100000;
  in.sender_id = 4;
  in.vel_mps[0] = 0.1;
  in.vel_mps[1] = 0.2;
  in.vel_mps[2] = -0.3;
  in.height_m = 1.5;
  in.yaw_rad = 0.75;
  in.yaw_rate_radps = 0.02;
  in.ranges = {carried(1000, 4, 1, 1500), carried(-500, 2, 4, 3250)};
  in.num_ranges = 2;
  const auto out = roundTrip(in);
  ASSERT_EQ(out.num_ranges, 2);
  ASSERT_EQ(out.ranges.size(), 2u);
  EXPECT_EQ(out.ranges[1].range_mm, 3250);
  EXPECT_EQ(out.ranges[1].age_us, -500);
  EXPECT_EQ(out.ranges[1].initiator_id, 2);
  EXPECT_FLOAT_EQ(out.vel_mps[2], -0.3f);
  EXPECT_FLOAT_EQ(out.height_m, 1.5f);
  EXPECT_FLOAT_EQ(out.yaw_rad, 0.75f);
}

TEST(Messages, BlobObservationRoundTrip) {
  glint::blob_t blob{};
  blob.row_px = 240.5;
  blob.col_px = 376.25;
  blob.area_px = 9;
  blob.box_row_px = 239;
  blob.box_col_px = 375;
  blob.box_height_px = 3;
  blob.box_width_px = 3;
  blob.blob_class = glint::blob_t::CLASS_REFLECTION;
  blob.transmitter_id = 3;
  blob.extent_v_px = 4.5;
  blob.extent_h_px = 2.5;
  glint::blob_observation_t in{};
  in.utime = 16667;
  in.sender_id = 1;
  in.camera_id = 0;
  in.image_height_px = 480;
  in.image_width_px = 752;
  in.threshold = 120;
  in.height_m = 2.0;
  in.roll_rad = 0.03;
  in.pitch_rad = -0.04;
  in.blobs = {blob, blob};
  in.num_blobs = 2;
  const auto out = roundTrip(in);
  ASSERT_EQ(out.blobs.size(), 2u);
  EXPECT_DOUBLE_EQ(out.blobs[0].row_px, 240.5);
  EXPECT_DOUBLE_EQ(out.blobs[1].col_px, 376.25);
  EXPECT_DOUBLE_EQ(out.blobs[1].extent_v_px, 4.5);
  EXPECT_EQ(out.blobs[1].blob_class, glint::blob_t::CLASS_REFLECTION);
  EXPECT_EQ(out.blobs[1].transmitter_id, 3);
  EXPECT_DOUBLE_EQ(out.pitch_rad, -0.04);
}

TEST(Messages, BlobRoundTrip) {
  glint::blob_t in{};
  in.row_px = 1.5;
  in.col_px = 2.5;
  in.area_px = 1;
  in.blob_class = glint::blob_t::CLASS_DIRECT;
  in.transmitter_id = -1;
  const auto out = roundTrip(in);
  EXPECT_DOUBLE_EQ(out.row_px, 1.5);
  EXPECT_DOUBLE_EQ(out.col_px, 2.5);
  EXPECT_EQ(out.transmitter_id, -1);
}

TEST(Messages, ImageRoundTrip) {
  glint::image_t in{};
  in.utime = 7;
  in.width_px = 752;
  in.height_px = 480;
  in.row_stride_bytes = 752;
  in.pixel_format = glint::image_t::FORMAT_MONO8;
  in.data.resize(752 * 480);
  for (size_t k = 0; k < in.data.size(); ++k) in.data[k] = static_cast<uint8_t>(k * 31);
  in.size_bytes = static_cast<int32_t>(in.data.size());
  const auto out = roundTrip(in);
  ASSERT_EQ(out.data.size(), in.data.size());
  EXPECT_EQ(out.data, in.data);
}

TEST(Messages, RelativePoseRoundTrip) {
  const auto out = roundTrip(makePose(3, 1.75));
  EXPECT_DOUBLE_EQ(out.position_m[0], 1.75);
  EXPECT_DOUBLE_EQ(out.position_m[1], -2.25);
  EXPECT_DOUBLE_EQ(out.yaw_rad, 6.2657);
  EXPECT_DOUBLE_EQ(out.covariance[15], 0.16);
  EXPECT_DOUBLE_EQ(out.cost, 0.0421);
  EXPECT_DOUBLE_EQ(out.heading_margin, 3.5);
  EXPECT_DOUBLE_EQ(out.age_s, 0.04);
  EXPECT_TRUE(out.valid);
  EXPECT_EQ(out.source, glint::relative_pose_t::SOURCE_FUSED);
  EXPECT_EQ(out.sources, 7);
}

TEST(Messages, RelativePosesRoundTrip) {
  glint::relative_poses_t in{};
  in.utime = 5;
  in.sender_id = 2;
  in.poses = {makePose(1, 0.5), makePose(3, -4.0)};
  in.num_poses = 2;
  const auto out = roundTrip(in);
  ASSERT_EQ(out.poses.size(), 2u);
  EXPECT_DOUBLE_EQ(out.poses[1].position_m[0], -4.0);
  EXPECT_EQ(out.poses[1].target_id, 3);
}

TEST(Messages, VelocityCmdRoundTrip) {
  glint::velocity_cmd_t in{};
  in.utime = 9;
  in.sender_id = 1;
  in.target_id = 1;
  in.mode = glint::velocity_cmd_t::MODE_VELOCITY;
  in.vel_mps[0] = 0.3;
  in.vel_mps[1] = -0.15;
  in.vel_mps[2] = 0.05;
  in.yaw_rate_radps = 0.0;
  const auto out = roundTrip(in);
  EXPECT_DOUBLE_EQ(out.vel_mps[0], 0.3);
  EXPECT_DOUBLE_EQ(out.vel_mps[1], -0.15);
  EXPECT_DOUBLE_EQ(out.vel_mps[2], 0.05);
}

TEST(Messages, FormationRoundTrip) {
  glint::formation_t in{};
  in.leader_id = 0;
  in.agent_id = {0, 1, 2};
  in.offset_m = {{0, 0, 0}, {1.5, 1.5, 0}, {-1.5, 1.5, 0.25}};
  in.num_agents = 3;
  const auto out = roundTrip(in);
  ASSERT_EQ(out.offset_m.size(), 3u);
  EXPECT_DOUBLE_EQ(out.offset_m[2][0], -1.5);
  EXPECT_DOUBLE_EQ(out.offset_m[2][2], 0.25);
  EXPECT_EQ(out.agent_id[2], 2);
}

TEST(Messages, TruthRoundTrip) {
  glint::truth_t in{};
  in.utime = 20000;
  in.sender_id = -1;
  in.agent_id = {0, 1};
  in.position_m = {{1.0, 2.0, 3.0}, {-1.0, -2.0, 0.5}};
  in.vel_mps = {{0.1, 0.2, 0.3}, {0.0, 0.0, -0.1}};
  in.yaw_rad = {0.5, -0.5};
  in.frame_yaw_rad = {1.1, 2.2};
  in.num_agents = 2;
  const auto out = roundTrip(in);
  EXPECT_DOUBLE_EQ(out.position_m[1][2], 0.5);
  EXPECT_DOUBLE_EQ(out.vel_mps[1][2], -0.1);
  EXPECT_DOUBLE_EQ(out.frame_yaw_rad[1], 2.2);
}

TEST(Messages, StatusRoundTrip) {
  glint::status_t in{};
  in.utime = 1;
  in.sender_id = 3;
  in.process = "glint-estimator";
  in.state = glint::status_t::STATE_RUNNING;
  in.uptime_s = 12.5;
  in.messages_received = 1000;
  in.decode_errors = 2;
  in.receive_rate_hz = 250.5;
  in.publish_rate_hz = 10.0;
  in.detail = "ok";
  const auto out = roundTrip(in);
  EXPECT_EQ(out.process, "glint-estimator");
  EXPECT_DOUBLE_EQ(out.uptime_s, 12.5);
  EXPECT_DOUBLE_EQ(out.receive_rate_hz, 250.5);
  EXPECT_EQ(out.decode_errors, 2);
  EXPECT_EQ(out.detail, "ok");
}

TEST(Messages, TruncatedBufferIsRejected) {
  const auto pose = makePose(1, 1.0);
  std::vector<uint8_t> buffer(pose.getEncodedSize());
  pose.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
  glint::relative_pose_t out;
  EXPECT_LT(out.decode(buffer.data(), 0, static_cast<int>(buffer.size()) - 5), 0);
  glint::odometry_t foreign;  // another type's fingerprint
  EXPECT_LT(foreign.decode(buffer.data(), 0, static_cast<int>(buffer.size())), 0);
}

TEST(Messages, AntennasAndDatasetInfoRoundTrip) {
  glint::agent_state_t in{};
  in.utime = 100000;
  in.sender_id = 2;
  auto r = carried(1000, 2, 1, 1500);
  r.initiator_tag = 1;
  r.responder_tag = 0;
  in.ranges = {r};
  in.num_ranges = 1;
  in.tag_id = {0, 1};
  in.tag_offset_m = {{0.13189, -0.17245, -0.05249}, {-0.17542, 0.15712, -0.05307}};
  in.num_tags = 2;
  const auto out = roundTrip(in);
  ASSERT_EQ(out.num_tags, 2);
  EXPECT_EQ(out.ranges[0].initiator_tag, 1);
  EXPECT_EQ(out.ranges[0].responder_tag, 0);
  EXPECT_FLOAT_EQ(out.tag_offset_m[1][1], 0.15712f);
  glint::dataset_info_t d{};
  d.utime = 1665477211000000;
  d.sender_id = -1;
  d.format = "miluv";
  d.source = "test/data/miluv-excerpt";
  d.odometry_kind = glint::dataset_info_t::ODOMETRY_MOCAP_DERIVED;
  d.odometry = "mocap-derived odometry";
  d.odometry_noise_mps = 0.05;
  d.height_kind = glint::dataset_info_t::HEIGHT_MEASURED;
  const auto back = roundTrip(d);
  EXPECT_EQ(back.format, "miluv");
  EXPECT_EQ(back.odometry_kind, glint::dataset_info_t::ODOMETRY_MOCAP_DERIVED);
  EXPECT_DOUBLE_EQ(back.odometry_noise_mps, 0.05);
}
