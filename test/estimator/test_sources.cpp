// The localizer's sources on constructed inputs: each one's status (valid, stale after its
// timeout, gated by its own gate or by the fusion, with the reason), the range source's median
// window, and the bits of the sources a fused pose used, in the Localizer and in the message.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <optional>

#include "estimator/estimator_node.hpp"
#include "sanity/carried_range.hpp"
#include "estimator/localizer.hpp"
#include "sensor_simulator.hpp"
#include "vision/camera_frames.hpp"

using namespace glint::estimator;
using glint::estimator::testing::KinematicSwarm;

namespace {

const glint::vision::OcamModel& model() {
  static const auto m =
      glint::vision::OcamModel::fromFile(std::string(GLINT_SOURCE_DIR) + "/config/cameras/calib_results_bf_uv_fe.txt");
  return m;
}

AgentStateSample ownState(int64_t utime, std::vector<RangeSample> ranges = {}) {
  AgentStateSample s;
  s.utime = utime;
  s.id = 0;
  s.height_m = 1.0;
  s.ranges = std::move(ranges);
  return s;
}

// The camera frame of a transmitter at p_G (camera's gravity frame) above a mirror z = -z_o:
// one direct blob at its pixel, one reflection blob at its mirror image's.
BlobFrame frameOf(int64_t utime, int id, const Eigen::Vector3d& p_G, double z_o_m) {
  BlobFrame f;
  f.utime = utime;
  f.height_m = z_o_m;
  const Eigen::Vector2d d = glint::vision::gravityToPixel(model(), p_G, 0.0, 0.0);
  const Eigen::Vector2d r =
      glint::vision::gravityToPixel(model(), Eigen::Vector3d(p_G.x(), p_G.y(), -2.0 * z_o_m - p_G.z()), 0.0, 0.0);
  f.blobs.push_back({id, BlobKind::kDirect, d.x(), d.y(), 4, 0.0, 0.0});
  f.blobs.push_back({id, BlobKind::kReflection, r.x(), r.y(), 4, 1.0, 1.0});
  return f;
}

TransmitterView viewOf(int id, const Eigen::Vector3d& p_G, double z_o_m) {
  return groupByTransmitter(frameOf(0, id, p_G, z_o_m), 0, model(), 0.0).at(id);
}

}  // namespace

TEST(SourceStatus, ReasonsHaveNames) {
  EXPECT_STREQ(sourceReasonName(SourceReason::kOk), "ok");
  EXPECT_STREQ(sourceReasonName(SourceReason::kNoData), "no-data");
  EXPECT_STREQ(sourceReasonName(SourceReason::kNoEstimate), "no-estimate");
  EXPECT_STREQ(sourceReasonName(SourceReason::kStale), "stale");
  EXPECT_STREQ(sourceReasonName(SourceReason::kRejected), "rejected");
  EXPECT_STREQ(sourceReasonName(SourceReason::kBearingOnly), "bearing-only");
  EXPECT_STREQ(sourceReasonName(SourceReason::kFusionGated), "fusion-gated");
  // The bits match the fusion's and the message's.
  EXPECT_EQ(kSourceBitUwb, static_cast<unsigned>(kFusedUwb));
  EXPECT_EQ(kSourceBitReflection, static_cast<unsigned>(kFusedReflection));
  EXPECT_EQ(kSourceBitRange, static_cast<unsigned>(kFusedRange));
  EXPECT_EQ(kSourceBitUwb, static_cast<unsigned>(glint::relative_pose_t::SOURCE_BIT_UWB));
  EXPECT_EQ(kSourceBitReflection, static_cast<unsigned>(glint::relative_pose_t::SOURCE_BIT_REFLECTION));
  EXPECT_EQ(kSourceBitRange, static_cast<unsigned>(glint::relative_pose_t::SOURCE_BIT_RANGE));
  EXPECT_EQ(kSourceBitMarkerBaseline, static_cast<unsigned>(glint::relative_pose_t::SOURCE_BIT_MARKER_BASELINE));
}

