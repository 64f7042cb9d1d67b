// The UWB height's variance from the range-finder heights (estimator/sources/uwb_height.hpp):
// against a pose whose z error is known, on constructed heights.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

#include "estimator/sources/uwb_consistency.hpp"
#include "estimator/sources/uwb_height.hpp"

using namespace glint::estimator;

namespace {

// Observer 0 and neighbour 1 climbing at 0.3 / 0.5 m/s, heights broadcast at 10 Hz with 2 cm of
// noise; a pose every 0.1 s, 50 ms after the broadcasts, its z error Gaussian with sigma_z.
// Returns the z variance the check settles to and the last checked covariance.
double settledVariance(double sigma_z_m, Eigen::Matrix4d* last, int poses = 600) {
  UwbHeightCheck check;
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 0.04;
  cov(0, 2) = cov(2, 0) = 0.01;  // a correlation to keep
  for (int k = 0; k < poses; ++k) {
    const int64_t t_us = 1'000'000 + k * 100'000;
    const double t_s = t_us * 1e-6;
    const double h0 = 2.0 + 0.3 * t_s, h1 = 5.0 + 0.5 * t_s;
    check.addHeight(0, t_us, h0 + 0.02 * n01(rng), 0.3);
    check.addHeight(1, t_us, h1 + 0.02 * n01(rng), 0.5);
    const double z_true = (5.0 + 0.5 * (t_s + 0.05)) - (2.0 + 0.3 * (t_s + 0.05));
    *last = check.check(0, 1, t_us + 50'000, z_true + sigma_z_m * n01(rng), cov);
  }
  return check.zVariance(0, 1);
}

}  // namespace

TEST(UwbHeight, VarianceFollowsThePoseHeightError) {
  // r = e_z - (n_1 - n_0): E[r^2] = sigma_z^2 + 2 (0.02)^2, less both range finders' noise
  // measured from their consecutive heights (2 (0.02)^2 too): sigma_z^2.
  for (const double sigma_z : {0.01, 0.05, 0.2}) {
    Eigen::Matrix4d last;
    const double var = settledVariance(sigma_z, &last);
    if (sigma_z == 0.01) {
      // 1e-4 beside the 8e-4 of noise subtracted: only bounded (the 1 cm floor, at most 3e-4).
      EXPECT_GE(var, 1e-4);
      EXPECT_LE(var, 3e-4);
      continue;
    }
    const double expected = sigma_z * sigma_z;
    EXPECT_NEAR(var, expected, 0.35 * expected) << "sigma_z " << sigma_z;
    // The solver's z variance (0.04) is larger than the 5 cm case: kept; below the 20 cm one: replaced.
    EXPECT_NEAR(last(2, 2), std::max(0.04, var), 1e-12);
    // The correlation coefficient and the other axes stay.
    EXPECT_NEAR(last(0, 2) / std::sqrt(last(0, 0) * last(2, 2)), 0.01 / 0.04, 1e-12);
    EXPECT_NEAR(last(0, 0), 0.04, 1e-12);
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(last).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(UwbHeight, FloorUntilHeightsOfBothAgentsAndEnoughResiduals) {
  UwbHeightCheck check;
  const Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 1e-4;
  // No heights: the 10 cm floor.
  EXPECT_NEAR(check.check(0, 1, 1'000'000, 3.0, cov)(2, 2), 0.01, 1e-12);
  // The neighbour's height only: still the floor, nothing counted.
  check.addHeight(1, 1'000'000, 5.0, 0.0);
  EXPECT_NEAR(check.check(0, 1, 1'050'000, 3.0, cov)(2, 2), 0.01, 1e-12);
  // Both, but too old (0.6 s > 0.5 s): not used.
  check.addHeight(0, 1'000'000, 2.0, 0.0);
  EXPECT_NEAR(check.check(0, 1, 1'600'000, 3.0, cov)(2, 2), 0.01, 1e-12);
  // Nine fresh residuals of exactly 0: the floor still; the tenth switches to the 1 cm minimum.
  for (int k = 0; k < 9; ++k) {
    const int64_t t = 2'000'000 + k * 100'000;
    check.addHeight(0, t, 2.0, 0.0);
    check.addHeight(1, t, 5.0, 0.0);
    EXPECT_NEAR(check.check(0, 1, t, 3.0, cov)(2, 2), 0.01, 1e-12);
  }
  check.addHeight(0, 3'000'000, 2.0, 0.0);
  check.addHeight(1, 3'000'000, 5.0, 0.0);
  EXPECT_NEAR(check.check(0, 1, 3'000'000, 3.0, cov)(2, 2), 1e-4, 1e-12);
  check.forget(1);
  EXPECT_NEAR(check.zVariance(0, 1), 0.01, 1e-12);
}

TEST(UwbHeight, HostileHeightsAreSkipped) {
  UwbHeightCheck check;
  const Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 1e-4;
  for (int k = 0; k < 20; ++k) {
    const int64_t t = 1'000'000 + k * 100'000;
    check.addHeight(0, t, 2.0, 0.0);
    check.addHeight(1, t, 5.0, 0.0);
    // Hostile samples between the good ones: not finite, out of order, absurd vertical speed.
    check.addHeight(1, t - 50'000, 500.0, 0.0);
    check.addHeight(0, t + 1, std::nan(""), 0.0);
    check.addHeight(0, t + 2, 2.0, std::numeric_limits<double>::infinity());
    check.check(0, 1, t + 10'000, 3.0 + (k % 2 ? 0.03 : -0.03), cov);
  }
  // Residuals of +-3 cm: variance 9e-4, no trace of the bad samples.
  EXPECT_NEAR(check.zVariance(0, 1), 9e-4, 1e-9);
  // A residual beyond 20 m (a wrong pose or height) is not counted either.
  check.addHeight(0, 4'000'000, 2.0, 0.0);
  check.addHeight(1, 4'000'000, 5.0, 0.0);
  check.check(0, 1, 4'000'000, 300.0, cov);
  EXPECT_NEAR(check.zVariance(0, 1), 9e-4, 1e-9);
  // A non-finite pose height leaves the covariance as it is.
  EXPECT_NEAR(check.check(0, 1, 4'100'000, std::nan(""), cov)(2, 2), 1e-4, 1e-12);
}

TEST(UwbHeight, ConsistencyUsesItWithTheObserverId) {
  UwbConsistency with(UwbConsistencyParams{}, 0), without;
  const Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 1e-4;
  for (int k = 0; k < 20; ++k) {
    const int64_t t = 1'000'000 + k * 100'000;
    with.addHeight(0, t, 2.0, 0.0);
    with.addHeight(1, t, 5.0, 0.0);
    without.addHeight(0, t, 2.0, 0.0);
    without.addHeight(1, t, 5.0, 0.0);
    const Eigen::Vector3d p(10.0, 0.0, 3.0 + (k % 2 ? 0.04 : -0.04));
    EXPECT_NEAR(without.check(1, t, p, cov, std::nullopt)(2, 2), 0.01, 1e-12);  // the floor
    const double z_var = with.check(1, t, p, cov, std::nullopt)(2, 2);
    if (k >= 9) {
      EXPECT_NEAR(z_var, 16e-4, 1e-9);
    }
  }
}
