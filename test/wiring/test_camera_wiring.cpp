// The estimator node's camera path without a bus: a stationary transmitter's blobs (rendered by
// the simulated camera, detected by the agent's front end) -> a REL_POSE reflection pose near the
// truth in the observer's odometry frame L_0 (odometry yaw != world yaw); and the Wilcoxon
// signed-rank test of the evaluation against known values. The camera source itself is tested in
// test/sim (simulated) and test/agents (onboard).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>

#include "../sim/camera_test_scene.hpp"
#include "estimator/estimator_node.hpp"
#include "swarm/eval.hpp"

using glint::testing::Body;
using glint::testing::cameraSetup;
using glint::testing::model;
using glint::testing::odomAt;
using glint::testing::SimulatedFrontEnd;
using glint::testing::truthAt;

namespace {

// Drives front end + estimator node together: a stationary transmitter, own agent states at
// 10 Hz; returns the last REL_POSE_0 message.
glint::relative_poses_t runPipeline(const std::vector<Body>& bodies, const std::string& surface,
                                    const std::string& markers, double exposure_ms,
                                    glint::estimator::ReflectionParams params, double duration_s,
                                    int* blob_frames = nullptr) {
  SimulatedFrontEnd fe(cameraSetup(surface, markers, exposure_ms));
  glint::estimator::EstimatorNode node(0, glint::estimator::SwarmEstimatorParams{});
  glint::estimator::CameraEstimationParams cam;
  cam.reflection = params;
  node.enableCamera(model(), cam);
  glint::relative_poses_t last{};
  int frames_total = 0;
  for (int64_t u = 0; u <= static_cast<int64_t>(duration_s * 1e6); u += 20000) {
    fe.addOdometry(odomAt(u + 1, bodies[0], 0));
    if (u % 100000 == 0) {
      for (int id = 0; id < static_cast<int>(bodies.size()); ++id) {
        glint::agent_state_t s{};
        s.utime = u + 1;
        s.sender_id = id;
        s.height_m = bodies[id].p_m.z();
        s.yaw_rad = bodies[id].yaw_rad - bodies[id].frame_yaw_rad;
        std::vector<glint::relative_poses_t> out;
        node.onAgentState(s, &out);
        if (!out.empty()) last = out.back();
      }
    }
    std::vector<glint::agents::CameraFrame> frames;
    fe.addTruth(truthAt(u, bodies), &frames);
    for (const auto& f : frames) {
      const auto why = node.onBlobs(f.blobs);
      EXPECT_TRUE(why.empty()) << why.front();
      ++frames_total;
    }
  }
  if (blob_frames) *blob_frames = frames_total;
  return last;
}

const glint::relative_pose_t* findPose(const glint::relative_poses_t& m, int target, int8_t source) {
  for (const auto& p : m.poses)
    if (p.target_id == target && p.source == source) return &p;
  return nullptr;
}

}  // namespace

TEST(CameraPipeline, StationaryTransmitterReflectionPoseNearTruthInOdometryFrame) {
  // The observer's world heading 0.5 rad, its odometry frame 0.2 rad: odometry yaw 0.3 rad.
  // Truth of the transmitter in L_0: Rz(-0.2) (p_1 - p_0).
  const std::vector<Body> bodies = {{{1.0, -2.0, 1.25}, 0.5, 0.2},
                                    {{1.0 + 6.0 * std::cos(0.5) - 0.4 * std::sin(0.5),
                                      -2.0 + 6.0 * std::sin(0.5) + 0.4 * std::cos(0.5), 1.6},
                                     0.5 + M_PI, 1.0}};
  const auto poses = runPipeline(bodies, "floor-pvc", "compact", 20.0, glint::estimator::ReflectionParams::indoor(), 4.0);
  const auto* refl = findPose(poses, 1, glint::relative_pose_t::SOURCE_REFLECTION);
  ASSERT_NE(refl, nullptr);
  ASSERT_TRUE(refl->valid);
  const Eigen::Vector3d truth_L =
      Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitZ()) * (bodies[1].p_m - bodies[0].p_m);
  const Eigen::Vector3d est(refl->position_m[0], refl->position_m[1], refl->position_m[2]);
  std::printf("reflection estimate in L_0 (%.3f, %.3f, %.3f) m, truth (%.3f, %.3f, %.3f) m, error %.3f m\n", est.x(),
              est.y(), est.z(), truth_L.x(), truth_L.y(), truth_L.z(), (est - truth_L).norm());
  EXPECT_LT((est - truth_L).norm(), 0.3);
  EXPECT_EQ(findPose(poses, 1, glint::relative_pose_t::SOURCE_MARKER_BASELINE), nullptr);  // compact: no spacing
}