TEST(UwbSource, StatusAndInputFollowValidityAndStaleness) {
  UwbSource uwb(0, {});
  NeighbourPose n;
  n.id = 3;
  n.age_s = 0.25;
  auto s = UwbSource::status(n);  // no estimate yet
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kNoEstimate);
  EXPECT_DOUBLE_EQ(s.age_s, 0.25);
  EXPECT_FALSE(uwb.input(n).has_value());
  n.pose.valid = true;
  n.pose.p_m = Eigen::Vector3d(1.0, -2.0, 0.5);
  n.pose.yaw_rad = 0.7;
  n.pose.num_ranges = 42;
  s = UwbSource::status(n);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kOk);
  const auto u = uwb.input(n);
  ASSERT_TRUE(u.has_value());
  EXPECT_EQ(u->p_m, n.pose.p_m);
  EXPECT_DOUBLE_EQ(u->yaw_rad, 0.7);
  EXPECT_EQ(u->num_measurements, 42);
  n.stale = true;  // the timeout: no range or broadcast within stale_after_s
  s = UwbSource::status(n);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kStale);
  EXPECT_FALSE(uwb.input(n).has_value());
}

TEST(UwbSource, SilentNeighbourTimesOutInTheLocalizer) {
  KinematicSwarm swarm;
  Localizer loc(0, LocalizerParams{});
  LocalizerOutput out;
  for (int k = 0; k < 50; ++k) {
    for (const auto& s : swarm.step()) loc.addAgentState(s);
    out = loc.update(swarm.utime);
  }
  ASSERT_EQ(out.neighbours.size(), 3u);
  for (const auto& [id, n] : out.neighbours) {
    EXPECT_TRUE(n.uwb_status.valid) << id;
    EXPECT_EQ(n.uwb_status.reason, SourceReason::kOk);
    EXPECT_LE(n.uwb_status.age_s, 0.1);
  }
  // Only the observer keeps broadcasting (no ranges): 2 s later every neighbour is stale.
  for (int k = 0; k < 25; ++k) {
    swarm.step();
    loc.addAgentState(ownState(swarm.utime));
    out = loc.update(swarm.utime);
  }
  for (const auto& [id, n] : out.neighbours) {
    EXPECT_FALSE(n.uwb_status.valid) << id;
    EXPECT_EQ(n.uwb_status.reason, SourceReason::kStale);
    EXPECT_GT(n.uwb_status.age_s, 2.0);
    EXPECT_TRUE(n.uwb->stale);
    EXPECT_FALSE(n.fused.valid);
    EXPECT_TRUE(n.fused.stale);  // no source left
    EXPECT_EQ(n.fused.sources, 0u);
  }
}

TEST(RangeSource, MedianOverTheWindowParameter) {
  // Ranges with neighbour 1 every 50 ms: 2.0, 2.1, ..., and one NLOS outlier; one with neighbour 2.
  auto feed = [](RangeSource& src) {
    src.addOwnState(ownState(100000, {{0, 0, 1, 2.0}, {50000, 0, 1, 2.1}, {60000, 2, 0, 5.0}}));
    src.addOwnState(ownState(200000, {{100000, 0, 1, 2.2}, {150000, 1, 0, 9.0}}));  // 9 m: an outlier
    src.addOwnState(ownState(300000, {{200000, 0, 1, 2.4}, {250000, 0, 1, 2.3}, {260000, 0, 1, -1.0}}));
    src.addOwnState(ownState(400000, {{300000, 0, 1, 2.5}, {310000, 3, 4, 7.0}}));  // 3-4: not the observer's
  };
  RangeSource wide(0);  // default: 0.3 s
  EXPECT_DOUBLE_EQ(wide.params().window_s, 0.3);
  feed(wide);
  EXPECT_EQ(wide.rejected(), 1);  // -1 m
  auto m = wide.update(400000);
  // Window (100 ms, 400 ms]: 2.2, 9.0, 2.4, 2.3, 2.5 -> median 2.4; neighbour 2's (60 ms) is out.
  ASSERT_EQ(m.count(1), 1u);
  EXPECT_DOUBLE_EQ(m.at(1).range_m, 2.4);
  EXPECT_EQ(m.at(1).utime, 300000);
  EXPECT_EQ(m.count(2), 0u);
  auto s = wide.status(1);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kOk);
  EXPECT_NEAR(s.age_s, 0.1, 1e-12);
  EXPECT_EQ(wide.status(2).reason, SourceReason::kStale);   // had ranges, all older than the window
  EXPECT_EQ(wide.status(7).reason, SourceReason::kNoData);  // never ranged with

  RangeSource narrow(0, RangeSourceParams{0.12});
  feed(narrow);
  m = narrow.update(400000);
  // Window (280 ms, 400 ms]: 2.5 alone.
  EXPECT_DOUBLE_EQ(m.at(1).range_m, 2.5);
  RangeSource long_window(0, RangeSourceParams{1.0});
  feed(long_window);
  m = long_window.update(400000);
  // Everything: 2.0, 2.1, 2.2, 9.0, 2.4, 2.3, 2.5 -> 2.3; and neighbour 2's 5.0.
  EXPECT_DOUBLE_EQ(m.at(1).range_m, 2.3);
  EXPECT_DOUBLE_EQ(m.at(2).range_m, 5.0);
  // Later, with nothing new: the window empties, the status times out.
  m = long_window.update(1400001);
  EXPECT_TRUE(m.empty());
  EXPECT_FALSE(long_window.status(1).valid);
  EXPECT_EQ(long_window.status(1).reason, SourceReason::kStale);
}

