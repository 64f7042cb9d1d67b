// MarkerBaselineSource (estimator/sources/marker_baseline_source.cpp) on exact marker bearings:
// two markers 0.35 m apart broadside at 5 m give 5 m, rotated into L_i; a period's estimate is
// the mean of its frames at their mean time with the last frame's covariance; the gates (one
// marker, markers too close for their error, a pair apart in elevation as a reflection taken for
// a marker is, a non-finite bearing) and the timeout, each with its status.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <vector>

#include "estimator/sources/marker_baseline_source.hpp"

namespace ge = glint::estimator;
using ge::SourceReason;

namespace {

constexpr double kSpacingM = 0.35;

// Two markers kSpacingM apart across the line of sight of a transmitter at (x, y, z), frame G.
std::vector<Eigen::Vector3d> broadside(const Eigen::Vector3d& p_m) {
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(p_m).normalized() * (0.5 * kSpacingM);
  return {p_m + across, p_m - across};
}

Eigen::Matrix3d yaw(double rad) { return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

ge::MarkerBaselineSourceParams params() {
  ge::MarkerBaselineSourceParams p;
  p.baseline.marker_spacing_m = kSpacingM;
  return p;
}

}  // namespace

TEST(MarkerBaselineSource, BroadsideMarkersGiveTheDistanceInTheObserversFrame) {
  ge::MarkerBaselineSource src(params());
  EXPECT_EQ(src.status(3, 0).reason, SourceReason::kNoData);
  const Eigen::Matrix3d R_LG = yaw(M_PI / 2);  // G's x is L_i's y
  src.update(3, 1'000'000, broadside(Eigen::Vector3d(5, 0, 0)), R_LG);
  const ge::SourceStatus st = src.status(3, 1'100'000);
  EXPECT_TRUE(st.valid);
  EXPECT_EQ(st.reason, SourceReason::kOk);
  EXPECT_FALSE(st.gated);
  EXPECT_NEAR(st.age_s, 0.1, 1e-12);
  const auto e = src.takePeriod(3, 1'100'000);
  ASSERT_TRUE(e.has_value());
  EXPECT_LT((e->p_m - Eigen::Vector3d(0, 5, 0)).norm(), 1e-9);
  EXPECT_EQ(e->utime, 1'000'000);
  EXPECT_EQ(e->frames, 1);
  EXPECT_NEAR(e->age_s, 0.1, 1e-12);
  // Covariance: along the line of sight (L_i's y) 20 % of the range with two markers and the
  // angle's error sigma_phi / phi; across it the bearing's 0.004 rad.
  const double phi = 2.0 * std::atan(0.5 * kSpacingM / 5.0);
  const double sr = 5.0 * std::hypot(0.20, std::sqrt(2.0) * 0.004 / phi);
  EXPECT_NEAR(e->cov_m2(1, 1), sr * sr, 1e-9);
  EXPECT_NEAR(e->cov_m2(0, 0), std::pow(0.004 * 5.0, 2), 1e-12);
  EXPECT_NEAR(e->cov_m2(2, 2), std::pow(0.004 * 5.0, 2), 1e-12);
  EXPECT_NEAR(e->cov_m2(0, 1), 0.0, 1e-12);
  // The period is over: nothing until the next frame.
  EXPECT_FALSE(src.takePeriod(3, 1'100'000).has_value());
  EXPECT_EQ(src.status(3, 1'100'000).reason, SourceReason::kNoEstimate);
  EXPECT_FALSE(src.takePeriod(4, 1'100'000).has_value());  // never seen
}

TEST(MarkerBaselineSource, APeriodIsTheMeanOfItsFramesAtTheirMeanTime) {
  ge::MarkerBaselineSource src(params());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  src.update(1, 2'000'000, broadside(Eigen::Vector3d(4, 0, 0)), I);
  src.update(1, 2'100'000, broadside(Eigen::Vector3d(6, 0, 0)), I);
  // Three markers in the last frame (the third between the two): 10 % of the range.
  std::vector<Eigen::Vector3d> three = broadside(Eigen::Vector3d(8, 0, 0));
  three.push_back(Eigen::Vector3d(8, 0, 0));
  src.update(1, 2'250'000, three, I);
  const auto e = src.takePeriod(1, 2'300'000);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->frames, 3);
  EXPECT_LT((e->p_m - Eigen::Vector3d(6, 0, 0)).norm(), 1e-9);  // (4 + 6 + 8) / 3
  EXPECT_EQ(e->utime, 2'116'667);  // mean of the frame times, rounded
  EXPECT_NEAR(e->age_s, 0.05, 1e-12);
  const double phi = 2.0 * std::atan(0.5 * kSpacingM / 8.0);
  const double sr = 8.0 * std::hypot(0.10, std::sqrt(2.0) * 0.004 / phi);
  EXPECT_NEAR(e->cov_m2(0, 0), sr * sr, 1e-9);  // the last frame's, not divided by three
}

