// estimator/sources/range_source.cpp: the median of each neighbour's own ranges over the window
// against a brute-force oracle (sort, upper middle) on random ranges and times; the window edge
// (exactly window_s old is kept, a microsecond more is not); either end of a range naming the
// observer; the gate (NaN, inf, zero, negative counted as rejected; self-ranges and others' pairs
// ignored); the status before any update and after the window empties.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <vector>

#include "estimator/sources/range_source.hpp"

using namespace glint::estimator;

namespace {
AgentStateSample own(int self, int64_t utime, std::vector<RangeSample> ranges) {
  AgentStateSample s;
  s.id = self;
  s.utime = utime;
  s.ranges = std::move(ranges);
  return s;
}
}  // namespace

TEST(RangeSourceOwn, MedianMatchesBruteForceOnRandomRanges) {
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> nb(1, 4);
  std::uniform_real_distribution<double> range(0.5, 20.0);
  const int self = 0;
  RangeSource src(self, RangeSourceParams{0.5});
  std::vector<RangeSample> all;  // what the oracle keeps
  for (int step = 1; step <= 80; ++step) {
    const int64_t now = step * 100000;
    std::vector<RangeSample> rs;
    for (int k = 0; k < static_cast<int>(rng() % 6); ++k) {
      RangeSample r;
      r.utime = now - static_cast<int64_t>(rng() % 100000);
      const int other = nb(rng);
      if (rng() % 2) r.id_a = self, r.id_b = other;
      else r.id_a = other, r.id_b = self;
      r.range_m = range(rng);
      rs.push_back(r);
      all.push_back(r);
    }
    src.addOwnState(own(self, now, rs));
    const auto out = src.update(now);
    // Oracle: per neighbour the ranges within 0.5 s of now, sorted, element n/2; newest time.
    std::map<int, std::vector<std::pair<int64_t, double>>> window;
    for (const auto& r : all)
      if (now - r.utime <= 500000) window[r.id_a == self ? r.id_b : r.id_a].emplace_back(r.utime, r.range_m);
    ASSERT_EQ(out.size(), window.size()) << step;
    for (auto& [id, v] : window) {
      std::vector<double> d;
      int64_t newest = std::numeric_limits<int64_t>::min();
      for (const auto& [u, m] : v) d.push_back(m), newest = std::max(newest, u);
      std::sort(d.begin(), d.end());
      ASSERT_EQ(out.count(id), 1u) << id;
      EXPECT_EQ(out.at(id).range_m, d[d.size() / 2]) << step << " " << id;
      EXPECT_EQ(out.at(id).utime, newest);
      const auto s = src.status(id);
      EXPECT_TRUE(s.valid);
      EXPECT_NEAR(s.age_s, (now - newest) * 1e-6, 1e-12);
    }
    if (HasFailure()) break;
  }
  EXPECT_EQ(src.rejected(), 0);
}

TEST(RangeSourceOwn, WindowEdgeIsInclusive) {
  RangeSource src(2, RangeSourceParams{0.3});
  src.addOwnState(own(2, 1000000, {{1000000, 2, 5, 4.0}}));
  auto out = src.update(1300000);  // exactly 0.3 s old: kept
  ASSERT_EQ(out.count(5), 1u);
  EXPECT_EQ(out.at(5).range_m, 4.0);
  out = src.update(1300001);  // one microsecond more: gone, for good
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(src.status(5).reason, SourceReason::kStale);
  EXPECT_FALSE(src.status(5).valid);
  out = src.update(1300000);  // going back does not bring it back: the window dropped it
  EXPECT_TRUE(out.empty());
}

TEST(RangeSourceOwn, GateAndWhoseRanges) {
  RangeSource src(3);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  src.addOwnState(own(3, 100000,
                      {{100000, 3, 1, nan},
                       {100000, 3, 1, inf},
                       {100000, 1, 3, 0.0},
                       {100000, 1, 3, -2.0},
                       {100000, 3, 3, 5.0},     // itself: ignored, not rejected
                       {100000, 1, 2, 6.0},     // not the observer's pair: ignored
                       {100000, 1, 3, 2.5},     // the observer as responder
                       {90000, 3, 7, 1e-3}}));  // tiny but positive: kept
  EXPECT_EQ(src.rejected(), 4);
  const auto out = src.update(100000);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.at(1).range_m, 2.5);
  EXPECT_EQ(out.at(7).range_m, 1e-3);
  EXPECT_EQ(out.count(3), 0u);
  EXPECT_EQ(out.count(2), 0u);
  EXPECT_EQ(src.status(2).reason, SourceReason::kNoData);
}

TEST(RangeSourceOwn, StatusBeforeAnyUpdate) {
  RangeSource src(0);
  src.addOwnState(own(0, 100000, {{100000, 0, 1, 3.0}}));
  // Ranges held but no update yet: not valid (the status is as of the last update).
  const auto s = src.status(1);
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.reason, SourceReason::kStale);
  EXPECT_EQ(src.status(9).reason, SourceReason::kNoData);
  src.update(100000);
  EXPECT_TRUE(src.status(1).valid);
  EXPECT_EQ(src.status(1).age_s, 0.0);
}

TEST(RangeSourceOwn, EvenCountTakesTheUpperMiddle) {
  RangeSource src(0, RangeSourceParams{1.0});
  src.addOwnState(own(0, 100000, {{10, 0, 1, 1.0}, {20, 0, 1, 4.0}, {30, 0, 1, 2.0}, {40, 0, 1, 3.0}}));
  EXPECT_EQ(src.update(100000).at(1).range_m, 3.0);  // sorted 1 2 3 4 -> index 2
}