TEST(ReflectionSource, EstimateRotatedIntoOdometryFrameThenTimesOut) {
  ReflectionSourceParams p;
  p.max_age_s = 0.5;
  ReflectionSource src(p);
  ReflectionTracker twin(p.reflection, p.filter, p.seed);  // the same filter, in G
  EXPECT_EQ(src.status(1, 0).reason, SourceReason::kNoData);
  const Eigen::Vector3d p_G(4.0, 1.0, 0.3);
  const double z_o = 1.2;
  const Eigen::Matrix3d R_LG = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  FrameResult last;
  for (int k = 0; k < 30; ++k) {
    const int64_t u = 1000000 + k * 33333;
    const TransmitterView v = viewOf(1, p_G, z_o);
    EXPECT_EQ(src.update(1, u, v, R_LG), "");
    last = twin.update(1, u * 1e-6, v.measurement);
  }
  const int64_t t_last = 1000000 + 29 * 33333;
  ASSERT_TRUE(last.estimate.valid);
  const auto in = src.input(1, t_last + 100000);
  ASSERT_TRUE(in.has_value());
  EXPECT_EQ(in->p_m, (R_LG * last.estimate.position_m).eval());  // exactly the filter's, rotated
  EXPECT_LT((in->p_m - R_LG * p_G).norm(), 0.5);
  EXPECT_EQ(in->num_measurements, 30);
  auto s = src.status(1, t_last + 100000);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kOk);
  EXPECT_NEAR(s.age_s, 0.1, 1e-6);
  // A bad frame: the tracker's gate refuses it, the last estimate stands.
  TransmitterView bad = viewOf(1, p_G, z_o);
  bad.measurement.direct = Eigen::Vector3d(NAN, 0, 0);
  EXPECT_NE(src.update(1, t_last + 33333, bad, R_LG), "");
  s = src.status(1, t_last + 100000);
  EXPECT_TRUE(s.valid);
  EXPECT_TRUE(s.gated);
  EXPECT_EQ(s.reason, SourceReason::kRejected);
  // Older than max_age_s: neither input nor valid.
  EXPECT_FALSE(src.input(1, t_last + 600000).has_value());
  s = src.status(1, t_last + 600000);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kStale);
  EXPECT_NEAR(s.age_s, 0.6, 1e-6);
}

