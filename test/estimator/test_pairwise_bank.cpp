// PairwiseBank: the observer's own ranges wait for both ends' velocity, are fed in time order,
// dropped when the neighbour's broadcasts stay away, and the estimate comes out body to body.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/pairwise_bank.hpp"

namespace ge = glint::estimator;

namespace {

ge::AgentStateSample still(int id, int64_t utime) {
  ge::AgentStateSample s;
  s.id = id;
  s.utime = utime;
  return s;
}

ge::RangeSample range(int64_t utime, int a, int b, double range_m) {
  ge::RangeSample r;
  r.utime = utime;
  r.id_a = a;
  r.id_b = b;
  r.range_m = range_m;
  return r;
}

}  // namespace

TEST(PairwiseBank, FreshnessIsTheNewestRangeOfAnyone) {
  ge::PairwiseBank bank(0, ge::EstimatorKind::kAml, {}, true);
  EXPECT_EQ(bank.newestRanged(2), -1);
  bank.noteRanged(2, 5000);
  bank.noteRanged(2, 3000);  // older: the newest stays
  EXPECT_EQ(bank.newestRanged(2), 5000);
  bank.forget(2);
  EXPECT_EQ(bank.newestRanged(2), -1);
}

TEST(PairwiseBank, RangesWaitForBothVelocitiesThenFeedInOrder) {
  ge::PairwiseBank bank(0, ge::EstimatorKind::kAml, {}, true);
  ge::VelocityHistory history(false);
  ge::RobustRangeCounts counts;
  std::vector<std::string> reasons;
  const int64_t stale_us = 2000000, history_us = 60000000;
  ASSERT_TRUE(bank.enqueue(1, range(1000000, 0, 1, 5.0)));
  ASSERT_TRUE(bank.enqueue(1, range(1100000, 0, 1, 5.0)));
  EXPECT_FALSE(bank.enqueue(1, range(1100000, 1, 0, 5.0)));  // not newer than the pair's newest
  ASSERT_EQ(bank.pairs().size(), 1u);
  // No own velocity yet: nothing is fed.
  bank.feed(history, 1100000, stale_us, history_us, &reasons, &counts);
  EXPECT_EQ(counts.pairwise_ranges, 0);
  ASSERT_TRUE(history.add(still(0, 1100000)));
  // The neighbour's broadcast is late, but not stale yet: still waiting.
  bank.feed(history, 1100000, stale_us, history_us, &reasons, &counts);
  EXPECT_EQ(counts.pairwise_ranges, 0);
  EXPECT_EQ(bank.pairs().at(1).queue.size(), 2u);
  ASSERT_TRUE(history.add(still(1, 1050000)));  // covers the first range only
  bank.feed(history, 1100000, stale_us, history_us, &reasons, &counts);
  EXPECT_EQ(counts.pairwise_ranges, 1);
  EXPECT_EQ(bank.lastRangeUtime(1), 1000000);
  EXPECT_EQ(bank.pairs().at(1).queue.size(), 1u);
  EXPECT_TRUE(reasons.empty());
  // The neighbour stays silent: once the range is more than stale_us behind, it is dropped.
  bank.feed(history, 1100000 + stale_us + 1, stale_us, history_us, &reasons, &counts);
  EXPECT_TRUE(bank.pairs().at(1).queue.empty());
  ASSERT_EQ(reasons.size(), 1u);
  EXPECT_EQ(reasons[0], "range dropped: no velocity from the neighbour");
  EXPECT_EQ(counts.pairwise_ranges, 1);
}

TEST(PairwiseBank, NeededFromIsTheOldestRangeAPairStillIntegratesFrom) {
  ge::PairwiseBank bank(0, ge::EstimatorKind::kEkf, {}, false);
  ge::VelocityHistory history(false);
  ge::RobustRangeCounts counts;
  std::vector<std::string> reasons;
  ASSERT_TRUE(history.add(still(0, 2000000)));
  ASSERT_TRUE(history.add(still(1, 2000000)));
  ASSERT_TRUE(bank.enqueue(1, range(1950000, 0, 1, 3.0)));
  bank.feed(history, 2000000, 2000000, 60000000, &reasons, &counts);
  ASSERT_EQ(bank.lastRangeUtime(1), 1950000);
  ASSERT_TRUE(bank.enqueue(2, range(1500000, 0, 2, 3.0)));  // queued: no velocity of 2 yet
  EXPECT_EQ(bank.neededFrom(1800000, 0), 1500000);           // the queued range
  bank.forget(2);
  EXPECT_EQ(bank.neededFrom(1800000, 0), 1800000);        // the last range is newer than asked
  EXPECT_EQ(bank.neededFrom(2000000, 0), 1950000);        // the pair's last range
  EXPECT_EQ(bank.neededFrom(2000000, 1960000), 2000000);  // too old to matter: the pair restarts
}

TEST(PairwiseBank, EstimateIsBodyToBody) {
  // A neighbour 4 m ahead, both still; the observer ranges it from an antenna 0.5 m ahead of its
  // body (lever arms on): the antenna-to-antenna vector moves back to the bodies.
  ge::PairwiseParams params;
  params.ekf_initial_p_m = Eigen::Vector3d(3.5, 0.0, 0.0);  // the antenna-to-antenna vector
  params.ekf_initial_sigma_p_m = 0.01;
  params.ekf_initial_sigma_yaw_rad = 0.01;
  ge::PairwiseBank bank(0, ge::EstimatorKind::kEkf, params, false);
  ge::VelocityHistory history(true);
  ge::RobustRangeCounts counts;
  std::vector<std::string> reasons;
  ge::AgentStateSample own = still(0, 1000000);
  own.tags_m[3] = Eigen::Vector3d(0.5, 0.0, 0.0);
  ASSERT_TRUE(history.add(own));
  ASSERT_TRUE(history.add(still(1, 1000000)));
  for (int k = 0; k < 5; ++k) {
    own.utime = 1100000 + k * 100000;
    ASSERT_TRUE(history.add(own));
    ASSERT_TRUE(history.add(still(1, own.utime)));
    ge::RangeSample r = range(own.utime, 0, 1, 3.5);
    r.tag_a = 3;
    ASSERT_TRUE(bank.enqueue(1, r));
    bank.feed(history, own.utime, 2000000, 60000000, &reasons, &counts);
  }
  EXPECT_EQ(counts.pairwise_ranges, 5);
  EXPECT_TRUE(bank.pairs().at(1).lever_self_m.isApprox(Eigen::Vector3d(0.5, 0.0, 0.0)));
  const ge::PoseEstimate est = bank.estimate(1);
  ASSERT_TRUE(est.valid);
  EXPECT_NEAR(est.p_m.x(), 4.0, 0.05);
  EXPECT_NEAR(est.p_m.y(), 0.0, 0.05);
}
