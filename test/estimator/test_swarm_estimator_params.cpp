// estimator/swarm_estimator_params.hpp: the joint refinement's forgetting time (its own tau_s when
// positive, else the pairwise one), and the defaults docs/estimator-tuning.md argues for kept
// consistent with each other (the budget's caps ordered, the window within the forgetting).
#include <gtest/gtest.h>

#include "estimator/swarm_estimator_params.hpp"

using namespace glint::estimator;

TEST(SwarmEstimatorParams, JointTauFallsBackToPairwise) {
  SwarmEstimatorParams p;
  EXPECT_EQ(p.jointTauS(), 30.0);  // the default joint tau_s
  p.joint.tau_s = 12.5;
  EXPECT_EQ(p.jointTauS(), 12.5);
  p.joint.tau_s = 0.0;
  p.pairwise.tau_s = 7.0;
  EXPECT_EQ(p.jointTauS(), 7.0);
  p.joint.tau_s = -3.0;
  EXPECT_EQ(p.jointTauS(), 7.0);
  p.joint.tau_s = 1e-9;  // any positive value is its own
  EXPECT_EQ(p.jointTauS(), 1e-9);
}

TEST(SwarmEstimatorParams, DefaultsAreConsistent) {
  const SwarmEstimatorParams p;
  const auto& b = p.joint.budget;
  EXPECT_LE(b.min_pair_ranges, b.max_pair_ranges);
  EXPECT_LE(b.max_pair_ranges, b.max_pair_ranges_own);
  EXPECT_LE(b.max_pair_ranges_own, b.max_ranges);
  EXPECT_GT(p.joint.window_s, 0.0);
  EXPECT_LE(p.joint.window_s, p.jointTauS());
  EXPECT_GT(p.stale_after_s, 0.0);
  EXPECT_LT(p.joint.max_lag_s, p.stale_after_s);
  EXPECT_GE(p.joint.restarts.margin, 0.0);
  EXPECT_GE(p.joint.fallback.cost_ratio, 1.0);
  EXPECT_TRUE(p.joint.enabled);
  EXPECT_EQ(p.kind, EstimatorKind::kAml);
}
