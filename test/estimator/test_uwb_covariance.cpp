// The consistent UWB covariance (estimator/sources/uwb_covariance.hpp): the solver's covariance
// scaled by the ranges of one correlation time, correlations kept, floors under the variances;
// the range rate counted over a sliding window of message time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "estimator/sources/uwb_covariance.hpp"

using glint::estimator::consistentUwbCovariance;
using glint::estimator::RangeRateCounter;
using glint::estimator::UwbCovarianceParams;

namespace {

Eigen::Matrix4d solverCovariance() {
  Eigen::Matrix4d c;
  c << 0.01, 0.005, 0.0002, 0.0001,  //
      0.005, 0.04, 0.0, 0.0003,      //
      0.0002, 0.0, 0.001, 0.0,       //
      0.0001, 0.0003, 0.0, 0.0001;
  return c;
}

}  // namespace

TEST(UwbCovariance, ScalesTheHorizontalAndHeadingBlockByTheRangesOfOneCorrelationTime) {
  // 50 ranges/s over tau_c = 2 s: k = 100; heights 10 Hz over tau_z = 0.1 s: k_z = 1.
  const Eigen::Matrix4d c = consistentUwbCovariance(solverCovariance(), 50.0);
  EXPECT_NEAR(c(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(c(1, 1), 4.0, 1e-12);
  EXPECT_NEAR(c(0, 1), 0.5, 1e-12);
  EXPECT_NEAR(c(3, 3), 0.01, 1e-12);
  EXPECT_NEAR(c(0, 3), 0.01, 1e-12);
  EXPECT_NEAR(c(0, 2), 0.002, 1e-12);          // sqrt(k) sqrt(k_z)
  EXPECT_NEAR(c(2, 2), 0.05 * 0.05, 1e-15);    // 0.001 floored at min_position_var_m2
  EXPECT_LT((c - c.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  // The correlation of x and y is the solver's.
  const Eigen::Matrix4d s = solverCovariance();
  EXPECT_NEAR(c(0, 1) / std::sqrt(c(0, 0) * c(1, 1)), s(0, 1) / std::sqrt(s(0, 0) * s(1, 1)), 1e-12);
}

TEST(UwbCovariance, AFewRangesLeaveItUnscaledAndABadRateCountsAsNone) {
  const Eigen::Matrix4d s = solverCovariance();
  for (double rate : {0.2, 0.0, -5.0, std::numeric_limits<double>::quiet_NaN(),
                      std::numeric_limits<double>::infinity()}) {
    const Eigen::Matrix4d c = consistentUwbCovariance(s, rate);
    EXPECT_NEAR(c(0, 0), 0.01, 1e-15) << rate;
    EXPECT_NEAR(c(0, 1), 0.005, 1e-15) << rate;
    EXPECT_NEAR(c(2, 2), 0.0025, 1e-15) << rate;  // the floor still holds
    EXPECT_NEAR(c(3, 3), 0.02 * 0.02, 1e-15) << rate;  // 0.0001 floored at min_yaw_var_rad2
  }
}

TEST(UwbCovariance, AnAsymmetricInputIsSymmetrised) {
  Eigen::Matrix4d s = solverCovariance();
  s(0, 1) = 0.004;
  s(1, 0) = 0.006;
  UwbCovarianceParams p;
  p.correlation_time_s = 1.0;
  const Eigen::Matrix4d c = consistentUwbCovariance(s, 4.0, p);  // k = 4
  EXPECT_NEAR(c(0, 1), 0.02, 1e-12);
  EXPECT_NEAR(c(1, 0), 0.02, 1e-12);
}

TEST(UwbCovariance, RangeRateOverTheSlidingWindow) {
  RangeRateCounter counter(5.0);
  for (int k = 0; k < 50; ++k) counter.add(3, k * 100000);  // 10 Hz from 0 to 4.9 s
  EXPECT_DOUBLE_EQ(counter.rateHz(3, 4900000), 10.0);
  EXPECT_DOUBLE_EQ(counter.rateHz(3, 7450000), 5.0);  // the 25 at 2.5..4.9 s are within 5 s
  EXPECT_DOUBLE_EQ(counter.rateHz(3, 20000000), 0.0);
  EXPECT_DOUBLE_EQ(counter.rateHz(4, 4900000), 0.0);  // never heard
  counter.add(3, 100000);                             // out of order: ignored
  EXPECT_DOUBLE_EQ(counter.rateHz(3, 4900000), 10.0);
  counter.add(3, 10000000);  // the older ones leave the window
  EXPECT_DOUBLE_EQ(counter.rateHz(3, 10000000), 0.2);
}
