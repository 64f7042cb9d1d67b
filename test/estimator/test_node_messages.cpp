// estimator/node_messages.cpp: agent_state_t and blob_observation_t to the localizer's structs
// field by field (tags paired by index, the shorter array wins; blob classes to kinds), a
// LocalizedPose to relative_pose_t (source per kind, row-major covariance) and a LocalizerOutput
// in publication order; the plausibility check (non-finite, beyond 1 km) and what an implausible
// valid pose becomes (invalid, numbers zeroed, identity kept, a reason).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "estimator/node_messages.hpp"

using namespace glint::estimator;

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();

LocalizedPose pose(int target, PoseKind kind, const Eigen::Vector3d& p) {
  LocalizedPose lp;
  lp.target_id = target;
  lp.kind = kind;
  lp.valid = true;
  lp.utime = 5000;
  lp.p_m = p;
  lp.yaw_rad = 0.5;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) lp.cov(r, c) = 10 * r + c;
  lp.cost = 1.25;
  lp.heading_margin = 3.5;
  lp.num_measurements = 17;
  lp.age_s = 0.2;
  lp.sources = 5;
  return lp;
}
}  // namespace

TEST(NodeMessages, AgentStateToSample) {
  glint::agent_state_t m{};
  m.utime = 123456;
  m.sender_id = 4;
  m.vel_mps[0] = 1.0, m.vel_mps[1] = -2.0, m.vel_mps[2] = 0.5;
  m.height_m = 1.75;
  m.yaw_rad = 0.3;
  m.yaw_rate_radps = -0.1;
  glint::carried_range_t r{};
  r.age_us = 3456;  // measured at 120000
  r.initiator_id = 4;
  r.responder_id = 9;
  r.range_mm = 3250;
  r.initiator_tag = 2;
  r.responder_tag = -1;
  m.ranges = {r};
  m.num_ranges = 1;
  m.tag_id = {2, 7, 8};
  m.tag_offset_m = {{0.1, 0.2, 0.3}, {-0.1, 0.0, 0.05}};  // one fewer offset than ids: 8 left out
  m.num_tags = 3;
  const AgentStateSample s = toSample(m);
  EXPECT_EQ(s.utime, 123456);
  EXPECT_EQ(s.id, 4);
  EXPECT_EQ(s.vel_mps, Eigen::Vector3d(1.0, -2.0, 0.5));
  EXPECT_EQ(s.height_m, 1.75);
  EXPECT_EQ(s.yaw_rad, 0.3f);  // carried as floats
  EXPECT_EQ(s.yaw_rate_radps, -0.1f);
  ASSERT_EQ(s.ranges.size(), 1u);
  EXPECT_EQ(s.ranges[0].utime, 120000);
  EXPECT_EQ(s.ranges[0].id_a, 4);
  EXPECT_EQ(s.ranges[0].id_b, 9);
  EXPECT_EQ(s.ranges[0].range_m, 3.25);
  EXPECT_EQ(s.ranges[0].tag_a, 2);
  EXPECT_EQ(s.ranges[0].tag_b, -1);
  ASSERT_EQ(s.tags_m.size(), 2u);
  EXPECT_EQ(s.tags_m.at(2), Eigen::Vector3d(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(s.tags_m.at(7), Eigen::Vector3d(-0.1f, 0.0f, 0.05f));
  EXPECT_EQ(s.tags_m.count(8), 0u);
}

TEST(NodeMessages, BlobObservationToFrame) {
  glint::blob_observation_t m{};
  m.utime = 777;
  m.height_m = 2.0;
  m.roll_rad = 0.01;
  m.pitch_rad = -0.02;
  const int8_t classes[] = {glint::blob_t::CLASS_DIRECT, glint::blob_t::CLASS_REFLECTION,
                            glint::blob_t::CLASS_UNKNOWN, glint::blob_t::CLASS_BACKGROUND, 42};
  for (int k = 0; k < 5; ++k) {
    glint::blob_t b{};
    b.row_px = 10.0 + k;
    b.col_px = 20.5 - k;
    b.area_px = 3 * k;
    b.blob_class = classes[k];
    b.transmitter_id = k - 1;
    b.extent_v_px = 0.5 * k;
    b.extent_h_px = 0.25 * k;
    m.blobs.push_back(b);
  }
  m.num_blobs = 5;
  const BlobFrame f = toBlobFrame(m);
  EXPECT_EQ(f.utime, 777);
  EXPECT_EQ(f.height_m, 2.0);
  EXPECT_EQ(f.roll_rad, 0.01);
  EXPECT_EQ(f.pitch_rad, -0.02);
  ASSERT_EQ(f.blobs.size(), 5u);
  const BlobKind kinds[] = {BlobKind::kDirect, BlobKind::kReflection, BlobKind::kOther, BlobKind::kOther,
                            BlobKind::kOther};
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(f.blobs[k].kind, kinds[k]) << k;
    EXPECT_EQ(f.blobs[k].transmitter_id, k - 1);
    EXPECT_EQ(f.blobs[k].row_px, 10.0 + k);
    EXPECT_EQ(f.blobs[k].col_px, 20.5 - k);
    EXPECT_EQ(f.blobs[k].area_px, 3 * k);
    EXPECT_EQ(f.blobs[k].extent_v_px, 0.5 * k);
    EXPECT_EQ(f.blobs[k].extent_h_px, 0.25 * k);
  }
}

TEST(NodeMessages, PoseToMessage) {
  const auto lp = pose(3, PoseKind::kUwb, {1.0, 2.0, -0.5});
  const auto m = toMessage(8, lp);
  EXPECT_EQ(m.utime, 5000);
  EXPECT_EQ(m.sender_id, 8);
  EXPECT_EQ(m.target_id, 3);
  EXPECT_EQ(m.source, glint::relative_pose_t::SOURCE_UWB);
  EXPECT_EQ(m.valid, 1);
  EXPECT_EQ(m.stale, 0);
  EXPECT_EQ(m.position_m[0], 1.0);
  EXPECT_EQ(m.position_m[1], 2.0);
  EXPECT_EQ(m.position_m[2], -0.5);
  EXPECT_EQ(m.yaw_rad, 0.5);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(m.covariance[4 * r + c], 10 * r + c);  // row-major
  EXPECT_EQ(m.cost, 1.25);
  EXPECT_EQ(m.heading_margin, 3.5);
  EXPECT_EQ(m.num_measurements, 17);
  EXPECT_EQ(m.age_s, 0.2);
  EXPECT_EQ(m.sources, 5);
  EXPECT_EQ(toMessage(0, pose(1, PoseKind::kReflection, Eigen::Vector3d::Zero())).source, glint::relative_pose_t::SOURCE_REFLECTION);
  EXPECT_EQ(toMessage(0, pose(1, PoseKind::kMarkerBaseline, Eigen::Vector3d::Zero())).source,
            glint::relative_pose_t::SOURCE_MARKER_BASELINE);
  EXPECT_EQ(toMessage(0, pose(1, PoseKind::kFused, Eigen::Vector3d::Zero())).source, glint::relative_pose_t::SOURCE_FUSED);
}

TEST(NodeMessages, OutputInPublicationOrder) {
  LocalizerOutput out;
  out.utime = 9000;
  for (int id : {5, 2}) {
    NeighbourEstimates n;
    n.id = id;
    n.uwb = pose(id, PoseKind::kUwb, {1, 0, 0});
    if (id == 2) n.reflection = pose(id, PoseKind::kReflection, {2, 0, 0});
    n.fused = pose(id, PoseKind::kFused, {3, 0, 0});
    out.neighbours[id] = n;
  }
  const auto m = toMessage(1, out);
  EXPECT_EQ(m.utime, 9000);
  EXPECT_EQ(m.sender_id, 1);
  ASSERT_EQ(m.num_poses, 5);
  ASSERT_EQ(m.poses.size(), 5u);
  // Every UWB pose (by id), then the camera's, then every fused one.
  const std::pair<int, int8_t> order[] = {{2, glint::relative_pose_t::SOURCE_UWB},
                                         {5, glint::relative_pose_t::SOURCE_UWB},
                                         {2, glint::relative_pose_t::SOURCE_REFLECTION},
                                         {2, glint::relative_pose_t::SOURCE_FUSED},
                                         {5, glint::relative_pose_t::SOURCE_FUSED}};
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(m.poses[k].target_id, order[k].first) << k;
    EXPECT_EQ(m.poses[k].source, order[k].second) << k;
    EXPECT_EQ(m.poses[k].sender_id, 1);
  }
  EXPECT_EQ(toMessage(1, LocalizerOutput{}).num_poses, 0);
}

