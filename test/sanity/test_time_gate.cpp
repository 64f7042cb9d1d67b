// TimeGate: honest streams pass whole, a single wild time is refused without becoming the
// reference, a real jump is taken after reaccept_count consistent messages.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "sanity/time_gate.hpp"

using glint::sanity::TimeGate;
using glint::sanity::TimeGateParams;
using glint::sanity::TimeVerdict;

namespace {

// Messages every period_us from start_us for duration_us; returns how many were refused.
int64_t stream(TimeGate<int>& gate, int source, int64_t start_us, int64_t period_us, int64_t duration_us) {
  int64_t refused = 0;
  for (int64_t t = start_us; t < start_us + duration_us; t += period_us) refused += !gate.check(source, t).ok();
  return refused;
}

}  // namespace

// What the simulator sends: near 0 µs at the start, 10 Hz states, 50 Hz odometry, ranges at
// 250/s, for 120 s; and a source that falls silent for 20 s and comes back.
TEST(TimeGate, HonestStreamsPassWhole) {
  TimeGate<int> gate;
  EXPECT_EQ(stream(gate, 0, 0, 100000, 120'000'000), 0);
  EXPECT_EQ(stream(gate, 1, 0, 20000, 120'000'000), 0);
  EXPECT_EQ(stream(gate, 2, 5, 4000, 120'000'000), 0);
  EXPECT_EQ(stream(gate, 3, 0, 100000, 10'000'000), 0);
  EXPECT_EQ(stream(gate, 3, 30'000'000, 100000, 10'000'000), 0);
  // Slightly out of order (network reordering) is not the gate's business.
  EXPECT_TRUE(gate.check(0, 119'000'000).ok());
  EXPECT_EQ(gate.rejected(), 0);
  EXPECT_EQ(gate.rebased(), 0);
}

TEST(TimeGate, OneWildTimeIsRefusedAndNeverTheReference) {
  for (int64_t wild : {std::numeric_limits<int64_t>::max(), std::numeric_limits<int64_t>::min(), int64_t{1} << 60,
                       int64_t{-1}, int64_t{0}, int64_t{90'000'000}}) {
    TimeGate<int> gate;
    EXPECT_EQ(stream(gate, 0, 50'000'000, 20000, 1'000'000), 0);
    const auto c = gate.check(0, wild);
    EXPECT_EQ(c.verdict, TimeVerdict::kRejected) << wild;
    EXPECT_STRNE(c.reason, "");
    EXPECT_EQ(stream(gate, 0, 51'000'000, 20000, 1'000'000), 0) << wild;
    EXPECT_EQ(gate.rejected(), 1);
  }
}

// A restart: the time goes back to 0 and continues; the 5th message re-bases the source.
TEST(TimeGate, RestartedSourceIsReacceptedAfterFiveMessages) {
  TimeGate<int> gate;
  stream(gate, 0, 0, 20000, 60'000'000);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(gate.check(0, k * 20000).verdict, TimeVerdict::kRejected) << k;
  EXPECT_EQ(gate.check(0, 4 * 20000).verdict, TimeVerdict::kRebased);
  EXPECT_EQ(stream(gate, 0, 100000, 20000, 5'000'000), 0);
  EXPECT_EQ(gate.rejected(), 4);
  EXPECT_EQ(gate.rebased(), 1);
}

// Wild times that disagree with each other never add up to a re-base.
TEST(TimeGate, InconsistentWildTimesNeverRebase) {
  TimeGate<int> gate;
  stream(gate, 0, 0, 20000, 1'000'000);
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(gate.check(0, (k % 2 ? 1 : -1) * int64_t{1000'000'000} * (k + 1)).ok());
  EXPECT_EQ(gate.rebased(), 0);
  EXPECT_EQ(stream(gate, 0, 1'000'000, 20000, 1'000'000), 0);
}

TEST(TimeGate, SourcesAreIndependent) {
  TimeGate<std::string> gate;
  EXPECT_TRUE(gate.check("ODOM_0/0", 10'000'000).ok());
  EXPECT_TRUE(gate.check("UWB_RANGE/-1", 900'000'000).ok());  // another source, its own clock
  EXPECT_FALSE(gate.check("ODOM_0/0", 900'000'000).ok());
}

// The wall-clock check is off by default (simulated time is not wall time) and applies only
// when asked for.
TEST(TimeGate, WallClockCheckIsOptional) {
  const int64_t wall = glint::sanity::wallClockUs();
  TimeGate<int> off;
  EXPECT_TRUE(off.check(0, 1000, wall).ok());
  TimeGateParams p;
  p.max_wall_skew_us = 5'000'000;
  TimeGate<int> on(p);
  EXPECT_FALSE(on.check(0, 1000, wall).ok());
  EXPECT_TRUE(on.check(0, wall + 1'000'000, wall).ok());
  EXPECT_FALSE(on.check(0, wall + 10'000'000, wall).ok());
  // Consistent but off the wall clock: never re-based.
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(on.check(0, 1000 + k * 20000, wall).ok());
}

TEST(TimeGate, SecondsForTheCsvTools) {
  TimeGate<int> gate;
  EXPECT_TRUE(gate.checkSeconds(0, 0.0).ok());
  EXPECT_TRUE(gate.checkSeconds(0, 0.1).ok());
  EXPECT_FALSE(gate.checkSeconds(0, 1e300).ok());
  EXPECT_FALSE(gate.checkSeconds(0, std::numeric_limits<double>::quiet_NaN()).ok());
  EXPECT_FALSE(gate.checkSeconds(0, 1e9).ok());
  EXPECT_TRUE(gate.checkSeconds(0, 0.2).ok());
}
