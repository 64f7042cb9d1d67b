// Joint refinement (JointRefiner inside SwarmEstimator): every agent's ranges and heights solved
// together, against the pairwise estimates on simulated flights (hold and random) and on a
// noise-free kinematic swarm; its fallbacks to pairwise and why.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "estimator/swarm_estimator.hpp"
#include "geometry/rotation.hpp"
#include "sensor_simulator.hpp"
#include "uwb_flight.hpp"

using namespace glint::estimator::testing;

namespace {

struct Comparison {
  std::vector<double> pos_m, head_deg;
  std::vector<double> seed_median_pos_m, seed_median_head_deg;
  int joint_poses = 0, pairwise_poses = 0;
};

Comparison flyMany(bool joint, bool hold, const std::vector<uint64_t>& seeds, double duration_s,
                   double eval_last_s, double tau_s) {
  Comparison c;
  for (uint64_t seed : seeds) {
    const auto r = fly("aml", seed, duration_s, false, tau_s, nullptr, FlyOptions{joint, hold, eval_last_s});
    c.pos_m.insert(c.pos_m.end(), r.position_errors_m.begin(), r.position_errors_m.end());
    c.head_deg.insert(c.head_deg.end(), r.heading_errors_deg.begin(), r.heading_errors_deg.end());
    c.seed_median_pos_m.push_back(median(r.position_errors_m));
    c.seed_median_head_deg.push_back(median(r.heading_errors_deg));
    c.joint_poses += r.joint_poses;
    c.pairwise_poses += r.pairwise_poses;
  }
  std::printf("%-5s %-6s: position median %.3f p95 %.3f m, heading median %.1f p95 %.1f deg (joint %d, pairwise %d)\n",
              joint ? "joint" : "pair", hold ? "hold" : "random", median(c.pos_m), percentile(c.pos_m, 0.95),
              median(c.head_deg), percentile(c.head_deg, 0.95), c.joint_poses, c.pairwise_poses);
  return c;
}

}  // namespace

// Formation hold: zero commands for 60 s, only the gusts move the aircraft, so the pairwise
// heading is barely observable. The joint refinement uses every agent's ranges and motion
// (measured: position median 0.46 → 0.16 m, heading median 28° → 6°, four seeds).
TEST(JointRefinement, HoldIsMuchBetterThanPairwise) {
  const std::vector<uint64_t> seeds = {3, 5, 8, 13};
  const auto pair = flyMany(false, true, seeds, 60.0, 20.0, 15.0);
  const auto joint = flyMany(true, true, seeds, 60.0, 20.0, 15.0);
  ASSERT_EQ(joint.pos_m.size(), pair.pos_m.size());
  ASSERT_GT(joint.pos_m.size(), 500u);
  EXPECT_GE(joint.joint_poses, 0.95 * (joint.joint_poses + joint.pairwise_poses));
  EXPECT_LT(median(joint.pos_m), 0.5 * median(pair.pos_m));
  EXPECT_LT(median(joint.head_deg), 0.4 * median(pair.head_deg));
  EXPECT_LT(percentile(joint.pos_m, 0.95), 0.5 * percentile(pair.pos_m, 0.95));
  EXPECT_LT(percentile(joint.head_deg, 0.95), 0.4 * percentile(pair.head_deg, 0.95));
  EXPECT_LT(median(joint.pos_m), 0.25);
  EXPECT_LT(median(joint.head_deg), 10.0);
  for (size_t k = 0; k < seeds.size(); ++k) {  // every seed, not only the pool
    EXPECT_LT(joint.seed_median_pos_m[k], pair.seed_median_pos_m[k]) << "seed " << seeds[k];
    EXPECT_LT(joint.seed_median_head_deg[k], pair.seed_median_head_deg[k]) << "seed " << seeds[k];
  }
}

// Random flight (the pairwise estimator's good case): the joint refinement must not do worse
// (measured: position median 0.35 → 0.13 m, heading median 4.6° → 1.7°).
TEST(JointRefinement, RandomFlightIsNotWorse) {
  const std::vector<uint64_t> seeds = {7, 21};
  const auto pair = flyMany(false, false, seeds, 40.0, 10.0, 6.0);
  const auto joint = flyMany(true, false, seeds, 40.0, 10.0, 6.0);
  ASSERT_EQ(joint.pos_m.size(), pair.pos_m.size());
  EXPECT_LE(median(joint.pos_m), median(pair.pos_m));
  EXPECT_LE(percentile(joint.pos_m, 0.95), percentile(pair.pos_m, 0.95));
  EXPECT_LE(median(joint.head_deg), median(pair.head_deg));
  for (size_t k = 0; k < seeds.size(); ++k)
    EXPECT_LE(joint.seed_median_pos_m[k], 1.05 * pair.seed_median_pos_m[k]) << "seed " << seeds[k];
}

