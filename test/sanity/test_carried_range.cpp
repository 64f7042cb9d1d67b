// The compact range an agent state carries: what goes out comes back to the millimetre with its
// exact time, and what the compact fields cannot hold is refused on the way out, not wrapped.
#include <gtest/gtest.h>

#include <glint/agent_state_t.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "sanity/carried_range.hpp"
#include "sanity/message_checks.hpp"

namespace gs = glint::sanity;

namespace {

glint::uwb_range_t range(int64_t utime, double range_m) {
  glint::uwb_range_t r{};
  r.utime = utime;
  r.sender_id = -1;
  r.initiator_id = 7;
  r.responder_id = 1023;
  r.range_m = range_m;
  r.initiator_tag = 3;
  r.responder_tag = -1;
  return r;
}

}  // namespace

TEST(CarriedRange, RoundTripKeepsTimeExactAndDistanceToHalfAMillimetre) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> dist_m(0.001, 1000.0);
  std::uniform_int_distribution<int64_t> age_us(-10'000'000, 10'000'000);
  const int64_t state_utime = 1'700'000'000'000'000;  // a wall-clock time: big offsets stay exact
  for (int k = 0; k < 10000; ++k) {
    const auto r = range(state_utime - age_us(rng), dist_m(rng));
    const auto c = gs::carry(r, state_utime);
    ASSERT_TRUE(c.has_value()) << r.range_m << " at " << r.utime;
    EXPECT_STREQ(gs::checkCarriedRange(*c, state_utime), "");
    const auto back = gs::uncarry(*c, state_utime, 7);
    EXPECT_EQ(back.utime, r.utime);
    EXPECT_LE(std::abs(back.range_m - r.range_m), 0.5e-3 + 1e-12);
    EXPECT_EQ(back.initiator_id, 7);
    EXPECT_EQ(back.responder_id, 1023);
    EXPECT_EQ(back.initiator_tag, 3);
    EXPECT_EQ(back.responder_tag, -1);
    EXPECT_EQ(back.sender_id, 7);
  }
}

TEST(CarriedRange, EdgesOfTheCompactFields) {
  const int64_t t = 5'000'000'000;
  // 10 s either side is carried; a microsecond beyond is not (the receiver would refuse it).
  EXPECT_TRUE(gs::carry(range(t - 10'000'000, 2.0), t).has_value());
  EXPECT_TRUE(gs::carry(range(t + 10'000'000, 2.0), t).has_value());
  EXPECT_FALSE(gs::carry(range(t - 10'000'001, 2.0), t).has_value());
  EXPECT_FALSE(gs::carry(range(t + 10'000'001, 2.0), t).has_value());
  // An hour away would wrap an int32 of microseconds: refused, not wrapped.
  EXPECT_FALSE(gs::carry(range(t - 3'600'000'000, 2.0), t).has_value());
  // Distances: 1000 m is the largest; below a millimetre rounds up to 1 mm, never to 0.
  EXPECT_EQ(gs::carry(range(t, 1000.0), t)->range_mm, 1'000'000);
  EXPECT_FALSE(gs::carry(range(t, 1000.001), t).has_value());
  EXPECT_EQ(gs::carry(range(t, 1e-4), t)->range_mm, 1);
  EXPECT_EQ(gs::carry(range(t, 2.0004999), t)->range_mm, 2000);
  EXPECT_EQ(gs::carry(range(t, 2.0005001), t)->range_mm, 2001);
  for (double bad : {0.0, -1.0, 1e300, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()})
    EXPECT_FALSE(gs::carry(range(t, bad), t).has_value()) << bad;
  auto r = range(t, 2.0);
  r.responder_id = 1024;
  EXPECT_FALSE(gs::carry(r, t).has_value());
  r = range(t, 2.0);
  r.initiator_tag = 1024;
  EXPECT_FALSE(gs::carry(r, t).has_value());
}

TEST(CarriedRange, ReceiptRefusesWhatNoSenderCouldCarry) {
  const int64_t t = 5'000'000'000;
  const glint::carried_range_t good = *gs::carry(range(t - 20'000, 3.0), t);
  auto c = good;
  c.range_mm = 0;
  EXPECT_STREQ(gs::checkCarriedRange(c, t), "carried range not in [1 mm, 1000 m]");
  c = good;
  c.age_us = std::numeric_limits<int32_t>::min();
  EXPECT_STREQ(gs::checkCarriedRange(c, t), "carried range time far from its agent state's");
  c = good;
  c.initiator_id = -1;
  EXPECT_STREQ(gs::checkCarriedRange(c, t), "carried range aircraft id out of bounds");
  c = good;
  c.age_us = 20'000;  // 20 ms after a state stamped 10 ms into its clock: before its epoch
  EXPECT_STREQ(gs::checkCarriedRange(c, 10'000), "carried range time out of bounds");
}

// What the compact layout saves: a state with ten ranges, encoded.
TEST(CarriedRange, AStateWithTenRangesIsUnder250Bytes) {
  glint::agent_state_t s{};
  s.utime = 5'000'000'000;
  s.sender_id = 7;
  for (int k = 0; k < 10; ++k) s.ranges.push_back(*gs::carry(range(s.utime - 10'000 * k, 2.0 + k), s.utime));
  s.num_ranges = 10;
  // 8 fingerprint + 8 + 4 + 6 floats + 4 + 10 x 16 + 4 (no tags): 212 bytes.
  EXPECT_EQ(s.getEncodedSize(), 212);
}