TEST(MarkerBaselineSource, PeriodMeanGateAndTimeout) {
  MarkerBaselineSource src(MarkerBaselineSourceParams{});
  const Eigen::Matrix3d R_LG = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto pair = [](double d) {  // two markers 0.35 m apart, broadside at distance d
    const Eigen::Vector3d c(d, 0.0, 0.0);
    return std::vector<Eigen::Vector3d>{c + Eigen::Vector3d(0, 0.175, 0), c - Eigen::Vector3d(0, 0.175, 0)};
  };
  src.update(2, 1000000, pair(5.0), R_LG);
  src.update(2, 1033333, pair(6.0), R_LG);
  src.update(2, 1066667, pair(7.0), R_LG);
  auto s = src.status(2, 1100000);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kOk);
  const auto e = src.takePeriod(2, 1100000);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->frames, 3);
  EXPECT_EQ(e->utime, 1033333);  // the frames' mean time
  EXPECT_NEAR((e->p_m - R_LG * Eigen::Vector3d(6.0, 0, 0)).norm(), 0.0, 1e-9);
  const MarkerEstimate last = estimateFromMarkers(pair(7.0));
  // The last frame's covariance, not divided by the frames (their errors are the same geometry's).
  EXPECT_NEAR((e->cov_m2 - R_LG * last.covariance_m2 * R_LG.transpose()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(e->age_s, 0.033333, 1e-9);
  EXPECT_FALSE(src.takePeriod(2, 1100000).has_value());  // a new period: empty
  // One marker: a bearing only (the gate), no estimate.
  src.update(2, 1133333, {Eigen::Vector3d(5.0, 0, 0)}, R_LG);
  s = src.status(2, 1200000);
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(s.gated);
  EXPECT_EQ(s.reason, SourceReason::kBearingOnly);
  // Markers 2 sigmas of their angle apart or less (phi 0.0113 rad is 2 * sqrt(2) * 0.004 at
  // 30.9 m; at 35 m phi is 1.8 sigma): the spacing is not measured, a bearing only.
  src.update(2, 1140000, pair(35.0), R_LG);
  s = src.status(2, 1150000);
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(s.gated);
  EXPECT_EQ(s.reason, SourceReason::kBearingOnly);
  src.update(2, 1145000, pair(28.0), R_LG);
  EXPECT_TRUE(src.status(2, 1150000).valid);
  ASSERT_TRUE(src.takePeriod(2, 1150000).has_value());
  // The pair farthest apart 0.2 rad apart in elevation, 0.01 rad in azimuth (a reflection taken
  // for a direct marker, 2 h / d below it): not the arms' spacing, gated.
  src.update(2, 1146000, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(std::cos(0.2), 0.01, -std::sin(0.2))}, R_LG);
  s = src.status(2, 1150000);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kBearingOnly);
  EXPECT_FALSE(src.takePeriod(2, 1150000).has_value());
  // A period whose newest frame is older than max_age_s: dropped.
  src.update(2, 1166667, pair(5.0), R_LG);
  s = src.status(2, 1800000);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kStale);
  EXPECT_FALSE(src.takePeriod(2, 1800000).has_value());
}