// Noise-free data: the joint solve reaches the truth (checks the model, the Jacobians through
// convergence and the deduplication: each j–k range arrives twice but counts once).
TEST(JointRefinement, NoiseFreeSwarmIsRecovered) {
  KinematicSwarm swarm;
  glint::estimator::SwarmEstimatorParams params;
  params.joint.bias_sigma_mps = 0.0;  // no odometry bias here: keep the model exact
  params.joint.window_s = 20.0;       // all 15 s of the flight in the window
  glint::estimator::SwarmEstimator est(0, params);
  std::vector<glint::estimator::NeighbourPose> poses;
  for (int k = 0; k < 150; ++k) {  // 15 s at 10 Hz
    for (const auto& s : swarm.step()) EXPECT_TRUE(est.addAgentState(s).empty());
    poses = est.estimates(swarm.utime);
  }
  ASSERT_EQ(poses.size(), 3u);
  for (const auto& nb : poses) {
    EXPECT_TRUE(nb.joint) << toString(nb.origin);
    EXPECT_EQ(nb.origin, glint::estimator::PoseOrigin::kJoint) << toString(nb.origin);
    EXPECT_LT((nb.pose.p_m - swarm.relPos(nb.id)).norm(), 0.01) << "neighbour " << nb.id;
    EXPECT_LT(std::abs(std::remainder(nb.pose.yaw_rad - swarm.relYaw(nb.id), 2 * M_PI)), 0.01);
    EXPECT_GE(nb.pose.yaw_rad, 0.0);
    EXPECT_LT(nb.pose.yaw_rad, 2 * M_PI);
    // Six pairs share one range every 10 ms: each neighbour is in three of them, so over the
    // 15 s (within the 20 s window) it has 3/6 of 1500 ranges, each counted once.
    EXPECT_NEAR(nb.pose.num_ranges, 750, 3);
    EXPECT_TRUE(nb.pose.cov.allFinite());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(nb.pose.cov);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    EXPECT_LT(nb.pose.cov.diagonal().maxCoeff(), 0.01);  // well determined with exact data
  }
}

TEST(JointRefinement, FallsBackToPairwiseAndSaysWhy) {
  for (const std::string mode : {"off", "few ranges"}) {
    KinematicSwarm swarm;
    glint::estimator::SwarmEstimatorParams params;
    if (mode == "off") params.joint.enabled = false;
    else params.joint.min_ranges = 100000;
    glint::estimator::SwarmEstimator est(0, params);
    std::vector<glint::estimator::NeighbourPose> poses;
    for (int k = 0; k < 100; ++k) {
      for (const auto& s : swarm.step()) est.addAgentState(s);
      poses = est.estimates(swarm.utime);
    }
    ASSERT_EQ(poses.size(), 3u);
    for (const auto& nb : poses) {
      EXPECT_FALSE(nb.joint);
      EXPECT_STREQ(toString(nb.origin), mode == "off" ? "joint off" : "too few ranges");
      EXPECT_TRUE(nb.pose.valid);  // the pairwise estimate
    }
  }
}

// A broadcast from a neighbour with a bad j–k range is refused with a reason, like the observer's own.
TEST(JointRefinement, BadNeighbourRangeIsRejected) {
  glint::estimator::SwarmEstimator est(0, {});
  glint::estimator::AgentStateSample s;
  s.utime = 100000;
  s.id = 2;
  s.ranges.push_back({90000, 2, 3, std::nan("")});
  s.ranges.push_back({95000, 1, 3, 2.0});  // not the sender's: ignored quietly
  const auto reasons = est.addAgentState(s);
  ASSERT_EQ(reasons.size(), 1u);
  EXPECT_NE(reasons[0].find("not positive"), std::string::npos);
}

// More seeds for a report (slow: run with --gtest_also_run_disabled_tests).
TEST(JointRefinement, DISABLED_HoldAndRandomMoreSeeds) {
  const std::vector<uint64_t> seeds = {101, 202, 303, 404, 505, 606};
  const auto pair_hold = flyMany(false, true, seeds, 60.0, 20.0, 15.0);
  const auto joint_hold = flyMany(true, true, seeds, 60.0, 20.0, 15.0);
  EXPECT_LT(median(joint_hold.pos_m), median(pair_hold.pos_m));
  const auto pair_random = flyMany(false, false, seeds, 40.0, 10.0, 6.0);
  const auto joint_random = flyMany(true, false, seeds, 40.0, 10.0, 6.0);
  EXPECT_LE(median(joint_random.pos_m), median(pair_random.pos_m));
}

