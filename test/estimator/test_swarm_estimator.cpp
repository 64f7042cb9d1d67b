// The UWB source's estimator, SwarmEstimator: one observer's pairwise estimates of every
// neighbour from the agents' 10 Hz state broadcasts (simulated odometry and ranges through
// AgentStateBuilder, sensor_simulator.hpp), against the simulator's truth; its refusals and the
// stale timeout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "estimator/swarm_estimator.hpp"
#include "uwb_flight.hpp"

using namespace glint::estimator::testing;

// Random flight with the paper's noise and a slowly varying odometry bias (0.01 m/s, 30 s): the
// bias dominates the error (with it off the median is ~0.08 m), so a shorter forgetting time
// than the paper's 15 s does better here.
TEST(UwbPipeline, AmlEstimatesEveryNeighbourFromBroadcasts) {
  const auto r = fly("aml", 7, 40.0, /*shuffle=*/false, /*tau_s=*/6.0);
  ASSERT_GT(r.position_errors_m.size(), 40u);
  EXPECT_EQ(r.stale, 0);
  const double med = median(r.position_errors_m);
  RecordProperty("median_position_error_m", std::to_string(med));
  for (const auto& [id, errs] : r.errors_by_neighbour_m) std::printf("neighbour %d: median %.3f m\n", id, median(errs));
  EXPECT_LT(med, 0.25);
  EXPECT_LT(median(r.heading_errors_deg), 8.0);  // paper 001 flies with ~24°
  const auto r15 = fly("aml", 7, 40.0, false, 15.0);
  EXPECT_LT(median(r15.position_errors_m), 0.6);
}

TEST(UwbPipeline, ArrivalOrderOfBroadcastsDoesNotMatter) {
  const auto in_order = fly("aml", 11, 25.0, false);
  const auto shuffled = fly("aml", 11, 25.0, true);
  ASSERT_EQ(in_order.position_errors_m.size(), shuffled.position_errors_m.size());
  for (size_t k = 0; k < in_order.position_errors_m.size(); ++k)
    EXPECT_NEAR(in_order.position_errors_m[k], shuffled.position_errors_m[k], 1e-9);
}

TEST(UwbPipeline, EkfBaselineRunsOnTheSameData) {
  const auto r = fly("ekf", 7, 40.0, false);
  ASSERT_GT(r.position_errors_m.size(), 40u);
  for (double e : r.position_errors_m) EXPECT_TRUE(std::isfinite(e));
}

TEST(SwarmEstimator, RejectsBadInputWithAReason) {
  glint::estimator::SwarmEstimator est(0, {});
  glint::estimator::AgentStateSample s;
  s.utime = 100000;
  s.id = 0;
  s.ranges.push_back({90000, 0, 1, -1.0});
  s.ranges.push_back({95000, 0, 1, std::nan("")});
  const auto reasons = est.addAgentState(s);
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_NE(reasons[0].find("not positive"), std::string::npos);
  EXPECT_FALSE(est.addAgentState(s).empty());  // same utime again: out of order
  s.utime = 200000;
  s.vel_mps.x() = std::nan("");
  EXPECT_FALSE(est.addAgentState(s).empty());
  // An unknown kind is refused where it is named (the command line), never reaches an estimator.
  EXPECT_FALSE(glint::estimator::parseEstimatorKind("nope").has_value());
}

TEST(SwarmEstimator, SilentNeighbourGoesStale) {
  glint::estimator::SwarmEstimator est(0, {});
  for (int k = 1; k <= 30; ++k) {
    for (int id : {0, 1}) {
      glint::estimator::AgentStateSample s;
      s.utime = k * 100000;
      s.id = id;
      s.vel_mps = Eigen::Vector3d(id == 0 ? 0.2 * std::sin(0.3 * k) : 0.0, 0.1, 0.0);
      s.height_m = 1.0;
      if (id == 0) s.ranges.push_back({k * 100000 - 50000, 0, 1, 2.0 + 0.01 * k});
      est.addAgentState(s);
    }
  }
  auto poses = est.estimates(3000000);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_FALSE(poses[0].stale);
  EXPECT_NEAR(poses[0].age_s, 0.05, 1e-9);
  // Only the observer keeps broadcasting: after 2 s of message time the neighbour is stale.
  for (int k = 31; k <= 60; ++k) {
    glint::estimator::AgentStateSample s;
    s.utime = k * 100000;
    s.id = 0;
    s.height_m = 1.0;
    est.addAgentState(s);
  }
  poses = est.estimates(6000000);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_TRUE(poses[0].stale);
}
