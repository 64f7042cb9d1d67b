// swarm/eval_pairs.cpp: medianOf (odd, even, empty -> NaN) against sorting, and pairFigures per
// (observer, target) of one source -- counts, first/last time, median and mean of |error| (the
// horizontal one when planar), the second half from half_s on (absent when empty), heading figures
// and the per-axis mean absolute error -- on hand-made errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "swarm/eval_pairs.hpp"

using namespace glint::eval;

namespace {
EstimateError err(int obs, int tgt, Source src, double t, const Eigen::Vector3d& world, double heading_deg) {
  EstimateError e;
  e.observer = obs;
  e.target = tgt;
  e.source = src;
  e.t_s = t;
  e.err_world_m = world;
  e.err_local_m = Eigen::Vector3d(world.y(), -world.x(), world.z());  // some rotation: same norm
  e.err_norm_m = world.norm();
  e.heading_err_deg = heading_deg;
  return e;
}
}  // namespace

TEST(EvalPairs, MedianOf) {
  EXPECT_TRUE(std::isnan(medianOf({})));
  EXPECT_EQ(medianOf({3.0}), 3.0);
  EXPECT_EQ(medianOf({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(medianOf({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(medianOf({-1.0, -1.0}), -1.0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int n = 1; n < 60; ++n) {
    std::vector<double> v(n);
    for (auto& x : v) x = u(rng);
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    const double expected = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
    EXPECT_DOUBLE_EQ(medianOf(v), expected) << n;
  }
}

TEST(EvalPairs, FiguresPerPairOfOneSource) {
  std::vector<EstimateError> es = {
      err(0, 1, Source::kUwb, 1.0, {3, 4, 0}, 10),    // |e| 5
      err(0, 1, Source::kUwb, 2.0, {0, 0, 1}, 20),    // 1
      err(0, 1, Source::kUwb, 6.0, {0, 2, 0}, 30),    // 2 (second half)
      err(0, 1, Source::kUwb, 5.0, {1, 0, 0}, 0),     // 1 (second half: t >= 5)
      err(0, 2, Source::kUwb, 0.5, {0, 0, 0.5}, 5),   // another target
      err(1, 0, Source::kUwb, 7.0, {1, 1, 1}, 1),     // another observer
      err(0, 1, Source::kFused, 1.0, {9, 9, 9}, 90),  // another source: left out
  };
  const auto figs = pairFigures(es, Source::kUwb, 5.0, false);
  ASSERT_EQ(figs.size(), 3u);  // (0,1), (0,2), (1,0) in that order
  const auto& f = figs[0];
  EXPECT_EQ(f.observer, 0);
  EXPECT_EQ(f.target, 1);
  EXPECT_EQ(f.estimates, 4);
  EXPECT_EQ(f.t_first_s, 1.0);
  EXPECT_EQ(f.t_last_s, 6.0);
  EXPECT_DOUBLE_EQ(f.median_m, 1.5);   // 1 1 2 5
  EXPECT_DOUBLE_EQ(f.mean_m, 2.25);
  ASSERT_TRUE(f.median_second_half_m.has_value());
  EXPECT_DOUBLE_EQ(*f.median_second_half_m, 1.5);  // 2, 1
  EXPECT_DOUBLE_EQ(*f.mean_second_half_m, 1.5);
  EXPECT_DOUBLE_EQ(f.heading_median_deg, 15.0);
  EXPECT_DOUBLE_EQ(f.heading_mean_deg, 15.0);
  // Local errors (y, -x, z): |.| summed per axis / 4.
  EXPECT_DOUBLE_EQ(f.mae_m.x(), (4 + 0 + 2 + 0) / 4.0);
  EXPECT_DOUBLE_EQ(f.mae_m.y(), (3 + 0 + 0 + 1) / 4.0);
  EXPECT_DOUBLE_EQ(f.mae_m.z(), (0 + 1 + 0 + 0) / 4.0);
  EXPECT_EQ(figs[1].target, 2);
  EXPECT_FALSE(figs[1].median_second_half_m.has_value());  // nothing at t >= 5
  EXPECT_FALSE(figs[1].mean_second_half_m.has_value());
  EXPECT_EQ(figs[2].observer, 1);
  EXPECT_DOUBLE_EQ(figs[2].median_m, std::sqrt(3.0));
}

TEST(EvalPairs, PlanarUsesTheHorizontalErrorOnly) {
  std::vector<EstimateError> es = {err(2, 3, Source::kReflection, 1.0, {3, 4, 12}, 0),
                                   err(2, 3, Source::kReflection, 2.0, {0, 1, -7}, 0)};
  const auto planar = pairFigures(es, Source::kReflection, 0.0, true);
  ASSERT_EQ(planar.size(), 1u);
  EXPECT_DOUBLE_EQ(planar[0].mean_m, 3.0);  // (5 + 1) / 2, z ignored
  const auto full = pairFigures(es, Source::kReflection, 0.0, false);
  EXPECT_DOUBLE_EQ(full[0].mean_m, (13.0 + std::sqrt(50.0)) / 2);
  EXPECT_TRUE(pairFigures(es, Source::kUwb, 0.0, true).empty());
  EXPECT_TRUE(pairFigures({}, Source::kUwb, 0.0, false).empty());
}
