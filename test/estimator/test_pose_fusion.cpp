// Fusion of the UWB pose, the reflection estimate and the range (estimator/pose_fusion), as the
// localizer uses it. Frames: everything in the observer's odometry frame L_i.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

#include "estimator/pose_fusion.hpp"

using namespace glint::estimator;

namespace {

UwbInput uwb(const Eigen::Vector3d& p_m, const Eigen::Matrix3d& cov_m2, double yaw_rad = 0.5, double var_yaw = 0.01) {
  UwbInput u;
  u.utime = 1'000'000;
  u.p_m = p_m;
  u.yaw_rad = yaw_rad;
  u.cov.setZero();
  u.cov.block(0, 0, 3, 3) = cov_m2;
  u.cov(3, 3) = var_yaw;
  u.cost = 0.7;
  u.heading_margin = 3.0;
  u.num_measurements = 100;
  return u;
}

ReflectionInput refl(const Eigen::Vector3d& p_m, const Eigen::Matrix3d& cov_m2) {
  ReflectionInput r;
  r.utime = 1'000'000;  // same time: no alignment growth
  r.p_m = p_m;
  r.cov_m2 = cov_m2;
  r.num_measurements = 30;
  return r;
}

}  // namespace

TEST(PoseFusion, TwoGaussiansGiveTheInformationWeightedMeanAndCovariance) {
  Eigen::Matrix3d Pu;
  Pu << 0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.01;
  Eigen::Matrix3d Pr;
  Pr << 0.16, -0.02, 0.01, -0.02, 0.02, 0.0, 0.01, 0.0, 0.04;
  const Eigen::Vector3d pu(3.0, 1.0, 0.2), pr(3.2, 0.9, 0.1);
  const FusedPose f = fusePair(uwb(pu, Pu), refl(pr, Pr), FusionParams{});
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.sources, kFusedUwb | kFusedReflection);
  EXPECT_FALSE(f.gated);
  const Eigen::Matrix3d P = (Pu.inverse() + Pr.inverse()).inverse();
  const Eigen::Vector3d p = P * (Pu.inverse() * pu + Pr.inverse() * pr);
  EXPECT_LT((f.p_m - p).norm(), 1e-9);
  EXPECT_LT((f.cov.block(0, 0, 3, 3) - P).norm(), 1e-9);
  // Objective at the optimum = the pair's squared Mahalanobis distance.
  const Eigen::Vector3d d = pr - pu;
  EXPECT_NEAR(f.cost, d.dot((Pu + Pr).inverse() * d), 1e-9);
  // No position-yaw correlation: the yaw and its variance stay the UWB's.
  EXPECT_NEAR(f.yaw_rad, 0.5, 1e-12);
  EXPECT_NEAR(f.cov(3, 3), 0.01, 1e-12);
  EXPECT_EQ(f.num_measurements, 130);
  // The fused covariance is tighter than either input.
  EXPECT_LT(f.cov.block(0, 0, 3, 3).trace(), (std::min)(Pu.trace(), Pr.trace()));
}

TEST(PoseFusion, OneSourceMissingPassesTheOtherThrough) {
  const Eigen::Matrix3d Pu = 0.04 * Eigen::Matrix3d::Identity(), Pr = 0.09 * Eigen::Matrix3d::Identity();
  const UwbInput u = uwb({2.0, -1.0, 0.3}, Pu);
  const ReflectionInput r = refl({2.1, -0.9, 0.2}, Pr);
  const FusedPose fu = fusePair(u, std::nullopt, FusionParams{});
  ASSERT_TRUE(fu.valid);
  EXPECT_EQ(fu.sources, static_cast<unsigned>(kFusedUwb));
  EXPECT_EQ(fu.p_m, u.p_m);
  EXPECT_EQ(fu.cov, u.cov);
  EXPECT_DOUBLE_EQ(fu.cost, u.cost);
  const FusedPose fr = fusePair(std::nullopt, r, FusionParams{});
  ASSERT_TRUE(fr.valid);
  EXPECT_EQ(fr.sources, static_cast<unsigned>(kFusedReflection));
  EXPECT_EQ(fr.p_m, r.p_m);
  EXPECT_LT((fr.cov.block(0, 0, 3, 3) - Pr).norm(), 1e-12);
  EXPECT_NEAR(fr.cov(3, 3), M_PI * M_PI, 1e-12);  // no heading from the camera
  EXPECT_FALSE(fusePair(std::nullopt, std::nullopt, FusionParams{}).valid);
  // A reflection too old for the UWB time is not fused: UWB alone.
  ReflectionInput old = r;
  old.utime -= 2'000'000;
  EXPECT_EQ(fusePair(u, old, FusionParams{}).sources, static_cast<unsigned>(kFusedUwb));
  // A non-finite UWB pose counts as missing.
  UwbInput bad = u;
  bad.p_m.x() = std::nan("");
  EXPECT_EQ(fusePair(bad, r, FusionParams{}).sources, static_cast<unsigned>(kFusedReflection));
  // The stateful fusion says the same, with the sources.
  PoseFusion fusion;
  EXPECT_EQ(fusionSourcesName(fusion.fuse(1, u, std::nullopt).sources), "uwb");
  EXPECT_EQ(fusionSourcesName(fusion.fuse(1, std::nullopt, r).sources), "reflection");
  EXPECT_EQ(fusionSourcesName(fusion.fuse(1, u, r).sources), "uwb+reflection");
}

