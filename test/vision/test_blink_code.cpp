// Blink code sets: minimum cyclic Hamming distance, matching at any shift and with a dropped frame.
#include <gtest/gtest.h>

#include "vision/blink_code.hpp"

using namespace glint::vision;

namespace {

// Independent brute force: rotate and compare bit by bit.
int bruteCyclicDistance(const BlinkCode& a, const BlinkCode& b) {
  int best = 1000;
  const std::size_t p = a.size();
  for (std::size_t s = 0; s < p; ++s) {
    int d = 0;
    for (std::size_t i = 0; i < p; ++i) d += a[i] != b[(i + s) % p];
    best = std::min(best, d);
  }
  return best;
}

std::vector<std::int8_t> window(const BlinkCode& c, int shift) {
  std::vector<std::int8_t> w;
  for (auto b : rotateCode(c, shift)) w.push_back(static_cast<std::int8_t>(b));
  return w;
}

}  // namespace

TEST(BlinkCode, Basics) {
  const BlinkCode a{1, 1, 0, 0, 1, 0};
  EXPECT_EQ(rotateCode(a, 1), (BlinkCode{1, 0, 0, 1, 0, 1}));
  EXPECT_EQ(rotateCode(a, -1), (BlinkCode{0, 1, 1, 0, 0, 1}));
  EXPECT_EQ(hammingDistance(a, BlinkCode{1, 1, 0, 0, 1, 1}), 1);
  EXPECT_EQ(cyclicHammingDistance(a, rotateCode(a, 4)), 0);
  EXPECT_EQ(longestCyclicRun(BlinkCode{1, 0, 0, 1, 1, 1}, 1), 4);  // wraps around
  EXPECT_EQ(longestCyclicRun(BlinkCode{1, 0, 0, 1, 1, 1}, 0), 2);
  EXPECT_EQ(codeToString(a), "110010");
}

class GeneratedSet : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(GeneratedSet, MinimumDistanceAndMatching) {
  const auto [length, dmin] = GetParam();
  const CodeSet set = CodeSet::generate(length, dmin, 64, 3, 3);
  ASSERT_GE(set.size(), 2u);
  int measured = 1000;
  for (std::size_t i = 0; i < set.size(); ++i) {
    EXPECT_LE(longestCyclicRun(set.codes()[i], 0), 3);
    EXPECT_LE(longestCyclicRun(set.codes()[i], 1), 3);
    for (std::size_t j = i + 1; j < set.size(); ++j)
      measured = std::min(measured, bruteCyclicDistance(set.codes()[i], set.codes()[j]));
  }
  EXPECT_GE(measured, dmin);
  EXPECT_EQ(set.minDistance(), measured);
  std::printf("[codes] p=%d d>=%d: %zu codes (measured d=%d)\n", length, dmin, set.size(), measured);

  for (int id = 0; id < static_cast<int>(set.size()); ++id)
    for (int s = 0; s < length; ++s) {
      const auto w = window(set.code(id), s);
      const CodeMatch m = set.match(w);
      ASSERT_EQ(m.id, id) << "code " << codeToString(set.code(id)) << " shift " << s;
      EXPECT_EQ(m.mismatches, 0);
      // One dropped frame, at every position of the window.
      for (int e = 0; e < length; ++e) {
        auto we = w;
        we[static_cast<std::size_t>(e)] = kErasedBit;
        const CodeMatch me = set.match(we);
        EXPECT_EQ(me.id, id) << "code " << codeToString(set.code(id)) << " shift " << s << " erased " << e;
        EXPECT_EQ(me.erasures, 1);
      }
    }
}

INSTANTIATE_TEST_SUITE_P(Lengths, GeneratedSet,
                         ::testing::Values(std::tuple{6, 2}, std::tuple{8, 2}, std::tuple{8, 3},
                                           std::tuple{12, 3}));

TEST(BlinkCode, MatchUsesTheLastPeriodAndRejectsNoise) {
  const CodeSet set = CodeSet::generate(8, 2, 16, 3, 3);
  // A longer history: only the last 8 bits count.
  auto w = window(set.code(1), 3);
  w.insert(w.begin(), {1, 1, 0});
  EXPECT_EQ(set.match(w).id, 1);
  // Too short.
  EXPECT_EQ(set.match(std::vector<std::int8_t>(7, 1)).id, -1);
  // A static light never matches.
  EXPECT_EQ(set.match(std::vector<std::int8_t>(8, 1)).id, -1);
  // Two erasures exceed the default budget.
  auto w2 = window(set.code(0), 0);
  w2[0] = w2[4] = kErasedBit;
  EXPECT_EQ(set.match(w2).id, -1);
}

TEST(BlinkCode, ConstructorChecksTheSet) {
  const BlinkCode a{1, 1, 0, 1, 0, 0};
  EXPECT_THROW(CodeSet({a, rotateCode(a, 2)}, 1), std::invalid_argument);  // rotation: distance 0
  EXPECT_THROW(CodeSet({a, BlinkCode{1, 1, 0, 1}}, 1), std::invalid_argument);
  EXPECT_THROW(CodeSet({BlinkCode{1, 1, 1, 1}}, 1), std::invalid_argument);  // never blinks
  const CodeSet ok({a, BlinkCode{1, 0, 1, 0, 1, 0}}, 2);
  EXPECT_GE(ok.minDistance(), 2);
  EXPECT_EQ(ok.maxOneRun(), 2);
}
