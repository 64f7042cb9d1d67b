// AmlPoseEstimator (estimator/aml_pose_estimator.cpp) beyond the accuracy of test_pose.cpp: no
// estimate before two ranges; the heading track (full searches exactly on the period rule,
// tracked estimates equal to a full search's); the outlier gate (a gated range changes nothing
// but carries the odometry on, the re-anchor after outlier_max_consecutive); the cost profile's
// minimum at the true heading; each refused input's reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "estimator/pose_estimator.hpp"
#include "flight_sim.hpp"

namespace ge = glint::estimator;
using glint::test::FlightConfig;
using glint::test::headingErrorDeg;
using glint::test::simulateFlight;

namespace {

FlightConfig noiseless(double yaw_deg, unsigned seed) {
  FlightConfig cfg;
  cfg.seed = seed;
  cfg.yaw_true_rad = yaw_deg * M_PI / 180.0;
  cfg.p0_m = Eigen::Vector3d(2.5, -1.5, 0.4);
  return cfg;
}

}  // namespace

TEST(AmlPoseEstimator, NoEstimateBeforeTwoRanges) {
  const auto fl = simulateFlight(noiseless(40.0, 1));
  ge::AmlPoseEstimator est;
  EXPECT_FALSE(est.estimate().valid);
  EXPECT_EQ(est.estimate().num_ranges, 0);
  ASSERT_TRUE(est.update(fl.steps[0], nullptr));
  const ge::PoseEstimate one = est.estimate();
  EXPECT_FALSE(one.valid);
  EXPECT_EQ(one.num_ranges, 1);
  EXPECT_EQ(est.fullSolves(), 0);  // nothing searched for a single range
  EXPECT_DOUBLE_EQ(est.latestRange(), fl.steps[0].range_m);
  ASSERT_TRUE(est.update(fl.steps[1], nullptr));
  EXPECT_EQ(est.estimate().num_ranges, 2);
  EXPECT_EQ(est.fullSolves(), 1);
}

// Estimates at every range from 5 s on: the tracked heading agrees with a full search at every
// step, and full searches happen exactly when the period since the last one has run out.
TEST(AmlPoseEstimator, HeadingTrackFollowsTheFullSearchAndRefreshesOnItsPeriod) {
  const auto fl = simulateFlight(noiseless(123.4, 7));
  ge::PairwiseParams tracking;
  tracking.heading_full_period_s = 2.0;
  tracking.heading_ambiguous_margin_m2 = -1.0;  // never ambiguous: one period
  ge::PairwiseParams full = tracking;
  full.heading_track = false;
  ge::AmlPoseEstimator tracked(tracking), searched(full);
  int expected_full = 0, estimates = 0;
  double t_full_s = -1e9, worst_yaw_deg = 0.0, worst_p_m = 0.0;
  for (std::size_t k = 0; k < fl.steps.size(); ++k) {
    ASSERT_TRUE(tracked.update(fl.steps[k], nullptr));
    ASSERT_TRUE(searched.update(fl.steps[k], nullptr));
    if (fl.steps[k].t_s < 5.0) continue;
    const ge::PoseEstimate a = tracked.estimate(), b = searched.estimate();
    ++estimates;
    if (fl.steps[k].t_s - t_full_s >= tracking.heading_full_period_s) {
      ++expected_full;
      t_full_s = fl.steps[k].t_s;
    }
    ASSERT_TRUE(a.valid && b.valid);
    worst_yaw_deg = std::max(worst_yaw_deg, headingErrorDeg(a.yaw_rad, b.yaw_rad));
    worst_p_m = std::max(worst_p_m, (a.p_m - b.p_m).norm());
    EXPECT_LT((a.p_m - fl.p_true_m[k]).norm(), 1e-4) << "t " << fl.steps[k].t_s;
  }
  EXPECT_EQ(estimates, 251);
  EXPECT_EQ(tracked.fullSolves(), expected_full);  // every 2 s over 25 s: the rest tracked
  EXPECT_GE(expected_full, 12);
  EXPECT_LE(expected_full, 13);
  EXPECT_EQ(searched.fullSolves(), estimates);
  EXPECT_LT(worst_yaw_deg, 1e-3);
  EXPECT_LT(worst_p_m, 1e-4);
  EXPECT_LT(headingErrorDeg(tracked.estimate().yaw_rad, fl.yaw_true_rad), 1e-3);
}

