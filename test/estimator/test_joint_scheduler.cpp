// JointScheduler: a memory carried by both odometries; a cold solve from rough pairwise starts
// converging on exact ranges of a moving three-aircraft swarm; the next call within the solve
// period carried, not solved; a neighbour with too few ranges left to pairwise.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/joint_scheduler.hpp"
#include "geometry/rotation.hpp"

namespace ge = glint::estimator;

namespace {

// Three aircraft over 10 s (0 the observer, heading 0; 1 and 2 with their frames turned), each
// broadcasting its velocity in its own frame every 100 ms; every pair ranged at each broadcast.
struct Swarm {
  static constexpr int kAgents = 3;
  static constexpr int kPeriods = 100;
  const double yaw_rad[kAgents] = {0.0, -0.4, 0.8};
  const double z_m[kAgents] = {0.0, 0.5, 1.0};
  Eigen::Vector3d p_m[kAgents];  // world (= L_0) positions, at the latest broadcast
  ge::VelocityHistory history{false};
  ge::PairwiseBank bank{0, ge::EstimatorKind::kAml, {}, true};
  std::vector<ge::RangeSample> ranges;
  int64_t t_n = 0;

  Swarm() {
    p_m[0] = Eigen::Vector3d(0, 0, z_m[0]);
    p_m[1] = Eigen::Vector3d(4, 1, z_m[1]);
    p_m[2] = Eigen::Vector3d(-1, 3, z_m[2]);
    for (int k = 0; k <= kPeriods; ++k) {
      const int64_t t = 1000000 + k * 100000;
      for (int i = 0; i < kAgents; ++i) {
        const double phase = 0.7 * k * 0.1 + 2.0 * i;
        const Eigen::Vector3d v_world(0.6 * std::cos(phase), 0.6 * std::sin(1.3 * phase), 0.0);
        p_m[i] += v_world * 0.1;  // over the period (t − 0.1 s, t]
        ge::AgentStateSample s;
        s.id = i;
        s.utime = t;
        s.vel_mps = glint::geometry::rotZ(-yaw_rad[i], v_world);
        s.height_m = z_m[i];
        s.yaw_rad = 0.0;
        history.add(s);
      }
      for (int a = 0; a < kAgents; ++a)
        for (int b = a + 1; b < kAgents; ++b) ranges.push_back(ge::RangeSample{t, a, b, (p_m[b] - p_m[a]).norm()});
      t_n = t;
    }
    // The pairs exist (their pairwise estimates come from the test's ensure_pairwise).
    bank.enqueue(1, ranges.front());
    bank.enqueue(2, ranges.front());
  }
  Eigen::Vector3d truth(int id) const { return p_m[id] - p_m[0]; }
};

std::vector<ge::NeighbourPose> freshEstimates() {
  std::vector<ge::NeighbourPose> out(2);
  out[0].id = 1;
  out[1].id = 2;
  return out;
}

}  // namespace

