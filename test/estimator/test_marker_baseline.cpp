// The UVDAR-like marker-spacing baseline.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

#include "estimator/marker_baseline.hpp"

namespace ge = glint::estimator;
using Eigen::Vector3d;

TEST(MarkerBaseline, RangeFromKnownSpacing) {
  for (double d : {2.0, 10.0, 30.0}) {
    // Two LEDs 0.35 m apart, broadside, centred on (d, 1, 0.5)/|.|*d.
    const Vector3d c = Vector3d(d, 1, 0.5).normalized() * d;
    const Vector3d side = Vector3d::UnitZ().cross(c).normalized();
    const auto e = ge::estimateFromMarkers({c + 0.175 * side, c - 0.175 * side});
    ASSERT_TRUE(e.valid && e.has_position) << e.reason;
    EXPECT_EQ(e.markers, 2);
    // Exact for the isosceles pair: s / (2 tan(phi/2)) is the distance to the pair's midpoint.
    EXPECT_NEAR(e.range_m, d, 1e-9 * d);
    EXPECT_NEAR((e.position_m - c).norm(), 0.0, 1e-6 * d);
    // Covariance: 20 % range std along the bearing with two markers, and the angle's error:
    // phi = 2 atan(0.175 / d), sigma_phi = sqrt(2) * 0.004 rad; relative sigma_phi / phi.
    const double phi = 2.0 * std::atan(0.175 / d), rel_angle = std::sqrt(2.0) * 0.004 / phi;
    EXPECT_NEAR(e.angle_rad, phi, 1e-9);
    EXPECT_NEAR(std::sqrt(e.bearing.dot(e.covariance_m2 * e.bearing)), d * std::hypot(0.2, rel_angle), 1e-9 * d);
    // About 1.6 % of the range per metre: 3 % at 2 m, 48 % at 30 m (the angle's error takes over).
    if (d == 2.0) {
      EXPECT_LT(rel_angle, 0.035);
    }
    if (d == 30.0) {
      EXPECT_GT(rel_angle, 0.45);
    }
    const Vector3d across = e.bearing.cross(Vector3d::UnitZ()).normalized();
    EXPECT_NEAR(std::sqrt(across.dot(e.covariance_m2 * across)), 0.004 * d, 1e-9 * d);
  }
}

TEST(MarkerBaseline, ThreeMarkersTighterAndOneMarkerBearingOnly) {
  const Vector3d c(10, 0, 0);
  const auto three = ge::estimateFromMarkers(
      {c + Vector3d(0, 0.175, 0), c - Vector3d(0, 0.175, 0), c + Vector3d(0, 0, 0.1)});
  ASSERT_TRUE(three.has_position);
  const double rel_angle = std::sqrt(2.0) * 0.004 / three.angle_rad;
  EXPECT_NEAR(std::sqrt(three.bearing.dot(three.covariance_m2 * three.bearing)),
              std::hypot(0.1, rel_angle) * three.range_m, 1e-9);
  const auto one = ge::estimateFromMarkers({Vector3d(3, 4, 0)});
  EXPECT_TRUE(one.valid);
  EXPECT_FALSE(one.has_position);
  EXPECT_TRUE(one.bearing.isApprox(Vector3d(0.6, 0.8, 0)));
  EXPECT_NE(one.reason.find("bearing only"), std::string::npos);
  // Two markers in the same direction (merged blobs): bearing only too.
  EXPECT_FALSE(ge::estimateFromMarkers({c, c}).has_position);
}

TEST(MarkerBaseline, RejectsBadInput) {
  EXPECT_FALSE(ge::estimateFromMarkers({}).valid);
  EXPECT_FALSE(ge::estimateFromMarkers({Vector3d(1, std::nan(""), 0), Vector3d(1, 0, 0)}).valid);
  EXPECT_FALSE(ge::estimateFromMarkers({Vector3d::Zero(), Vector3d(1, 0, 0)}).valid);
  EXPECT_FALSE(ge::estimateFromMarkers({Vector3d(1, 0, 0), Vector3d(-1, 0, 0)}).valid);
}