namespace {

// The kinematic swarm with observer 0's camera looking along L_0 x (its yaw is 0 in L_0):
// transmitter 1 is in view. `refl_yaw_rad` turns the transmitter's image about the camera (a
// wrong bearing at the right distance).
struct CameraRun {
  LocalizerOutput last;
  std::map<int, FusedPose> fusion;
  std::vector<glint::relative_poses_t> messages;
  Eigen::Vector3d truth_1 = Eigen::Vector3d::Zero();
};

CameraRun runWithCamera(double refl_yaw_rad, int steps) {
  KinematicSwarm swarm;
  EstimatorNode node(0, SwarmEstimatorParams{});
  node.enableCamera(model(), CameraEstimationParams{});
  CameraRun run;
  for (int k = 0; k < steps; ++k) {
    for (const auto& s : swarm.step()) {
      glint::agent_state_t m{};
      m.utime = s.utime;
      m.sender_id = s.id;
      for (int a = 0; a < 3; ++a) m.vel_mps[a] = s.vel_mps[a];
      m.height_m = s.height_m;
      for (const auto& r : s.ranges) {
        glint::uwb_range_t g{};
        g.utime = r.utime;
        g.initiator_id = r.id_a;
        g.responder_id = r.id_b;
        g.range_m = r.range_m;
        m.ranges.push_back(*glint::sanity::carry(g, m.utime));
      }
      m.num_ranges = static_cast<int32_t>(m.ranges.size());
      node.onAgentState(m, &run.messages);
    }
    // Three frames in the next 100 ms (the transmitter barely moves in between).
    const Eigen::Vector3d p_G = Eigen::AngleAxisd(refl_yaw_rad, Eigen::Vector3d::UnitZ()) * swarm.relPos(1);
    for (int f = 1; f <= 3; ++f) {
      const BlobFrame bf = frameOf(swarm.utime + f * 30000, 1, p_G, swarm.pos_w[0].z());
      glint::blob_observation_t b{};
      b.utime = bf.utime;
      b.sender_id = 0;
      b.height_m = bf.height_m;
      for (const auto& x : bf.blobs) {
        glint::blob_t blob{};
        blob.row_px = x.row_px;
        blob.col_px = x.col_px;
        blob.area_px = x.area_px;
        blob.blob_class = x.kind == BlobKind::kDirect ? glint::blob_t::CLASS_DIRECT : glint::blob_t::CLASS_REFLECTION;
        blob.transmitter_id = x.transmitter_id;
        blob.extent_v_px = x.extent_v_px;
        blob.extent_h_px = x.extent_h_px;
        b.blobs.push_back(blob);
      }
      b.num_blobs = static_cast<int32_t>(b.blobs.size());
      const auto why = node.onBlobs(b);
      EXPECT_TRUE(why.empty()) << why.front();
    }
  }
  run.last = node.lastOutput();
  run.fusion = node.lastFusion();
  run.truth_1 = swarm.relPos(1);
  return run;
}

const glint::relative_pose_t* findPose(const glint::relative_poses_t& m, int target, int8_t source) {
  for (const auto& p : m.poses)
    if (p.target_id == target && p.source == source) return &p;
  return nullptr;
}

}  // namespace

TEST(Localizer, FusedPoseCarriesTheSourcesItUsed) {
  const CameraRun run = runWithCamera(0.0, 150);
  ASSERT_FALSE(run.messages.empty());
  const glint::relative_poses_t& msg = run.messages.back();
  // Neighbour 1: UWB, reflection and range fused, all agreeing.
  const NeighbourEstimates& n1 = run.last.neighbours.at(1);
  EXPECT_EQ(n1.uwb_status.reason, SourceReason::kOk);
  EXPECT_EQ(n1.reflection_status.reason, SourceReason::kOk);
  EXPECT_EQ(n1.range_status.reason, SourceReason::kOk);
  EXPECT_EQ(n1.marker_baseline_status.reason, SourceReason::kBearingOnly);  // one marker
  ASSERT_TRUE(n1.fused.valid);
  EXPECT_FALSE(n1.fusion.gated);
  EXPECT_EQ(n1.fused.sources, kSourceBitUwb | kSourceBitReflection | kSourceBitRange);
  EXPECT_EQ(run.fusion.at(1).sources, n1.fused.sources);
  EXPECT_EQ(n1.fused.num_measurements, n1.uwb->num_measurements + n1.reflection->num_measurements);
  EXPECT_LT((n1.fused.p_m - run.truth_1).norm(), 0.1);
  // In the message: the fused pose its three bits, each single-source pose its own.
  const auto* fused = findPose(msg, 1, glint::relative_pose_t::SOURCE_FUSED);
  const auto* uwb = findPose(msg, 1, glint::relative_pose_t::SOURCE_UWB);
  const auto* refl = findPose(msg, 1, glint::relative_pose_t::SOURCE_REFLECTION);
  ASSERT_TRUE(fused && uwb && refl);
  EXPECT_EQ(fused->sources, 7);
  EXPECT_EQ(uwb->sources, glint::relative_pose_t::SOURCE_BIT_UWB);
  EXPECT_EQ(refl->sources, glint::relative_pose_t::SOURCE_BIT_REFLECTION);
  EXPECT_DOUBLE_EQ(fused->position_m[0], n1.fused.p_m.x());
  EXPECT_DOUBLE_EQ(refl->covariance[15], M_PI * M_PI);
  // Neighbours 2 and 3 are out of view: the fused pose is the UWB pose, bit for bit.
  for (int id : {2, 3}) {
    const auto* f = findPose(msg, id, glint::relative_pose_t::SOURCE_FUSED);
    const auto* u = findPose(msg, id, glint::relative_pose_t::SOURCE_UWB);
    ASSERT_TRUE(f && u);
    EXPECT_EQ(f->sources, glint::relative_pose_t::SOURCE_BIT_UWB);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(f->position_m[a], u->position_m[a]);
    EXPECT_EQ(findPose(msg, id, glint::relative_pose_t::SOURCE_REFLECTION), nullptr);
    EXPECT_EQ(run.last.neighbours.at(id).reflection_status.reason, SourceReason::kNoData);
  }
  // Order: UWB poses, then the camera's, then the fused ones.
  ASSERT_EQ(msg.poses.size(), 7u);
  EXPECT_EQ(msg.poses[3].source, glint::relative_pose_t::SOURCE_REFLECTION);
  EXPECT_EQ(msg.poses[4].source, glint::relative_pose_t::SOURCE_FUSED);
}

