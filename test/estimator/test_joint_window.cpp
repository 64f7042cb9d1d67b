// JointWindow: both ends' reports of a range kept once, the window's ranges gathered with their
// forgetting weights and displacements, the stable thinning strides, and the pruning.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/joint_window.hpp"

namespace ge = glint::estimator;

namespace {

ge::RangeSample range(int64_t utime, int a, int b, double range_m, int tag_a = -1, int tag_b = -1) {
  return ge::RangeSample{utime, a, b, range_m, tag_a, tag_b};
}

// Agents 0..n-1 broadcasting every 100 ms from 1 s on, agent k moving at (k, 0, 0) m/s.
ge::VelocityHistory movingHistory(int n, int broadcasts) {
  ge::VelocityHistory h(false);
  for (int b = 0; b < broadcasts; ++b)
    for (int id = 0; id < n; ++id) {
      ge::AgentStateSample s;
      s.id = id;
      s.utime = 1000000 + b * 100000;
      s.vel_mps = Eigen::Vector3d(id, 0, 0);
      s.height_m = 1.0 + id;
      h.add(s);
    }
  return h;
}

}  // namespace

TEST(JointWindow, KeepsOneCopyOfEachRangeTheSmallerOfTwo) {
  ge::JointWindow w(0, ge::JointParams{}, 30.0);
  EXPECT_TRUE(w.empty());
  w.store(range(2000, 3, 1, 5.2));
  w.store(range(1000, 1, 3, 5.0));
  w.store(range(2000, 1, 3, 5.1));  // the other end's report of the same range, smaller: wins
  w.store(range(2000, 3, 1, 5.3));  // larger: ignored
  w.store(range(2000, 3, 1, 5.0, 0, -1));  // another antenna pair at the same time: kept apart
  ASSERT_EQ(w.pairRanges().size(), 1u);
  const auto& q = w.pairRanges().at({1, 3});
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q[0].utime, 1000);
  EXPECT_DOUBLE_EQ(q[1].range_m, 5.1);
  EXPECT_EQ(q[1].tag_lo, -1);
  EXPECT_EQ(q[2].tag_hi, 0);  // agent 3's antenna 0, at the higher id's end
  EXPECT_DOUBLE_EQ(q[2].range_m, 5.0);
  w.forget(3);
  EXPECT_TRUE(w.empty());
}

TEST(JointWindow, ThinningStrideIsAPowerOfTwoWithHysteresis) {
  int stride = 0;
  EXPECT_EQ(ge::JointWindow::thinningStride(100, 150, &stride), 1);
  EXPECT_EQ(ge::JointWindow::thinningStride(1000, 150, &stride), 8);
  // 500 alone would take 4; 8 stays while 500 / 8 is within [150 / 2.5, 1.25 · 150].
  EXPECT_EQ(ge::JointWindow::thinningStride(500, 150, &stride), 8);
  EXPECT_EQ(ge::JointWindow::thinningStride(470, 150, &stride), 4);  // below 150 · 8 / 2.5
  int fresh = 0;
  EXPECT_EQ(ge::JointWindow::thinningStride(500, 150, &fresh), 4);
  EXPECT_EQ(ge::JointWindow::thinningStride(10, 0, &fresh), 16);  // cap held at 1 at least
}

