// sanity/bounds.hpp: Bound::holds is closed, refuses NaN and +-inf; the utime bound is
// 2100-01-01T00:00:00Z and leaves room for sums with periods; the id checks (aircraft 0..1023,
// a sender -1..1023).
#include <gtest/gtest.h>

#include <cstdint>
#include <ctime>
#include <limits>

#include "sanity/bounds.hpp"

using namespace glint::sanity;

TEST(Bounds, HoldsIsClosedAndFinite) {
  const Bound b{-2.0, 3.0};
  EXPECT_TRUE(b.holds(-2.0));
  EXPECT_TRUE(b.holds(3.0));
  EXPECT_TRUE(b.holds(0.0));
  EXPECT_FALSE(b.holds(std::nextafter(-2.0, -10.0)));
  EXPECT_FALSE(b.holds(std::nextafter(3.0, 10.0)));
  EXPECT_FALSE(b.holds(std::numeric_limits<double>::quiet_NaN()));
  const Bound all{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  EXPECT_FALSE(all.holds(std::numeric_limits<double>::infinity()));  // finite first
  EXPECT_FALSE(all.holds(-std::numeric_limits<double>::infinity()));
  EXPECT_TRUE(all.holds(std::numeric_limits<double>::max()));
}

TEST(Bounds, TableValuesAreTheDocumentedOnes) {
  using namespace bounds;
  EXPECT_TRUE(kSpeedMps.holds(50.0));
  EXPECT_FALSE(kSpeedMps.holds(50.000001));
  EXPECT_FALSE(kSpeedMps.holds(1e20));
  EXPECT_FALSE(kPositionM.holds(1.7e308));
  EXPECT_TRUE(kHeightM.holds(-10.0));
  EXPECT_FALSE(kHeightM.holds(-10.5));
  EXPECT_TRUE(kTiltRad.holds(M_PI));    // |tilt| <= pi passes with its margin
  EXPECT_TRUE(kTiltRad.holds(-M_PI));
  EXPECT_FALSE(kTiltRad.holds(3.3));
  EXPECT_TRUE(kRangeM.holds(0.0));      // the bound is closed; callers add > 0
  EXPECT_FALSE(kRangeM.holds(-1e-9));
  EXPECT_TRUE(kTagOffsetM.holds(5.0));
  EXPECT_FALSE(kTagOffsetM.holds(-5.01));
  EXPECT_FALSE(kPixel.holds(1e5 + 1));
  EXPECT_EQ(kMaxAgents, kAgentIdMax + 1);  // every id 0..kAgentIdMax fits a formation
}

TEST(Bounds, UtimeMaxIsYear2100AndSumsStayFarFromOverflow) {
  std::tm tm{};
  tm.tm_year = 2100 - 1900;
  tm.tm_mon = 0;
  tm.tm_mday = 1;
  const int64_t s = static_cast<int64_t>(timegm(&tm));
  EXPECT_EQ(bounds::kUtimeMaxUs, s * 1'000'000);
  EXPECT_EQ(s, 4'102'444'800);
  // A time plus a skew, or a difference of two times, cannot overflow int64.
  EXPECT_LT(bounds::kUtimeMaxUs, std::numeric_limits<int64_t>::max() / 1000);
  EXPECT_GT(bounds::kUtimeMaxUs + bounds::kRangeInStateSkewUs, bounds::kUtimeMaxUs);
}

TEST(Bounds, UtimeHolds) {
  EXPECT_TRUE(utimeHolds(0));
  EXPECT_TRUE(utimeHolds(bounds::kUtimeMaxUs));
  EXPECT_FALSE(utimeHolds(-1));
  EXPECT_FALSE(utimeHolds(bounds::kUtimeMaxUs + 1));
  EXPECT_FALSE(utimeHolds(std::numeric_limits<int64_t>::min()));
  EXPECT_FALSE(utimeHolds(std::numeric_limits<int64_t>::max()));
}

TEST(Bounds, AgentAndSenderIds) {
  EXPECT_TRUE(agentIdHolds(0));
  EXPECT_TRUE(agentIdHolds(1023));
  EXPECT_FALSE(agentIdHolds(-1));
  EXPECT_FALSE(agentIdHolds(1024));
  EXPECT_FALSE(agentIdHolds(std::numeric_limits<int>::min()));
  EXPECT_TRUE(senderIdHolds(-1));  // swarm-wide (the simulator)
  EXPECT_TRUE(senderIdHolds(1023));
  EXPECT_FALSE(senderIdHolds(-2));
  EXPECT_FALSE(senderIdHolds(1024));
  EXPECT_FALSE(senderIdHolds(std::numeric_limits<int>::max()));
}