TEST(AmlPoseEstimator, GatedRangeIsAMissedOneAndTheOdometryCarriesThePoseOn) {
  const auto fl = simulateFlight(noiseless(250.0, 3));
  ge::AmlPoseEstimator est, reference;
  for (std::size_t k = 0; k < fl.steps.size(); ++k) {
    ge::RangeStep s = fl.steps[k];
    std::string why;
    if (k == 150) {
      s.range_m += 5.0;  // far beyond what 0.1 s of flight can change the distance by
      ASSERT_TRUE(est.update(s, &why));  // the odometry is used...
      EXPECT_NE(why.find("gated as outlier"), std::string::npos) << why;
      EXPECT_EQ(est.numGated(), 1);
      EXPECT_EQ(est.numRanges(), 150);  // ...the range is not
      // Right after the gated range, the pose is the last used range's moved on by the odometry.
      const ge::PoseEstimate now = est.estimate();
      ASSERT_TRUE(now.valid);
      EXPECT_LT((now.p_m - fl.p_true_m[k]).norm(), 1e-5);
      // The reference never saw that range: the same as a step dropped with its odometry merged
      // into the next one.
      continue;
    }
    if (k == 151) {
      ge::RangeStep merged = s;
      merged.v_i_mps = (fl.steps[150].v_i_mps + s.v_i_mps) / 2.0;
      merged.v_j_mps = (fl.steps[150].v_j_mps + s.v_j_mps) / 2.0;
      ASSERT_TRUE(reference.update(merged, nullptr));
    } else {
      ASSERT_TRUE(reference.update(s, nullptr));
    }
    ASSERT_TRUE(est.update(s, &why));
    EXPECT_EQ(why, "") << "step " << k;
  }
  EXPECT_EQ(est.numGated(), 1);
  EXPECT_EQ(est.numRanges(), static_cast<int>(fl.steps.size()) - 1);
  EXPECT_EQ(reference.numRanges(), est.numRanges());
  const ge::PoseEstimate a = est.estimate(), b = reference.estimate();
  EXPECT_LT((a.p_m - b.p_m).norm(), 1e-6);
  EXPECT_LT((a.p_m - fl.p_true_m.back()).norm(), 1e-5);
  EXPECT_LT(headingErrorDeg(a.yaw_rad, fl.yaw_true_rad), 1e-4);
}

TEST(AmlPoseEstimator, OutliersInARowAreAcceptedAfterTheMaximumToReAnchor) {
  const auto fl = simulateFlight(noiseless(10.0, 4));
  ge::PairwiseParams p;
  p.outlier_max_consecutive = 3;
  ge::AmlPoseEstimator est(p);
  for (std::size_t k = 0; k < 100; ++k) ASSERT_TRUE(est.update(fl.steps[k], nullptr));
  ASSERT_EQ(est.numRanges(), 100);
  // The other aircraft "jumps" 4 m farther away for good (a range bias appearing): three ranges
  // gated, the fourth taken as the new truth.
  for (std::size_t k = 100; k < 104; ++k) {
    ge::RangeStep s = fl.steps[k];
    s.range_m += 4.0;
    std::string why;
    ASSERT_TRUE(est.update(s, &why));
    if (k < 103) {
      EXPECT_NE(why.find("gated as outlier"), std::string::npos) << "step " << k;
    } else {
      EXPECT_EQ(why, "") << "the fourth in a row is accepted";
    }
  }
  EXPECT_EQ(est.numGated(), 3);
  EXPECT_EQ(est.numRanges(), 101);
  EXPECT_DOUBLE_EQ(est.latestRange(), fl.steps[103].range_m + 4.0);
  // The count starts over once a range is used: the next true one, 4 m off the new anchor, is
  // gated again.
  const ge::RangeStep& s = fl.steps[104];
  std::string why;
  ASSERT_TRUE(est.update(s, &why));
  EXPECT_NE(why.find("gated as outlier"), std::string::npos) << why;
  EXPECT_EQ(est.numGated(), 4);
}