TEST(PoseFusion, InconsistentPairIsGatedToTheBetterSource) {
  const Eigen::Matrix3d tight = 0.01 * Eigen::Matrix3d::Identity(), loose = 0.25 * Eigen::Matrix3d::Identity();
  // 5 m apart with sigmas 0.1 m and 0.5 m: J ~ 96, far above the chi-square(3) gate.
  const FusedPose a = fusePair(uwb({1, 0, 0}, tight), refl({6, 0, 0}, loose), FusionParams{});
  ASSERT_TRUE(a.valid);
  EXPECT_TRUE(a.gated);
  EXPECT_EQ(a.sources, static_cast<unsigned>(kFusedUwb));
  EXPECT_EQ(a.p_m, Eigen::Vector3d(1, 0, 0));
  EXPECT_GT(a.mahalanobis2, FusionParams{}.gate_chi2);
  const FusedPose b = fusePair(uwb({1, 0, 0}, loose), refl({6, 0, 0}, tight), FusionParams{});
  EXPECT_TRUE(b.gated);
  EXPECT_EQ(b.sources, static_cast<unsigned>(kFusedReflection));
  EXPECT_EQ(b.p_m, Eigen::Vector3d(6, 0, 0));
  EXPECT_LT((b.cov.block(0, 0, 3, 3) - tight).norm(), 1e-12);
}

TEST(PoseFusion, LastingDisagreementInflatesTheCovarianceToMatchTheSpread) {
  // Two overconfident sources (claimed sigma 10 cm, true disagreement 0.3/0.3/0.2 m: J = 11,
  // inside the gate): the running spread scaling grows the fused covariance towards the observed
  // disagreement; the pair keeps being fused. Deterministic offsets.
  PoseFusion fusion;
  const Eigen::Matrix3d claimed = 0.01 * Eigen::Matrix3d::Identity();
  const FusedPose first = fusion.fuse(2, uwb({3.15, 0.15, 0.1}, claimed), refl({2.85, -0.15, -0.1}, claimed));
  FusedPose last;
  int fused = 0;
  for (int k = 0; k < 200; ++k) {
    const double a = 0.15 * (k % 2 ? 1 : -1), b = 0.15 * (k % 3 ? 1 : -1), c = 0.1;  // J = 11
    last = fusion.fuse(2, uwb({3 + a, b, c}, claimed), refl({3 - a, -b, -c}, claimed));
    if (last.sources == (kFusedUwb | kFusedReflection)) ++fused;
  }
  EXPECT_EQ(fused, 200);
  EXPECT_GT(last.inflation, 2.5);
  EXPECT_GT(last.cov(0, 0), 2.5 * first.cov(0, 0));
  // A wildly wrong pair is still gated (the scaling does not open the gate).
  const FusedPose wild = fusion.fuse(2, uwb({3, 0, 0}, claimed), refl({5, 0, 0}, claimed));
  EXPECT_TRUE(wild.gated);
}

