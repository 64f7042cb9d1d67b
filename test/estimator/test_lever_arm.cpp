// Antennas off the body origin (estimator/lever_arm.hpp): a lever arm in the own frame, and the
// heading between two broadcasts the short way round.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/lever_arm.hpp"

using glint::estimator::headingAt;
using glint::estimator::leverArmInOwnFrame;

TEST(LeverArm, RotatesAboutTheVerticalOnly) {
  const Eigen::Vector3d l(0.2, 0.0, 0.1);
  EXPECT_TRUE(leverArmInOwnFrame(l, 0.0).isApprox(l, 1e-15));
  EXPECT_TRUE(leverArmInOwnFrame(l, M_PI / 2).isApprox(Eigen::Vector3d(0.0, 0.2, 0.1), 1e-12));
  const Eigen::Vector3d r = leverArmInOwnFrame(Eigen::Vector3d(0.3, -0.4, 0.0), 1.0);
  EXPECT_NEAR(r.x(), 0.3 * std::cos(1.0) + 0.4 * std::sin(1.0), 1e-15);
  EXPECT_NEAR(r.y(), 0.3 * std::sin(1.0) - 0.4 * std::cos(1.0), 1e-15);
  EXPECT_NEAR(r.norm(), 0.5, 1e-15);
}

TEST(LeverArm, HeadingBetweenBroadcastsTakesTheShortWayRound) {
  EXPECT_NEAR(headingAt(0, 0.2, 1000000, 0.6, 250000), 0.3, 1e-15);
  // From 3.0 to -3.0 rad: 0.283 rad across ±pi, not 6 rad the long way.
  EXPECT_NEAR(headingAt(0, 3.0, 1000000, -3.0, 500000), 3.0 + 0.5 * (2 * M_PI - 6.0), 1e-12);
  EXPECT_NEAR(headingAt(0, -3.0, 1000000, 3.0, 500000), -3.0 - 0.5 * (2 * M_PI - 6.0), 1e-12);
}

TEST(LeverArm, HeadingIsClampedToTheInterval) {
  EXPECT_EQ(headingAt(1000, 0.2, 2000, 0.6, 500), 0.2);
  EXPECT_EQ(headingAt(1000, 0.2, 2000, 0.6, 1000), 0.2);
  EXPECT_EQ(headingAt(1000, 0.2, 2000, 0.6, 2000), 0.6);
  EXPECT_EQ(headingAt(1000, 0.2, 2000, 0.6, 9000), 0.6);
  EXPECT_EQ(headingAt(2000, 0.2, 2000, 0.6, 2000), 0.6);  // no interval: the later broadcast
}