TEST(AmlPoseEstimator, CostProfileIsZeroAtTheTrueHeadingOnly) {
  const auto fl = simulateFlight(noiseless(200.0, 9));
  ge::AmlPoseEstimator est;
  for (const auto& s : fl.steps) ASSERT_TRUE(est.update(s, nullptr));
  const std::vector<double> cost = est.costProfile(360);
  ASSERT_EQ(cost.size(), 360u);
  std::size_t best = 0;
  for (std::size_t g = 1; g < cost.size(); ++g)
    if (cost[g] < cost[best]) best = g;
  EXPECT_EQ(best, 200u);
  const double e = std::abs(est.objectiveAt(200.0 * M_PI / 180.0).e);
  EXPECT_LT(cost[200], 1e-12 * e);  // zero up to rounding
  EXPECT_GT(cost[190], 1e3 * (cost[200] + 1e-9));  // 10 degrees off costs
  EXPECT_TRUE(est.costProfile(0).empty());
  EXPECT_TRUE(est.costProfile(-3).empty());
  // The inner solve at the true heading gives the true position at the latest range.
  const ge::RangeQcqpSolution sol = est.solveAt(200.0 * M_PI / 180.0);
  ASSERT_TRUE(sol.ok);
  EXPECT_LT((sol.p_m - fl.p_true_m.back()).norm(), 1e-6);
  // And estimate() agrees (on the grid of 72, refined to the same optimum).
  const ge::PoseEstimate pe = est.estimate();
  EXPECT_LT(headingErrorDeg(pe.yaw_rad, 200.0 * M_PI / 180.0), 1e-4);
  EXPECT_GE(pe.yaw_rad, 0.0);
  EXPECT_LT(pe.yaw_rad, 2.0 * M_PI);
}

TEST(AmlPoseEstimator, EachRefusedInputSaysWhy) {
  ge::RangeStep s;
  s.t_s = 1.0;
  s.range_m = 3.0;
  EXPECT_EQ(ge::checkRangeStep(s, std::nullopt), "");
  EXPECT_EQ(ge::checkRangeStep(s, 0.5), "");
  ge::RangeStep bad = s;
  bad.t_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ge::checkRangeStep(bad, std::nullopt), "non-finite time");
  bad = s;
  bad.range_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ge::checkRangeStep(bad, std::nullopt), "non-finite range");
  bad.range_m = -2.0;
  EXPECT_EQ(ge::checkRangeStep(bad, std::nullopt), "range not positive (-2.000000 m)");
  bad = s;
  bad.v_i_mps.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ge::checkRangeStep(bad, std::nullopt), "non-finite velocity");
  EXPECT_EQ(ge::checkRangeStep(s, 1.0), "time not increasing (1.000000 s after 1.000000 s)");
  EXPECT_EQ(ge::checkRangeStep(s, 2.0), "time not increasing (1.000000 s after 2.000000 s)");

  // A refused first step leaves the estimator unstarted.
  ge::AmlPoseEstimator est;
  std::string why;
  bad = s;
  bad.range_m = 0.0;
  EXPECT_FALSE(est.update(bad, &why));
  EXPECT_EQ(why, "range not positive (0.000000 m)");
  EXPECT_EQ(est.numRanges(), 0);
  EXPECT_TRUE(est.update(s, &why));
  EXPECT_EQ(why, "");
  EXPECT_EQ(est.numRanges(), 1);
}
