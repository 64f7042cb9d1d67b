// Heading tracking of the pairwise AML estimator: after a full 360° search the heading is refined
// locally from the last one; the track must follow the full search, fall back to it when the cost
// says the track is lost, and the full search itself must keep its accuracy on the coarser grid.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "estimator/pose_estimator.hpp"
#include "flight_sim.hpp"
#include "geometry/rotation.hpp"

namespace ge = glint::estimator;
using glint::test::FlightConfig;
using glint::test::simulateFlight;

namespace {

double headingDiffDeg(double a_rad, double b_rad) {
  return std::abs(glint::geometry::wrapAngle(a_rad - b_rad)) * 180.0 / M_PI;
}

FlightConfig noisy(unsigned seed, double yaw_rad) {
  FlightConfig cfg;
  cfg.seed = seed;
  cfg.duration_s = 60.0;
  cfg.sigma_range_m = 0.10;
  cfg.sigma_vel_mps = 0.05;
  cfg.yaw_true_rad = yaw_rad;
  cfg.heights = true;
  return cfg;
}

}  // namespace

// Every 100 ms an estimate, as the swarm estimator asks: the tracked heading stays on the full
// search's (to the precision of the local refinement) while running the full search rarely.
TEST(HeadingTrack, FollowsTheFullSearchWithFewFullSolves) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const auto fl = simulateFlight(noisy(seed, 0.4 + 1.3 * seed));
    ge::PairwiseParams track_params, full_params;
    full_params.heading_track = false;
    ge::AmlPoseEstimator track(track_params), full(full_params);
    int calls = 0, close = 0;
    double worst_deg = 0.0;
    for (size_t k = 0; k < fl.steps.size(); ++k) {
      track.update(fl.steps[k], nullptr);
      full.update(fl.steps[k], nullptr);
      if (k < 100) {  // the first 10 s: both searched in full while the heading is ambiguous
        track.estimate();
        continue;
      }
      const ge::PoseEstimate a = track.estimate(), b = full.estimate();
      ASSERT_TRUE(a.valid && b.valid);
      ++calls;
      const double d = headingDiffDeg(a.yaw_rad, b.yaw_rad);
      worst_deg = std::max(worst_deg, d);
      if (d < 0.05) ++close;
      EXPECT_LT((a.p_m - b.p_m).norm(), 0.02) << "seed " << seed << " step " << k;
    }
    EXPECT_GE(close, calls * 99 / 100) << "seed " << seed << ", worst " << worst_deg << " deg";
    EXPECT_LT(worst_deg, 1.0) << "seed " << seed;
    // One full search per 5 s of message time (plus the ambiguous start and any lost track).
    EXPECT_LT(track.fullSolves(), 100 + calls / 20) << "seed " << seed;
    EXPECT_EQ(full.fullSolves(), calls);
  }
}

// The first estimates (two or three ranges) give an arbitrary heading. With the periodic full
// search switched off, only the lost-track test (the cost per range against the last full search's
// margin, the walk limit) can leave it: at the end the heading must be the truth's.
TEST(HeadingTrack, AWrongEarlyHeadingIsLeftWhenTheCostSaysSo) {
  for (unsigned seed : {5u, 6u, 7u}) {
    const double yaw_true = 2.9 - 0.8 * seed;
    const auto fl = simulateFlight(noisy(seed, yaw_true));
    ge::PairwiseParams p;
    p.heading_full_period_s = 1e9;
    p.heading_ambiguous_period_s = 1e9;
    ge::AmlPoseEstimator est(p);
    ge::PoseEstimate e;
    for (const auto& s : fl.steps) {
      est.update(s, nullptr);
      e = est.estimate();
    }
    ASSERT_TRUE(e.valid);
    EXPECT_LT(headingDiffDeg(e.yaw_rad, yaw_true), 5.0) << "seed " << seed;
    EXPECT_GT(est.fullSolves(), 1) << "seed " << seed;  // the track was found lost at least once
    EXPECT_LT((e.p_m - fl.p_true_m.back()).norm(), 0.5) << "seed " << seed;
  }
}

// The full search on the 5° grid finds the same optimum as on a 1° grid.
TEST(HeadingTrack, CoarseGridFullSearchMatchesTheFineGrid) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const auto fl = simulateFlight(noisy(seed, 0.1 + 0.5 * seed));
    ge::PairwiseParams coarse, fine;
    coarse.heading_track = fine.heading_track = false;
    fine.heading_grid = 360;
    ge::AmlPoseEstimator a(coarse), b(fine);
    for (const auto& s : fl.steps) {
      a.update(s, nullptr);
      b.update(s, nullptr);
    }
    const ge::PoseEstimate ea = a.estimate(), eb = b.estimate();
    ASSERT_TRUE(ea.valid && eb.valid);
    EXPECT_LT(headingDiffDeg(ea.yaw_rad, eb.yaw_rad), 1e-3) << "seed " << seed;
    EXPECT_NEAR(ea.cost, eb.cost, 1e-9 * (1.0 + eb.cost)) << "seed " << seed;
  }
}