TEST(Localizer, FusionGateDropsTheUwbPoseWhenTheBearingsDisagree) {
  // The reflection 1.4 rad off in azimuth at the right distance: the range sides with it. (The
  // ranges are noiseless but for the millimetre an agent state carries them to, so the UWB pose's
  // covariance is its floor's and a smaller offset sits at the gate.)
  const CameraRun run = runWithCamera(1.4, 150);
  const NeighbourEstimates& n1 = run.last.neighbours.at(1);
  ASSERT_TRUE(n1.fused.valid);
  EXPECT_TRUE(n1.fusion.gated);
  EXPECT_EQ(n1.fused.sources, kSourceBitReflection | kSourceBitRange);
  EXPECT_TRUE(n1.uwb_status.gated);
  EXPECT_EQ(n1.uwb_status.reason, SourceReason::kFusionGated);
  EXPECT_EQ(n1.reflection_status.reason, SourceReason::kOk);
  EXPECT_EQ(run.messages.back().poses[4].sources, kSourceBitReflection | kSourceBitRange);
  // The fused position is the reflection's side, at the range's distance.
  EXPECT_LT((n1.fused.p_m - n1.reflection->p_m).norm(), 0.3);
  EXPECT_NEAR(n1.fused.p_m.norm(), run.truth_1.norm(), 0.15);
}

// One pixel -> gravity step for the detector's pairing and the camera sources: the mount pitch
// is applied by both; a camera pitched down by m on a body pitched up by m looks level.
TEST(CameraFrame, PixelToGravityTakesTheMountPitch) {
  for (const auto& [row, col] : {std::pair{240.0, 376.0}, std::pair{100.0, 600.0}, std::pair{400.0, 50.0}}) {
    const Eigen::Vector3d level = glint::vision::pixelToGravity(model(), row, col, 0.0, 0.0);
    EXPECT_EQ(glint::vision::pixelToGravity(model(), row, col, 0.0, 0.0, 0.0), level);
    const Eigen::Vector3d pitched = glint::vision::pixelToGravity(model(), row, col, 0.03, -0.2, 0.2);
    EXPECT_EQ(pixelToG(model(), row, col, 0.03, -0.2, 0.2), pitched.normalized());
    const Eigen::Vector3d compensated = glint::vision::pixelToGravity(model(), row, col, 0.0, -0.2, 0.2);
    EXPECT_NEAR((compensated - level).norm(), 0.0, 1e-12);
    // Looking down by 0.2 rad: the bearing's elevation drops by 0.2 rad in the vertical plane.
    const Eigen::Vector3d down = glint::vision::pixelToGravity(model(), row, col, 0.0, 0.0, 0.2);
    EXPECT_NEAR(std::hypot(down.x(), down.z()), std::hypot(level.x(), level.z()), 1e-12);
    EXPECT_NEAR(std::atan2(down.z(), down.x()), std::atan2(level.z(), level.x()) - 0.2, 1e-9);
  }
}
