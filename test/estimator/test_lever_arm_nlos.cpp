// Antennas off the body origin and NLOS ranges, in simulation (the world's ranges are taken
// between the tags, sim/world.cpp; the agents broadcast the lever arms):
//  - two tags 0.15 m off the body origin per aircraft, lever arms modelled: as good as one
//    centred antenna; the same flights with the offsets ignored (SwarmEstimatorParams::lever_arms
//    false): clearly worse;
//  - 10 % of the ranges NLOS, biased by U(+0.3, +1.5) m: within 20 % of the clean run, and the
//    outliers are counted (RobustRangeCounts).
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "uwb_flight.hpp"

using namespace glint::estimator::testing;

namespace {

constexpr double kDurationS = 40.0;
const std::vector<uint64_t> kSeeds = {3, 8};

void centred(glint::sim::Scenario& s) {
  s.noise.range_outlier_prob = 0.0;  // the antenna figures without NLOS
}
void twoTagsOff(glint::sim::Scenario& s) {
  centred(s);
  s.uwb.tag_offsets_m = {Eigen::Vector3d(0.15, 0.0, 0.0), Eigen::Vector3d(0.0, 0.15, 0.0)};  // two arms
}
void nlos10(glint::sim::Scenario& s) {
  s.noise.range_outlier_prob = 0.10;
  s.noise.range_outlier_min_m = 0.3;
  s.noise.range_outlier_max_m = 1.5;
}

struct Figures {
  std::vector<double> pos_m, head_deg;
  glint::estimator::RobustRangeCounts robust;
};

Figures flySeeds(void (*tweak)(glint::sim::Scenario&), bool lever_arms, const char* label) {
  Figures f;
  for (uint64_t seed : kSeeds) {
    FlyOptions opt;
    opt.lever_arms = lever_arms;
    const auto r = fly("aml", seed, kDurationS, false, 8.0, tweak, opt);
    f.pos_m.insert(f.pos_m.end(), r.position_errors_m.begin(), r.position_errors_m.end());
    f.head_deg.insert(f.head_deg.end(), r.heading_errors_deg.begin(), r.heading_errors_deg.end());
    f.robust.joint_ranges += r.robust.joint_ranges;
    f.robust.joint_downweighted += r.robust.joint_downweighted;
    f.robust.pairwise_ranges += r.robust.pairwise_ranges;
    f.robust.pairwise_gated += r.robust.pairwise_gated;
  }
  std::printf("%-28s position median %.3f m (p90 %.3f), heading median %.1f deg; %s\n", label, median(f.pos_m),
              percentile(f.pos_m, 0.9), median(f.head_deg), glint::estimator::robustCountsText(f.robust).c_str());
  return f;
}

// The clean single-antenna flights serve both tests (flown once).
const Figures& centredFigures() {
  static const Figures f = flySeeds(centred, true, "one antenna at the origin");
  return f;
}

}  // namespace

TEST(LeverArm, TwoOffsetTagsModelledMatchOneCentredIgnoredAreWorse) {
  const Figures& one = centredFigures();
  const Figures two = flySeeds(twoTagsOff, true, "two tags 0.15 m off, modelled");
  const Figures ignored = flySeeds(twoTagsOff, false, "two tags 0.15 m off, ignored");
  ASSERT_GT(one.pos_m.size(), 50u);
  ASSERT_EQ(two.pos_m.size(), one.pos_m.size());
  ASSERT_EQ(ignored.pos_m.size(), one.pos_m.size());
  EXPECT_LE(median(two.pos_m), 1.05 * median(one.pos_m));
  EXPECT_GT(median(ignored.pos_m), 1.3 * median(two.pos_m));
  EXPECT_GT(median(ignored.pos_m), median(two.pos_m) + 0.05);
}

TEST(Nlos, TenPercentBiasedRangesStayWithinTwentyPercentOfClean) {
  const Figures& c = centredFigures();  // clean: no NLOS
  const Figures n = flySeeds(nlos10, true, "10 % NLOS, +0.3..1.5 m");
  ASSERT_GT(c.pos_m.size(), 50u);
  ASSERT_EQ(n.pos_m.size(), c.pos_m.size());
  EXPECT_LE(median(n.pos_m), 1.2 * median(c.pos_m));
  EXPECT_LE(median(n.head_deg), 1.2 * median(c.head_deg) + 1.0);
  // The outliers are seen: more ranges down-weighted than in the clean run, a plausible share.
  ASSERT_GT(n.robust.joint_ranges, 1000);
  const double share = static_cast<double>(n.robust.joint_downweighted) / n.robust.joint_ranges;
  const double clean_share = static_cast<double>(c.robust.joint_downweighted) / c.robust.joint_ranges;
  EXPECT_GT(share, clean_share + 0.02);
  EXPECT_LT(share, 0.2);
}
