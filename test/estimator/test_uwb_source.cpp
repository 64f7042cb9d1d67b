// estimator/sources/uwb_source.cpp: the range rate behind the published covariance counts the
// observer's own broadcast ranges only (positive and finite, with the observer at either end),
// the covariance is then the solver's scaled by max(1, rate * tau_c) (hand-computed); input()
// carries the pose and the joint time (or the update's when none); status per validity and
// staleness; forgetAgent drops the neighbour's estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "estimator/sources/uwb_source.hpp"

using namespace glint::estimator;

namespace {
NeighbourPose neighbour(int id) {
  NeighbourPose n;
  n.id = id;
  n.pose.valid = true;
  n.pose.p_m = Eigen::Vector3d(2, -1, 0.5);
  n.pose.yaw_rad = 1.25;
  n.pose.cov = Eigen::Vector4d(0.01, 0.02, 0.03, 0.001).asDiagonal();
  n.pose.cov(0, 3) = n.pose.cov(3, 0) = 0.002;
  n.pose.cost = 4.5;
  n.pose.heading_margin = 12.0;
  n.pose.num_ranges = 77;
  n.age_s = 0.05;
  return n;
}

// 20 own ranges with neighbour 3 over a second (either end), and what must not count.
void feed(UwbSource& src) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 10; ++k) {
    AgentStateSample own;
    own.id = 0;
    own.utime = 1'000'000 + k * 100'000;
    own.ranges = {{own.utime - 50'000, 0, 3, 4.0}, {own.utime, 3, 0, 4.1},  // counted
                  {own.utime, 0, 3, nan},          {own.utime, 0, 3, 0.0},   // gated
                  {own.utime, 3, 4, 5.0},          {own.utime, 0, 0, 1.0}};  // not the observer's pair
    src.addAgentState(own);
    AgentStateSample other;  // neighbour 3's broadcast of the same kind of ranges: not the observer's count
    other.id = 3;
    other.utime = own.utime;
    other.ranges = {{own.utime, 0, 3, 4.0}, {own.utime, 3, 0, 4.0}, {own.utime, 3, 0, 4.0}};
    src.addAgentState(other);
  }
}
}  // namespace

TEST(UwbSourceOwn, CovarianceScaledByTheOwnRangeRate) {
  UwbSource src(0, SwarmEstimatorParams{});
  feed(src);
  src.update(2'000'000);
  const NeighbourPose n = neighbour(3);
  // 20 ranges over the 5 s window: 4 Hz, k = 4 * 2 s = 8; heights: k_z = max(1, 10 * 0.1) = 1.
  const Eigen::Matrix4d c = src.covariance(n);
  EXPECT_NEAR(c(0, 0), 0.08, 1e-12);
  EXPECT_NEAR(c(1, 1), 0.16, 1e-12);
  EXPECT_NEAR(c(2, 2), 0.03, 1e-12);
  EXPECT_NEAR(c(3, 3), 0.008, 1e-12);
  EXPECT_NEAR(c(0, 3), 0.016, 1e-12);
  EXPECT_NEAR(c(3, 0), 0.016, 1e-12);
  EXPECT_NEAR(c(0, 2), 0.0, 1e-15);
  // The same through the covariance model with the counted rate.
  RangeRateCounter rate(5.0);
  for (int k = 0; k < 10; ++k) {
    rate.add(3, 1'000'000 + k * 100'000 - 50'000);
    rate.add(3, 1'000'000 + k * 100'000);
  }
  EXPECT_TRUE(c.isApprox(consistentUwbCovariance(n.pose.cov, rate.rateHz(3, 2'000'000)), 1e-12));
  // A neighbour never ranged by the observer: rate 0, the solver's covariance (with its floors).
  const Eigen::Matrix4d c7 = src.covariance(neighbour(7));
  EXPECT_NEAR(c7(0, 0), 0.01, 1e-12);
  EXPECT_NEAR(c7(3, 3), 0.001, 1e-12);
}

TEST(UwbSourceOwn, RateDecaysWithMessageTime) {
  UwbSource src(0, SwarmEstimatorParams{});
  feed(src);
  src.update(7'000'000);  // the window [2.0, 7.0] s holds none of the ranges (0.95 .. 1.9 s): k = 1
  const Eigen::Matrix4d c = src.covariance(neighbour(3));
  EXPECT_NEAR(c(0, 0), 0.01, 1e-12);
  src.update(6'500'000);  // the window [1.5, 6.5] s: 1.5 (exactly 5 s old), 1.55, 1.6, ..., 1.9
  const Eigen::Matrix4d c2 = src.covariance(neighbour(3));
  // 9 ranges / 5 s = 1.8 Hz, k = 1.8 * 2 s = 3.6.
  EXPECT_NEAR(c2(0, 0), 0.01 * 3.6, 1e-12);
}

TEST(UwbSourceOwn, InputCarriesThePoseAndItsTime) {
  UwbSource src(0, SwarmEstimatorParams{});
  src.update(5'000'000);
  NeighbourPose n = neighbour(3);
  auto in = src.input(n);
  ASSERT_TRUE(in.has_value());
  EXPECT_EQ(in->utime, 5'000'000);  // utime -1: the time asked for
  EXPECT_EQ(in->p_m, n.pose.p_m);
  EXPECT_EQ(in->yaw_rad, 1.25);
  EXPECT_EQ(in->cost, 4.5);
  EXPECT_EQ(in->heading_margin, 12.0);
  EXPECT_EQ(in->num_measurements, 77);
  EXPECT_EQ(in->cov, src.covariance(n));
  n.utime = 4'700'000;  // a joint pose at t_N
  n.joint = true;
  EXPECT_EQ(src.input(n)->utime, 4'700'000);
  n.stale = true;
  EXPECT_FALSE(src.input(n).has_value());
  n.stale = false;
  n.pose.valid = false;
  EXPECT_FALSE(src.input(n).has_value());
}

TEST(UwbSourceOwn, StatusPerValidityAndStaleness) {
  NeighbourPose n = neighbour(2);
  auto s = UwbSource::status(n);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kOk);
  EXPECT_EQ(s.age_s, 0.05);
  EXPECT_FALSE(s.gated);
  n.stale = true;  // stale wins over valid
  s = UwbSource::status(n);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kStale);
  n.pose.valid = false;
  EXPECT_EQ(UwbSource::status(n).reason, SourceReason::kStale);
  n.stale = false;
  EXPECT_EQ(UwbSource::status(n).reason, SourceReason::kNoEstimate);
  EXPECT_FALSE(UwbSource::status(n).valid);
}

TEST(UwbSourceOwn, ForgetAgentDropsItsEstimate) {
  UwbSource src(0, SwarmEstimatorParams{});
  EXPECT_EQ(src.selfId(), 0);
  feed(src);
  const auto& est = src.update(2'000'000);
  bool had3 = false;
  for (const auto& n : est) had3 |= n.id == 3;
  ASSERT_TRUE(had3);  // a neighbour heard has an entry (valid or not)
  src.forgetAgent(3);
  for (const auto& n : src.estimates()) EXPECT_NE(n.id, 3);
}