TEST(NodeMessages, ImplausiblePose) {
  auto m = toMessage(0, pose(1, PoseKind::kUwb, {600.0, 800.0, 0.0}));  // exactly 1 km
  EXPECT_STREQ(implausiblePose(m), "");
  m.position_m[2] = 0.001;
  EXPECT_STREQ(implausiblePose(m), "farther than 1 km");
  m = toMessage(0, pose(1, PoseKind::kUwb, {1, 1, 1}));
  m.position_m[1] = kNan;
  EXPECT_STREQ(implausiblePose(m), "not finite");
  m = toMessage(0, pose(1, PoseKind::kUwb, {1, 1, 1}));
  m.position_m[0] = 1e200;  // finite, but its square overflows
  EXPECT_STREQ(implausiblePose(m), "not finite");
  m = toMessage(0, pose(1, PoseKind::kUwb, {1, 1, 1}));
  m.yaw_rad = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(implausiblePose(m), "not finite");
  m = toMessage(0, pose(1, PoseKind::kUwb, {1, 1, 1}));
  m.covariance[15] = kNan;
  EXPECT_STREQ(implausiblePose(m), "covariance not finite");
}

TEST(NodeMessages, MarkImplausibleInvalidZeroesAndKeepsIdentity) {
  glint::relative_poses_t poses{};
  poses.poses.push_back(toMessage(4, pose(1, PoseKind::kUwb, {1, 2, 3})));           // fine
  poses.poses.push_back(toMessage(4, pose(2, PoseKind::kFused, {2000, 0, 0})));      // too far
  auto nan_cov = toMessage(4, pose(3, PoseKind::kReflection, {1, 1, 1}));
  nan_cov.covariance[0] = kNan;
  nan_cov.stale = 1;
  nan_cov.age_s = kNan;
  poses.poses.push_back(nan_cov);
  auto invalid_far = toMessage(4, pose(6, PoseKind::kUwb, {5000, 0, 0}));
  invalid_far.valid = 0;  // already invalid: left as it is
  poses.poses.push_back(invalid_far);
  poses.num_poses = 4;
  std::vector<std::string> reasons;
  markImplausibleInvalid(&poses, &reasons);
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_EQ(reasons[0], "estimate of aircraft 2 farther than 1 km: published invalid");
  EXPECT_EQ(reasons[1], "estimate of aircraft 3 covariance not finite: published invalid");
  EXPECT_EQ(poses.poses[0].valid, 1);
  EXPECT_EQ(poses.poses[0].position_m[2], 3.0);
  const auto& far = poses.poses[1];
  EXPECT_EQ(far.valid, 0);
  EXPECT_EQ(far.utime, 5000);
  EXPECT_EQ(far.sender_id, 4);
  EXPECT_EQ(far.target_id, 2);
  EXPECT_EQ(far.source, glint::relative_pose_t::SOURCE_FUSED);
  EXPECT_EQ(far.age_s, 0.2);
  for (double v : far.position_m) EXPECT_EQ(v, 0.0);
  for (double v : far.covariance) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(far.yaw_rad, 0.0);
  EXPECT_EQ(far.cost, 0.0);
  EXPECT_EQ(far.num_measurements, 0);
  EXPECT_EQ(far.sources, 0);
  const auto& cov = poses.poses[2];
  EXPECT_EQ(cov.valid, 0);
  EXPECT_EQ(cov.stale, 1);      // kept
  EXPECT_EQ(cov.age_s, 0.0);    // a non-finite age becomes 0
  EXPECT_EQ(cov.covariance[0], 0.0);
  EXPECT_EQ(poses.poses[3].position_m[0], 5000.0);
  EXPECT_EQ(poses.num_poses, 4);
  EXPECT_STREQ(implausiblePose(poses.poses[1]), "");  // what is published passes
}