// The first seconds of a random flight: the first joint solves often start in a wrong basin, and
// the restarts at every check while settling find the right one early (with restarts every 5 s
// from the start these seeds stay in it until the 5 s restart). Errors from 3 to 8 s; measured: mean
// 0.685 / 0.254 / 0.493 m without the settle period, 0.269 / 0.103 / 0.156 m with it (on the code
// before the anchored start: 0.741 / 0.251 / 0.553 and 0.289 / 0.101 / 0.216 m). Since the cold
// start anchors the neighbours the observer has ranged little yet on the others
// (JointScheduler::startUnknown), seed 5 starts in the right basin and has nothing left to
// settle: 0.723 / 0.107 / 0.553 m without, 0.280 / 0.107 / 0.216 m with; per seed the settle
// period must not be worse, and over the three it must halve the error.
TEST(JointRefinement, RestartsWhileSettlingConvergeEarly) {
  double sum_settled_m = 0.0, sum_late_m = 0.0;
  for (uint64_t seed : {2, 5, 6}) {
    double mean_m[2];
    for (int settle = 0; settle < 2; ++settle) {
      FlyOptions o{true, false, 5.0};
      o.restart_settle_s = settle ? 10.0 : 0.0;
      const auto r = fly("aml", seed, 8.0, false, 6.0, nullptr, o);
      ASSERT_GT(r.position_errors_m.size(), 30u);
      mean_m[settle] = std::accumulate(r.position_errors_m.begin(), r.position_errors_m.end(), 0.0) /
                       static_cast<double>(r.position_errors_m.size());
    }
    std::printf("seed %d: mean error 3-8 s %.3f m restarting every 5 s, %.3f m settling\n", static_cast<int>(seed),
                mean_m[0], mean_m[1]);
    EXPECT_LT(mean_m[1], 0.35) << "seed " << seed;
    EXPECT_LT(mean_m[1], 1.05 * mean_m[0] + 0.01) << "seed " << seed;
    sum_late_m += mean_m[0];
    sum_settled_m += mean_m[1];
  }
  EXPECT_LT(sum_settled_m, 0.5 * sum_late_m);
}

// anchoredStart: a neighbour placed from its ranges with two known agents (the observer at the
// origin and a neighbour whose state the solve knows), its heading found from its own motion.
TEST(JointRefinement, AnchoredStartPlacesANeighbourFromKnownAgents) {
  using glint::estimator::JointAgentState;
  using glint::estimator::JointRange;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.05);
  // Truth at t_N: agent 1 (known) at (3, 0, 0) heading 0.5; agent 2 at (1.5, 2.5, 0.2) heading 2.0.
  std::vector<JointAgentState> states(2);
  states[0].p_m = Eigen::Vector3d(3.0, 0.0, 0.0);
  states[0].yaw_rad = 0.5;
  const Eigen::Vector3d p2(1.5, 2.5, 0.2);
  const double yaw2 = 2.0;
  // Displacements to t_N (each agent's own frame): all move along circles of 1 m.
  const auto disp = [](int agent, double dt) {
    const double w = 0.3 + 0.1 * agent, t = 10.0 - dt;
    return Eigen::Vector3d(std::cos(w * 10.0) - std::cos(w * t), std::sin(w * 10.0) - std::sin(w * t), 0.0);
  };
  const auto pos_at = [&](int agent, double dt) -> Eigen::Vector3d {
    if (agent == 0) return -disp(0, dt);
    if (agent == 1) return states[0].p_m - glint::geometry::yawRotation(states[0].yaw_rad) * disp(1, dt);
    return p2 - glint::geometry::yawRotation(yaw2) * disp(2, dt);
  };
  std::vector<JointRange> ranges;
  for (int k = 0; k < 40; ++k) {
    const double dt = 0.25 * k;
    for (int other : {0, 1}) {
      JointRange r;
      r.a = other;
      r.b = 2;
      r.dt_s = dt;
      r.disp_a_m = disp(other, dt);
      r.disp_b_m = disp(2, dt);
      r.range_m = (pos_at(2, dt) - pos_at(other, dt)).norm() + noise(rng);
      ranges.push_back(r);
    }
  }
  std::vector<JointAgentState> all = states;
  all.emplace_back();
  glint::estimator::AnchoredStartParams params;
  JointAgentState start;
  ASSERT_TRUE(glint::estimator::anchoredStart(ranges, all, {true, true, false}, 2, p2.z(), params, &start));
  EXPECT_LT((start.p_m - p2).norm(), 0.15);
  EXPECT_LT(std::abs(std::remainder(start.yaw_rad - yaw2, 2 * M_PI)), 0.1);
  // One known agent is the pairwise problem: refused.
  EXPECT_FALSE(glint::estimator::anchoredStart(ranges, all, {true, false, false}, 2, p2.z(), params, &start));
}
