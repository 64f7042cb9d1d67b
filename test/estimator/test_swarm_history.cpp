// SwarmEstimator's velocity history stays bounded when a pair is never ranged again (a neighbour
// the observer lost for good): every track used to keep every broadcast from that pair's last
// range on. After a gap longer than the history the pair starts afresh.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/swarm_estimator.hpp"

namespace {

namespace ge = glint::estimator;

// Agents 0 (observer), 1, 2 on straight-line-and-wobble paths in one frame, 10 Hz broadcasts;
// the observer ranges 1 at every broadcast and 2 only while ranged_2(t_s).
struct World {
  Eigen::Vector3d p[3] = {{0, 0, 1}, {3, 1, 1}, {-2, 2, 1}};
  static Eigen::Vector3d vel(int id, double t_s) {
    return {0.3 * std::sin(0.2 * t_s + id), 0.2 * std::cos(0.15 * t_s + 2 * id), 0.0};
  }
};

template <typename Ranged2>
void fly(ge::SwarmEstimator& est, World& w, int k_from, int k_to, Ranged2 ranged_2) {
  for (int k = k_from; k < k_to; ++k) {
    const int64_t utime = (k + 1) * 100000;
    const double t_s = utime * 1e-6;
    Eigen::Vector3d v[3];
    for (int id = 0; id < 3; ++id) {
      v[id] = World::vel(id, t_s);
      w.p[id] += v[id] * 0.1;
    }
    for (int id = 0; id < 3; ++id) {
      ge::AgentStateSample s;
      s.utime = utime;
      s.id = id;
      s.vel_mps = v[id];
      s.height_m = w.p[id].z();
      if (id == 0) {
        s.ranges.push_back({utime - 1000, 0, 1, (w.p[1] - w.p[0]).norm()});
        if (ranged_2(t_s)) s.ranges.push_back({utime - 2000, 0, 2, (w.p[2] - w.p[0]).norm()});
      }
      EXPECT_TRUE(est.addAgentState(s).empty()) << "t " << t_s << " id " << id;
    }
    if (k % 10 == 9) est.estimates(utime);
  }
}

TEST(SwarmEstimator, VelocityHistoryStaysBoundedWhenAPairIsNoLongerRanged) {
  const ge::SwarmEstimatorParams params;
  ge::SwarmEstimator est(0, params);
  World w;
  // 3 s with both pairs ranged, then 300 s in which 2 only broadcasts.
  fly(est, w, 0, 30, [](double) { return true; });
  fly(est, w, 30, 3030, [](double) { return false; });
  // History: the joint window's (window + stale timeout + 1 s) per track once 2's last range is
  // more than 60 s old, not the 300 s since then.
  const double keep_s = params.joint.window_s + params.stale_after_s + 1.0;  // 18 s: 180 broadcasts
  const size_t held = est.velocitySegmentsHeld();
  EXPECT_LT(held, static_cast<size_t>(3 * (10 * keep_s + 20)));
  EXPECT_GT(held, static_cast<size_t>(3 * (10 * keep_s - 10)));
  // 2 is ranged again: the pair starts afresh (no 300 s gap integrated) and is estimated again.
  fly(est, w, 3030, 3130, [](double) { return true; });
  const auto poses = est.estimates(3130 * 100000);
  ASSERT_EQ(poses.size(), 2u);
  const ge::NeighbourPose& n2 = poses[1];
  ASSERT_EQ(n2.id, 2);
  EXPECT_FALSE(n2.stale);
  ASSERT_TRUE(n2.pose.valid);
  EXPECT_LE(n2.pose.num_ranges, 100);  // the 100 ranges since the return, none of the 30 before the gap
  EXPECT_GT(n2.pose.num_ranges, 80);
  const double truth_range_m = (w.p[2] - w.p[0]).norm();
  EXPECT_NEAR(n2.pose.p_m.norm(), truth_range_m, 0.3);
}

}  // namespace