TEST(MarkerBaselineSource, GatesSayBearingOnlyOrRejected) {
  ge::MarkerBaselineSource src(params());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const auto expectGated = [&](int id, SourceReason reason, const char* what) {
    const ge::SourceStatus st = src.status(id, 10'000'000);
    EXPECT_FALSE(st.valid) << what;
    EXPECT_TRUE(st.gated) << what;
    EXPECT_EQ(st.reason, reason) << what;
    EXPECT_FALSE(src.takePeriod(id, 10'000'000).has_value()) << what;
  };
  src.update(1, 10'000'000, {Eigen::Vector3d(5, 0, 0)}, I);
  expectGated(1, SourceReason::kBearingOnly, "one marker");
  // 40 m: the markers' 8.7 mrad is below two of its 5.7 mrad errors.
  src.update(2, 10'000'000, broadside(Eigen::Vector3d(40, 0, 0)), I);
  expectGated(2, SourceReason::kBearingOnly, "markers too close for their error");
  // 30 m still measures the spacing.
  src.update(7, 10'000'000, broadside(Eigen::Vector3d(30, 0, 0)), I);
  EXPECT_EQ(src.status(7, 10'000'000).reason, SourceReason::kOk);
  // A reflection 2 h below the transmitter at 20 m taken for a third marker: the farthest pair
  // is apart in elevation, not along the arms.
  std::vector<Eigen::Vector3d> with_reflection = broadside(Eigen::Vector3d(20, 0, 0));
  with_reflection.push_back(Eigen::Vector3d(20, 0, -2.5));
  src.update(3, 10'000'000, with_reflection, I);
  expectGated(3, SourceReason::kBearingOnly, "a reflection among the markers");
  // Two markers one above the other: the same.
  src.update(4, 10'000'000, {Eigen::Vector3d(5, 0, 0.175), Eigen::Vector3d(5, 0, -0.175)}, I);
  expectGated(4, SourceReason::kBearingOnly, "markers apart vertically");
  // A non-finite bearing: the frame is refused.
  src.update(5, 10'000'000, {Eigen::Vector3d(5, 0.175, 0), Eigen::Vector3d(std::nan(""), 0, 0)}, I);
  expectGated(5, SourceReason::kRejected, "a NaN bearing");
  // Bearings that cancel out (markers behind each other's opposite): refused too.
  src.update(6, 10'000'000, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0)}, I);
  expectGated(6, SourceReason::kRejected, "opposite bearings");
}

TEST(MarkerBaselineSource, AGatedFrameKeepsThePeriodsGoodOnesAndTheTimeoutDropsOldOnes) {
  ge::MarkerBaselineSource src(params());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  src.update(1, 1'000'000, broadside(Eigen::Vector3d(5, 0, 0)), I);
  src.update(1, 1'050'000, {Eigen::Vector3d(5, 0, 0)}, I);  // one marker: gated, the period goes on
  ge::SourceStatus st = src.status(1, 1'100'000);
  EXPECT_TRUE(st.valid);
  EXPECT_TRUE(st.gated);  // the latest frame was gated
  EXPECT_NEAR(st.age_s, 0.1, 1e-12);
  auto e = src.takePeriod(1, 1'100'000);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->frames, 1);
  EXPECT_EQ(e->utime, 1'000'000);

  // The newest frame 0.5 s old is still taken; a microsecond more and it is too old.
  src.update(1, 2'000'000, broadside(Eigen::Vector3d(5, 0, 0)), I);
  EXPECT_EQ(src.status(1, 2'500'000).reason, SourceReason::kOk);
  EXPECT_EQ(src.status(1, 2'500'001).reason, SourceReason::kStale);
  EXPECT_FALSE(src.status(1, 2'500'001).valid);
  EXPECT_TRUE(src.takePeriod(1, 2'500'000).has_value());
  src.update(1, 3'000'000, broadside(Eigen::Vector3d(5, 0, 0)), I);
  EXPECT_FALSE(src.takePeriod(1, 3'500'001).has_value());
  EXPECT_FALSE(src.takePeriod(1, 3'500'002).has_value());  // and the stale frames are gone
}