TEST(JointScheduler, CarriesAMemoryByBothOdometries) {
  ge::JointScheduler::Memory m{};
  m.p_m = Eigen::Vector3d(1, 0, 0);
  m.yaw_rad = M_PI / 2;
  m.bias_mps = Eigen::Vector2d(0.1, 0.0);
  m.t_utime = 1000000;
  m.cum_self_m = Eigen::Vector3d(2, 0, 0);
  m.cum_other_m = Eigen::Vector3d(0, 0, 0);
  // In 2 s the neighbour's odometry says 1 m along its x (L_self's y), 0.2 m of which is its
  // bias; the observer moved 0.5 m along x.
  const ge::JointAgentState s =
      ge::JointScheduler::carried(m, Eigen::Vector3d(2.5, 0, 0), Eigen::Vector3d(1.0, 0, 0), 3000000);
  EXPECT_NEAR(s.p_m.x(), 0.5, 1e-12);
  EXPECT_NEAR(s.p_m.y(), 0.8, 1e-12);
  EXPECT_NEAR(s.p_m.z(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.yaw_rad, M_PI / 2);
  EXPECT_DOUBLE_EQ(s.bias_mps.x(), 0.1);
}

TEST(JointScheduler, SolvesColdFromPairwiseThenCarries) {
  Swarm swarm;
  ge::JointParams params;
  ge::JointWindow window(0, params, params.tau_s);
  for (const auto& r : swarm.ranges) window.store(r);
  ge::HeadingPriorBook headings(params.heading_prior, params.tau_s);
  ge::RobustRangeCounts counts;
  ge::JointScheduler scheduler(0, params, 0.1);

  std::vector<ge::NeighbourPose> out = freshEstimates();
  int pairwise_calls = 0;
  const std::function<void(size_t)> ensure_pairwise = [&](size_t k) {
    // A rough pairwise estimate: 0.3 m and 0.1 rad off.
    ++pairwise_calls;
    const int id = out[k].id;
    out[k].pose.valid = true;
    out[k].pose.p_m = swarm.truth(id) + Eigen::Vector3d(0.3, -0.2, 0.0);
    out[k].pose.yaw_rad = swarm.yaw_rad[id] + 0.1;
  };
  const ge::JointContext ctx{swarm.history, swarm.bank, window, headings, counts, 15.0, false, ensure_pairwise};
  scheduler.refine(ctx, &out);
  EXPECT_GT(pairwise_calls, 0);
  for (const auto& n : out) {
    ASSERT_TRUE(n.joint) << n.id << ": " << toString(n.origin);
    EXPECT_EQ(n.origin, ge::PoseOrigin::kJoint);
    EXPECT_EQ(n.utime, swarm.t_n);
    EXPECT_LT((n.pose.p_m - swarm.truth(n.id)).norm(), 0.02) << n.id;
    EXPECT_LT(std::abs(std::remainder(n.pose.yaw_rad - swarm.yaw_rad[n.id], 2 * M_PI)), 0.01) << n.id;
    EXPECT_EQ(n.pose.num_ranges, 2 * (Swarm::kPeriods + 1));
  }
  EXPECT_EQ(counts.joint_ranges, 3 * (Swarm::kPeriods + 1));
  EXPECT_EQ(scheduler.memory().size(), 2u);

  // The same t_N again, within the solve period: carried from the memory, no solve, no pairwise.
  const std::vector<ge::NeighbourPose> solved = out;
  out = freshEstimates();
  pairwise_calls = 0;
  scheduler.refine(ctx, &out);
  EXPECT_EQ(pairwise_calls, 0);
  for (size_t k = 0; k < out.size(); ++k) {
    EXPECT_TRUE(out[k].joint);
    EXPECT_NEAR((out[k].pose.p_m - solved[k].pose.p_m).norm(), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(out[k].pose.yaw_rad, solved[k].pose.yaw_rad);
  }
  EXPECT_EQ(counts.joint_ranges, 3 * (Swarm::kPeriods + 1));
}

TEST(JointScheduler, LeavesNeighboursWithTooFewRangesOrStaleToPairwise) {
  Swarm swarm;
  ge::JointParams params;
  params.min_ranges = 1000;  // more than the window holds
  ge::JointWindow window(0, params, params.tau_s);
  for (const auto& r : swarm.ranges) window.store(r);
  ge::HeadingPriorBook headings(params.heading_prior, params.tau_s);
  ge::RobustRangeCounts counts;
  ge::JointScheduler scheduler(0, params, 0.1);
  std::vector<ge::NeighbourPose> out = freshEstimates();
  out[1].stale = true;
  const std::function<void(size_t)> ensure_pairwise = [&](size_t k) {
    out[k].pose.valid = true;
    out[k].pose.p_m = swarm.truth(out[k].id);
  };
  const ge::JointContext ctx{swarm.history, swarm.bank, window, headings, counts, 15.0, false, ensure_pairwise};
  scheduler.refine(ctx, &out);
  EXPECT_FALSE(out[0].joint);
  EXPECT_EQ(out[0].origin, ge::PoseOrigin::kTooFewRanges);
  EXPECT_FALSE(out[1].joint);
  EXPECT_EQ(out[1].origin, ge::PoseOrigin::kStale);
  EXPECT_TRUE(scheduler.memory().empty());
  EXPECT_EQ(counts.joint_ranges, 0);
}
