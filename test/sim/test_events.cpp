// sim/events.hpp: StepEvents::empty is true only when no range, odometry or truth was produced;
// a range event's antennas default to the body origin (-1).
#include <gtest/gtest.h>

#include "sim/events.hpp"

using namespace glint::sim;

TEST(SimEvents, StepEventsEmptyOnlyWithNothing) {
  StepEvents e;
  EXPECT_TRUE(e.empty());
  e.ranges.push_back({});
  EXPECT_FALSE(e.empty());
  e = {};
  e.odometry.push_back({});
  EXPECT_FALSE(e.empty());
  e = {};
  e.truth.push_back({});  // a truth event with no agents still is an event
  EXPECT_FALSE(e.empty());
  e.truth.clear();
  EXPECT_TRUE(e.empty());
}

TEST(SimEvents, Defaults) {
  const RangeEvent r;
  EXPECT_EQ(r.tag_a, -1);
  EXPECT_EQ(r.tag_b, -1);
  EXPECT_FALSE(r.nlos);
  const OdometryEvent o;
  EXPECT_TRUE(o.vel_mps.isZero());
  const AgentTruth a;
  EXPECT_TRUE(a.position_m.isZero());
  EXPECT_EQ(a.frame_yaw_offset_rad, 0.0);
}