TEST(JointWindow, GathersTheWindowsRangesWithWeightsAndDisplacements) {
  const ge::VelocityHistory h = movingHistory(3, 21);  // 0.9 .. 3.0 s
  ge::JointParams params;
  params.min_ranges = 10;
  params.heights.sigma_m = 0.05;
  params.heights.tau_s = 2.0;
  ge::JointWindow w(0, params, 10.0);
  for (int k = 0; k <= 20; ++k) {
    const int64_t t = 1000000 + k * 100000;
    w.store(range(t, 0, 1, 1.0 + k * 0.1));
    w.store(range(t, 2, 0, 2.0));
    if (k % 2 == 0) w.store(range(t, 1, 2, 1.5));  // 11 neighbour-pair ranges
  }
  std::vector<ge::NeighbourPose> out(2);
  out[0].id = 1;
  out[1].id = 2;
  ge::JointProblem jp;
  jp.ids = {1, 2};
  jp.out_index = {{1, 0}, {2, 1}};
  w.gatherRanges(h, 1500000, &out, &jp);  // a 1.5 s window: (1.5, 3.0] s
  ASSERT_EQ(jp.ids.size(), 2u);
  EXPECT_EQ(jp.t_n, 3000000);
  // 15 ranges per observer pair, 8 of the neighbour pair (at 1.6, 1.8, ... 3.0 s).
  EXPECT_EQ(jp.counts[1], 15 + 8);
  EXPECT_EQ(jp.counts[2], 15 + 8);
  ASSERT_EQ(w.ranges().size(), 15u + 15u + 8u);
  // The observer's pairs first, in key order, each in time order: the first is (0, 1) at 1.6 s;
  // agent 1 moves at 1 m/s, so its displacement from then to t_N is 1.4 m.
  const ge::JointRange& first = w.ranges().front();
  EXPECT_EQ(first.a, 0);
  EXPECT_EQ(first.b, 1);
  EXPECT_NEAR(first.dt_s, 1.4, 1e-12);
  EXPECT_NEAR(first.weight, std::exp(-1.4 / 10.0), 1e-12);
  EXPECT_NEAR(first.disp_b_m.x(), 1.4, 1e-9);
  EXPECT_NEAR(first.disp_a_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(first.range_m, 1.0 + 6 * 0.1, 1e-12);

  w.gatherHeights(h, 1500000, &jp);
  // 5 τ of 2 s cover the whole 1.5 s window: 15 broadcasts per neighbour.
  ASSERT_EQ(jp.heights.size(), 30u);
  EXPECT_NEAR(jp.heights.front().dz_m, 1.0, 1e-9);
  EXPECT_NEAR(jp.heights.back().dz_m, 2.0, 1e-9);
  EXPECT_NEAR(jp.heights.back().weight, 1.0, 1e-12);  // at t_N

  // The robust counts: each range once however often it is solved.
  std::vector<ge::JointAgentState> truth(3);
  ge::RobustRangeCounts counts;
  w.countDownweighted(truth, 1e9, &counts);
  w.countDownweighted(truth, 1e9, &counts);
  EXPECT_EQ(counts.joint_ranges, 38);
  EXPECT_EQ(counts.joint_downweighted, 0);

  // Too few ranges for a neighbour: it drops out, and says why.
  params.min_ranges = 24;
  ge::JointWindow strict(0, params, 10.0);
  for (const auto& [key, q] : w.pairRanges())
    for (const auto& rec : q) strict.store(range(rec.utime, key.first, key.second, rec.range_m));
  ge::JointProblem jp2;
  jp2.ids = {1, 2};
  jp2.out_index = {{1, 0}, {2, 1}};
  strict.gatherRanges(h, 1500000, &out, &jp2);
  EXPECT_TRUE(jp2.ids.empty());
  EXPECT_EQ(out[0].origin, ge::PoseOrigin::kTooFewRanges);
}

TEST(JointWindow, PrunesAtMostEvery100ms) {
  ge::JointWindow w(0, ge::JointParams{}, 30.0);
  w.store(range(1000000, 0, 1, 1.0));
  w.store(range(2000000, 0, 1, 1.0));
  w.store(range(1000000, 0, 2, 1.0));
  w.prune(3000000, 1500000);  // drops what is older than 1.5 s
  ASSERT_EQ(w.pairRanges().size(), 1u);
  EXPECT_EQ(w.pairRanges().at({0, 1}).size(), 1u);
  w.prune(3050000, 500000);  // within 100 ms of the last prune: nothing happens
  EXPECT_EQ(w.pairRanges().at({0, 1}).size(), 1u);
  w.prune(3100000, 500000);
  EXPECT_TRUE(w.empty());
}