TEST(PoseFusion, GatedPairWithRangeKeepsTheReflectionBearing) {
  // The UWB pose on the wrong side (right distance, wrong bearing: a UWB failure the range cannot
  // see); the reflection agrees with the range: the UWB pose is dropped, the reflection fused with
  // the range, and the heading stays the UWB's.
  const Eigen::Matrix3d Pu = 0.01 * Eigen::Matrix3d::Identity(), Pr = 0.04 * Eigen::Matrix3d::Identity();
  const FusedPose f = fusePair(uwb({0, 4, 0}, Pu), refl({4.2, 0, 0}, Pr), FusionParams{}, 1.0,
                               RangeInput{1'000'000, 4.0});
  ASSERT_TRUE(f.valid);
  EXPECT_TRUE(f.gated);
  EXPECT_EQ(f.sources, kFusedReflection | kFusedRange);
  EXPECT_GT(f.p_m.x(), 3.9);
  EXPECT_LT(f.p_m.x(), 4.2);  // pulled towards the range
  EXPECT_NEAR(f.yaw_rad, 0.5, 1e-12);
  // The reflection's depth disagreeing with the range as well: its depth is released to the
  // range, its bearing kept; the UWB pose (wrong bearing) is still dropped.
  const FusedPose g = fusePair(uwb({0, 4, 0}, Pu), refl({8, 0, 0}, Pr), FusionParams{}, 1.0, RangeInput{1'000'000, 4.0});
  EXPECT_EQ(g.sources, kFusedReflection | kFusedRange);
  EXPECT_NEAR(g.p_m.x(), 4.0, 0.05);
  EXPECT_NEAR(g.p_m.y(), 0.0, 1e-6);
  // Consistent pair + range: all three, the range tightening the radial (x) variance.
  const FusedPose h = fusePair(uwb({4.1, 0, 0}, Pu), refl({3.9, 0, 0}, Pr), FusionParams{}, 1.0, RangeInput{1'000'000, 4.0});
  EXPECT_EQ(h.sources, kFusedUwb | kFusedReflection | kFusedRange);
  const Eigen::Matrix3d P2 = (Pu.inverse() + Pr.inverse()).inverse();
  EXPECT_LT(h.cov(0, 0), P2(0, 0));
  EXPECT_NEAR(h.cov(1, 1), P2(1, 1), 1e-9);
}

TEST(PoseFusion, FusedErrorBelowEitherSourceOnSimulatedEstimates) {
  // Many pairs drawn from known Gaussians around a truth (deterministic LCG + Box-Muller): the
  // fused mean absolute error (norm) is below both inputs'.
  std::uint64_t s = 12345;
  auto uni = [&]() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(s >> 11) + 0.5) / 9007199254740992.0;
  };
  auto gauss = [&]() { return std::sqrt(-2 * std::log(uni())) * std::cos(2 * M_PI * uni()); };
  const Eigen::Vector3d sig_u(0.25, 0.25, 0.08), sig_r(0.15, 0.35, 0.1);
  const Eigen::Matrix3d Pu = sig_u.cwiseAbs2().asDiagonal(), Pr = sig_r.cwiseAbs2().asDiagonal();
  PoseFusion fusion;
  double eu = 0, er = 0, ef = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d truth(4 * std::cos(0.01 * k), 4 * std::sin(0.01 * k), 0.2);
    const Eigen::Vector3d pu = truth + sig_u.cwiseProduct(Eigen::Vector3d(gauss(), gauss(), gauss()));
    const Eigen::Vector3d pr = truth + sig_r.cwiseProduct(Eigen::Vector3d(gauss(), gauss(), gauss()));
    const FusedPose f = fusion.fuse(1, uwb(pu, Pu), refl(pr, Pr));
    eu += (pu - truth).norm();
    er += (pr - truth).norm();
    ef += (f.p_m - truth).norm();
  }
  EXPECT_LT(ef, 0.9 * eu);
  EXPECT_LT(ef, 0.9 * er);
}

TEST(PoseFusion, GatedUwbPoseStillGivesTheHeight) {
  // The UWB pose on the wrong side (gated), its height right (2 cm sd, range finders); the
  // reflection's height 0.5 m off with 0.5 m sd: the fused z is the variance-weighted mean of the
  // two heights, not the reflection's alone.
  const Eigen::Matrix3d Pu = Eigen::Vector3d(0.01, 0.01, 0.02 * 0.02).asDiagonal();
  const Eigen::Matrix3d Pr = Eigen::Vector3d(0.04, 0.04, 0.25).asDiagonal();
  FusionParams on;
  on.keep_gated_uwb_height = true;
  const FusedPose f = fusePair(uwb({0, 4, 1.0}, Pu), refl({4.0, 0, 1.5}, Pr), on, 1.0,
                               RangeInput{1'000'000, std::hypot(4.0, 1.0)});
  ASSERT_TRUE(f.valid);
  EXPECT_TRUE(f.gated);
  EXPECT_EQ(f.sources, kFusedReflection | kFusedRange);
  const double w = (1.0 / 0.0004) / (1.0 / 0.0004 + 1.0 / 0.25);
  EXPECT_NEAR(f.p_m.z(), w * 1.0 + (1 - w) * 1.5, 0.01);
  EXPECT_NEAR(f.p_m.y(), 0.0, 1e-6);  // the bearing still the reflection's
  // Off (the default): the reflection's height.
  const FusionParams off;
  const FusedPose g = fusePair(uwb({0, 4, 1.0}, Pu), refl({4.0, 0, 1.5}, Pr), off, 1.0,
                               RangeInput{1'000'000, std::hypot(4.0, 1.0)});
  EXPECT_GT(g.p_m.z(), 1.3);
}
