// VelocityHistory: the broadcasts' piecewise-constant velocity, integrated and averaged over
// intervals, the antennas placed by the heading, and the pruning.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/velocity_history.hpp"

namespace ge = glint::estimator;

namespace {

ge::AgentStateSample broadcast(int id, int64_t utime, Eigen::Vector3d vel_mps, double height_m, double yaw_rad = 0.0) {
  ge::AgentStateSample s;
  s.id = id;
  s.utime = utime;
  s.vel_mps = vel_mps;
  s.height_m = height_m;
  s.yaw_rad = yaw_rad;
  return s;
}

}  // namespace

TEST(VelocityHistory, IntegratesAndAveragesThePiecewiseConstantVelocity) {
  ge::VelocityHistory h(true);
  // The first broadcast covers one nominal period (0.9, 1.0] s; the next ones follow on.
  ASSERT_TRUE(h.add(broadcast(3, 1000000, {1.0, 0.0, 0.0}, 2.0)));
  ASSERT_TRUE(h.add(broadcast(3, 1100000, {3.0, 0.0, 0.0}, 2.5)));
  ASSERT_TRUE(h.add(broadcast(3, 1300000, {0.0, 2.0, 0.0}, 3.0)));
  EXPECT_FALSE(h.add(broadcast(3, 1300000, {9.0, 9.0, 9.0}, 9.0)));  // not newer: refused, nothing changed
  ASSERT_NE(h.find(3), nullptr);
  EXPECT_EQ(h.find(4), nullptr);
  const ge::AgentTrack& t = h.at(3);
  EXPECT_EQ(t.covered_utime, 1300000);
  EXPECT_EQ(h.segmentsHeld(), 3u);

  Eigen::Vector3d cum;
  ASSERT_TRUE(ge::VelocityHistory::cumulativeAt(t, 1050000, &cum));  // 0.1 s at 1 + 0.05 s at 3
  EXPECT_NEAR(cum.x(), 0.25, 1e-12);
  ASSERT_TRUE(ge::VelocityHistory::cumulativeAt(t, 1200000, &cum));  // + 0.05 s at 3 + 0.1 s at (0, 2)
  EXPECT_NEAR(cum.x(), 0.4, 1e-12);
  EXPECT_NEAR(cum.y(), 0.2, 1e-12);
  EXPECT_FALSE(ge::VelocityHistory::cumulativeAt(t, 1300001, &cum));  // beyond what is covered
  EXPECT_FALSE(ge::VelocityHistory::cumulativeAt(t, 899999, &cum));   // before the first period

  Eigen::Vector3d vel;
  double height = 0;
  // (0.95, 1.15]: 0.05 s at 1, 0.1 s at 3, 0.05 s at (0, 2) → mean over 0.2 s.
  ASSERT_TRUE(ge::VelocityHistory::meanVelocity(t, 950000, 1150000, &vel, &height));
  EXPECT_NEAR(vel.x(), (0.05 + 0.3) / 0.2, 1e-12);
  EXPECT_NEAR(vel.y(), 0.1 / 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(height, 3.0);  // the broadcast covering 1.15 s
  // Before the first broadcast its velocity is held.
  ASSERT_TRUE(ge::VelocityHistory::meanVelocity(t, 800000, 1000000, &vel, &height));
  EXPECT_NEAR(vel.x(), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(height, 2.0);
  EXPECT_FALSE(ge::VelocityHistory::meanVelocity(t, 1000000, 1400000, &vel, &height));
}

TEST(VelocityHistory, PlacesTheAntennaByTheInterpolatedHeading) {
  ge::AgentStateSample s = broadcast(1, 1000000, Eigen::Vector3d::Zero(), 1.0, 0.0);
  s.tags_m[7] = Eigen::Vector3d(0.2, 0.0, 0.1);
  ge::VelocityHistory with(true), without(false);
  for (ge::VelocityHistory* h : {&with, &without}) {
    ASSERT_TRUE(h->add(s));
    ge::AgentStateSample next = s;
    next.utime = 1100000;
    next.yaw_rad = M_PI / 2;  // turned a quarter over the period
    ASSERT_TRUE(h->add(next));
  }
  const ge::AgentTrack& t = with.at(1);
  const Eigen::Vector3d end = with.leverAt(t, 1100000, 7);  // at 90°: body x is own y
  EXPECT_NEAR(end.x(), 0.0, 1e-12);
  EXPECT_NEAR(end.y(), 0.2, 1e-12);
  EXPECT_NEAR(end.z(), 0.1, 1e-12);
  const Eigen::Vector3d mid = with.leverAt(t, 1050000, 7);  // halfway: 45°
  EXPECT_NEAR(mid.x(), 0.2 * std::cos(M_PI / 4), 1e-9);
  EXPECT_NEAR(mid.y(), 0.2 * std::sin(M_PI / 4), 1e-9);
  EXPECT_EQ(with.leverAt(t, 1100000, 8), Eigen::Vector3d::Zero());   // an unknown tag
  EXPECT_EQ(with.leverAt(t, 1100000, -1), Eigen::Vector3d::Zero());  // the body origin
  EXPECT_EQ(without.leverAt(without.at(1), 1100000, 7), Eigen::Vector3d::Zero());
}

TEST(VelocityHistory, DropsOldSegmentsButKeepsTwoAndForgets) {
  ge::VelocityHistory h(false);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(h.add(broadcast(2, 1000000 + k * 100000, {0.5, 0, 0}, 1.0)));
  ASSERT_TRUE(h.add(broadcast(5, 1000000, {0, 0, 0}, 1.0)));
  EXPECT_EQ(h.segmentsHeld(), 11u);
  h.dropBefore(1450000);  // segments ending before: the second one ends at 1.1 s ... 1.4 s
  EXPECT_EQ(h.at(2).segments.size(), 6u);
  EXPECT_EQ(h.at(2).segments.front().end_utime, 1400000);
  // The cumulative displacement stays on the same origin after the drop.
  Eigen::Vector3d cum;
  ASSERT_TRUE(ge::VelocityHistory::cumulativeAt(h.at(2), 1900000, &cum));
  EXPECT_NEAR(cum.x(), 0.5, 1e-12);
  h.dropBefore(1e12);
  EXPECT_EQ(h.at(2).segments.size(), 2u);
  EXPECT_EQ(h.at(5).segments.size(), 1u);
  h.forget(2);
  EXPECT_EQ(h.find(2), nullptr);
  EXPECT_EQ(h.segmentsHeld(), 1u);
}

TEST(VelocityHistory, RestoresContiguousSegmentsAndBridgesTheGap) {
  ge::VelocityHistory h(false);
  ge::WarmTrack w{4, {}};
  w.segments.push_back(ge::WarmSegment{900000, 1000000, Eigen::Vector3d(1, 0, 0), 1.0});
  w.segments.push_back(ge::WarmSegment{1000000, 1100000, Eigen::Vector3d(1, 0, 0), 1.0});
  w.segments.push_back(ge::WarmSegment{1200000, 1300000, Eigen::Vector3d(5, 0, 0), 1.0});  // not contiguous: dropped
  h.restore(w);
  EXPECT_EQ(h.at(4).covered_utime, 1100000);
  EXPECT_EQ(h.at(4).segments.size(), 2u);
  // One second later, at 3 m/s: the missed broadcasts ramp from 1 to 3 m/s.
  ASSERT_TRUE(h.add(broadcast(4, 2100000, {3.0, 0, 0}, 1.0)));
  const ge::AgentTrack& t = h.at(4);
  EXPECT_EQ(t.covered_utime, 2100000);
  EXPECT_EQ(t.segments.size(), 2u + 9u + 1u);  // 0.9 s bridged in 0.1 s steps, then the broadcast
  for (size_t k = 3; k < t.segments.size(); ++k) EXPECT_GT(t.segments[k].vel_mps.x(), t.segments[k - 1].vel_mps.x());
  EXPECT_GT(t.segments[2].vel_mps.x(), 1.0);
  EXPECT_LT(t.segments[10].vel_mps.x(), 3.0);
  h.restore(ge::WarmTrack{6, {}});  // nothing to keep
  EXPECT_EQ(h.find(6), nullptr);
}
