// agents/camera_source.hpp: OdometryHistory, the height and attitude at an exposure -- linear
// between the samples around it (hand-computed), the nearest one beyond them, none further than
// max_age_s; other aircraft's odometry ignored, non-finite and out-of-order samples refused; the
// history bounded to its last 64 samples.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "agents/camera_source.hpp"

using glint::agents::OdometryHistory;

namespace {
glint::odometry_t odom(int64_t utime, int id, double h, double roll = 0.0, double pitch = 0.0) {
  glint::odometry_t o{};
  o.utime = utime;
  o.sender_id = id;
  o.height_m = h;
  o.roll_rad = roll;
  o.pitch_rad = pitch;
  return o;
}
}  // namespace

TEST(OdometryHistory, InterpolatesBetweenTheSamplesAround) {
  OdometryHistory h(2);
  EXPECT_EQ(h.add(odom(1'000'000, 2, 1.0, 0.1, -0.2)), "");
  EXPECT_EQ(h.add(odom(1'020'000, 2, 2.0, 0.3, 0.2)), "");
  auto a = h.at(1'005'000);  // a quarter of the way
  ASSERT_TRUE(a.has_value());
  EXPECT_DOUBLE_EQ(a->height_m, 1.25);
  EXPECT_DOUBLE_EQ(a->roll_rad, 0.15);
  EXPECT_DOUBLE_EQ(a->pitch_rad, -0.1);
  a = h.at(1'000'000);  // exactly on a sample
  EXPECT_DOUBLE_EQ(a->height_m, 1.0);
  a = h.at(1'020'000);
  EXPECT_DOUBLE_EQ(a->height_m, 2.0);
  EXPECT_DOUBLE_EQ(a->pitch_rad, 0.2);
}

TEST(OdometryHistory, NearestBeyondTheSamplesWithinMaxAge) {
  OdometryHistory h(0, 0.2);
  h.add(odom(1'000'000, 0, 1.0));
  h.add(odom(1'100'000, 0, 3.0));
  EXPECT_DOUBLE_EQ(h.at(900'000)->height_m, 1.0);    // before: the first
  EXPECT_DOUBLE_EQ(h.at(800'000)->height_m, 1.0);    // 0.2 s before: still
  EXPECT_FALSE(h.at(799'999).has_value());           // further
  EXPECT_DOUBLE_EQ(h.at(1'250'000)->height_m, 3.0);  // after: the last, not extrapolated
  EXPECT_DOUBLE_EQ(h.at(1'300'000)->height_m, 3.0);
  EXPECT_FALSE(h.at(1'300'001).has_value());
  OdometryHistory empty(0);
  EXPECT_FALSE(empty.at(0).has_value());
}

TEST(OdometryHistory, RefusesAndIgnores) {
  OdometryHistory h(1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.add(odom(1'000'000, 2, 5.0)), "");  // another aircraft's: ignored quietly
  EXPECT_FALSE(h.at(1'000'000).has_value());
  EXPECT_EQ(h.add(odom(1'000'000, 1, nan)), "odometry height/attitude not finite");
  EXPECT_EQ(h.add(odom(1'000'000, 1, 1.0, std::numeric_limits<double>::infinity())),
            "odometry height/attitude not finite");
  EXPECT_EQ(h.add(odom(1'000'000, 1, 1.0, 0.0, nan)), "odometry height/attitude not finite");
  EXPECT_EQ(h.add(odom(1'000'000, 1, 1.0)), "");
  EXPECT_EQ(h.add(odom(1'000'000, 1, 2.0)), "odometry out of order");  // same time
  EXPECT_EQ(h.add(odom(999'999, 1, 2.0)), "odometry out of order");
  EXPECT_DOUBLE_EQ(h.at(1'000'000)->height_m, 1.0);
}

TEST(OdometryHistory, KeepsTheLast64Samples) {
  OdometryHistory h(0, 10.0);
  for (int k = 0; k < 100; ++k) h.add(odom(1'000'000 + k * 20'000, 0, k));
  // Samples 36..99 remain: an exposure at sample 10's time gets the oldest kept one (36).
  EXPECT_DOUBLE_EQ(h.at(1'000'000 + 10 * 20'000)->height_m, 36.0);
  EXPECT_DOUBLE_EQ(h.at(1'000'000 + 50 * 20'000 + 10'000)->height_m, 50.5);
}

// An exposure has no attitude only when it is further than max_age_s from every sample: one just
// before the sample that ends a gap in the odometry has one (the age was once measured from the
// sample before it alone).
TEST(OdometryHistory, ExposureNearTheNextSampleAfterAGap) {
  OdometryHistory h(0, 0.2);
  h.add(odom(1'000'000, 0, 1.0));
  h.add(odom(2'000'000, 0, 2.0));
  const auto a = h.at(1'900'000);  // 0.1 s before the second sample
  ASSERT_TRUE(a.has_value());
  EXPECT_NEAR(a->height_m, 1.9, 1e-12);
}