TEST(CameraPipeline, ArmMarkersGiveBaselineAndReflectionOverWater) {
  // reflection-water's settings: calm water, arm LEDs 0.35 m apart, 3 ms exposure (Table I
  // outdoor), observer 1.5 m up. At 15 m both estimates exist; at 32 m the arm LEDs merge into
  // one blob (no baseline) while the reflection still gives a position.
  for (double range_m : {15.0, 32.0}) {
    const std::vector<Body> bodies = {{{0, 0, 1.5}, 0.0, 0.0}, {{range_m, 0.5, 2.0}, M_PI, 0.0}};
    int frames = 0;
    const auto poses =
        runPipeline(bodies, "water-calm", "arms", 3.0, glint::estimator::ReflectionParams::outdoor(), 4.0, &frames);
    const Eigen::Vector3d truth_L = bodies[1].p_m - bodies[0].p_m;
    for (int8_t src : {glint::relative_pose_t::SOURCE_REFLECTION, glint::relative_pose_t::SOURCE_MARKER_BASELINE}) {
      const auto* p = findPose(poses, 1, src);
      if (!p) {
        std::printf("range %.0f m, source %d: no estimate (%d frames)\n", range_m, src, frames);
        continue;
      }
      const Eigen::Vector3d est(p->position_m[0], p->position_m[1], p->position_m[2]);
      std::printf("range %.0f m, source %d: (%.2f, %.2f, %.2f) m, error %.2f m\n", range_m, src, est.x(), est.y(),
                  est.z(), (est - truth_L).norm());
    }
    const auto* refl = findPose(poses, 1, glint::relative_pose_t::SOURCE_REFLECTION);
    ASSERT_NE(refl, nullptr) << range_m;
    const Eigen::Vector3d est(refl->position_m[0], refl->position_m[1], refl->position_m[2]);
    EXPECT_LT((est - truth_L).norm(), 0.25 * range_m) << range_m;
    if (range_m < 20) {
      EXPECT_NE(findPose(poses, 1, glint::relative_pose_t::SOURCE_MARKER_BASELINE), nullptr);
    }
  }
}

TEST(Eval, WilcoxonSignedRankMatchesKnownValues) {
  // Differences 1..10, all positive: W+ = 55, W- = 0; exact two-sided p = 2/1024 ~ 0.00195, the
  // normal approximation with continuity correction: z = (55 - 27.5 - 0.5) / sqrt(96.25) = 2.752.
  std::vector<double> d;
  for (int k = 1; k <= 10; ++k) d.push_back(k);
  const auto t = glint::eval::wilcoxonSignedRank(d);
  EXPECT_EQ(t.n, 10);
  EXPECT_DOUBLE_EQ(t.w_plus, 55.0);
  EXPECT_NEAR(t.z, 2.7521, 1e-3);
  EXPECT_NEAR(t.p_two_sided, 0.00592, 2e-4);
  EXPECT_GT(t.p_less, 0.99);
  // Negated: the first source is smaller, one-sided p small.
  for (auto& x : d) x = -x;
  const auto u = glint::eval::wilcoxonSignedRank(d);
  EXPECT_LT(u.p_less, 0.01);
  // Symmetric differences with zeros: no evidence either way.
  const auto v = glint::eval::wilcoxonSignedRank({-2, -1, 0, 1, 2});
  EXPECT_EQ(v.zeros, 1);
  EXPECT_EQ(v.n, 4);
  EXPECT_NEAR(v.p_two_sided, 1.0, 1e-9);
}
