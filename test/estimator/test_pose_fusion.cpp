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
  FusionParams full_3d;  // the height with the rest (height_per_axis: PoseFusion.HeightPerAxis...)
  full_3d.height_per_axis = false;
  const FusedPose f = fusePair(uwb(pu, Pu), refl(pr, Pr), full_3d);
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

TEST(PoseFusion, HeightPerAxisFromTheTwoHeightsAlone) {
  // The reflection's long axis tilted 45 deg down (x-z correlated, as over water); the UWB's
  // height 0.3 m. Per axis: z is the variance-weighted mean of the two z alone, x and y as the
  // 3-D fusion made them, the fused covariance block-diagonal.
  Eigen::Matrix3d Pu = Eigen::Vector3d(1.0, 1.0, 0.3 * 0.3).asDiagonal();
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 0, -1).normalized();
  const Eigen::Matrix3d Pr = 4.0 * axis * axis.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d pu(10.0, 0.5, 1.0), pr(10.5, 0.0, 0.6);
  const FusedPose f = fusePair(uwb(pu, Pu), refl(pr, Pr), FusionParams{});
  FusionParams full_3d;
  full_3d.height_per_axis = false;
  const FusedPose g = fusePair(uwb(pu, Pu), refl(pr, Pr), full_3d);
  ASSERT_TRUE(f.valid && g.valid);
  const double iu = 1.0 / Pu(2, 2), ir = 1.0 / Pr(2, 2);
  EXPECT_NEAR(f.p_m.z(), (iu * 1.0 + ir * 0.6) / (iu + ir), 1e-9);
  EXPECT_NEAR(f.cov(2, 2), 1.0 / (iu + ir), 1e-12);
  EXPECT_NEAR(f.cov(0, 2), 0.0, 1e-15);
  EXPECT_NEAR(f.p_m.x(), g.p_m.x(), 1e-12);
  EXPECT_NEAR(f.p_m.y(), g.p_m.y(), 1e-12);
  EXPECT_NEAR(f.cov(0, 0), g.cov(0, 0), 1e-12);
  // The 3-D fusion's height is another (it rests on the x-z correlation): the switch is live.
  EXPECT_GT(std::abs(g.p_m.z() - f.p_m.z()), 0.005);
}

TEST(PoseFusion, ReflectionHeightTheRangeFindersContradictIsReleased) {
  // The reflection at the right distance (the range agrees) but 2.8 m too low (a wrong
  // reflection, as in scenario fusion); the UWB's height right within 5 cm, its bearing coarse.
  const Eigen::Matrix3d Pu = Eigen::Vector3d(1.0, 1.0, 0.05 * 0.05).asDiagonal();
  const Eigen::Matrix3d Pr = Eigen::Vector3d(0.01, 0.0004, 0.01).asDiagonal();
  const Eigen::Vector3d truth(4.0, 0.3, 0.5);
  const Eigen::Vector3d pr = Eigen::Vector3d(4.0, 0.3, -2.3).normalized() * truth.norm();
  const RangeInput range{1'000'000, truth.norm()};
  const FusedPose f = fusePair(uwb({4.5, -0.5, 0.52}, Pu), refl(pr, Pr), FusionParams{}, 1.0, range);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.p_m.z(), 0.52, 0.01);         // the UWB's height
  EXPECT_NEAR(std::atan2(f.p_m.y(), f.p_m.x()), std::atan2(0.3, 4.0), 0.01);  // the reflection's azimuth
  EXPECT_NEAR(f.p_m.norm(), truth.norm(), 0.05);  // the range
  EXPECT_LT((f.p_m - truth).norm(), 0.1);
  // Its covariance covers the error (NEES below the chi2(3) 99.9 % point).
  const Eigen::Vector3d e = f.p_m - truth;
  EXPECT_LT(e.dot(f.cov.topLeftCorner<3, 3>().ldlt().solve(e)), 16.27);
  // Without the check (height_gate_chi2 0) the fused pose took the reflection's height.
  FusionParams off;
  off.height_gate_chi2 = 0.0;
  const FusedPose g = fusePair(uwb({4.5, -0.5, 0.52}, Pu), refl(pr, Pr), off, 1.0, range);
  EXPECT_LT(g.p_m.z(), -1.0);
}

TEST(PoseFusion, RangeTermNeverConvergesToTheMirrorImage) {
  // The reflection's height 10 m off: its depth and height released (100 m^2 along its line of
  // sight), the UWB pose behind the observer along x (1 m^2), passing the gate on the released
  // covariance: the linear fusion lands at x ~ -19.7; the range term, started there, would end
  // at the mirror image (x -20); started on the reflection's bearing it ends in front.
  const Eigen::Matrix3d Pu = Eigen::Vector3d(1.0, 1e4, 0.05 * 0.05).asDiagonal();
  const Eigen::Matrix3d Pr = Eigen::Vector3d(0.01, 0.001, 0.01).asDiagonal();
  const RangeInput range{1'000'000, 20.0};
  const FusedPose f = fusePair(uwb({-20.0, 20.0, 0.9}, Pu), refl({12.0, 0.0, -9.1}, Pr), FusionParams{}, 1.0, range);
  EXPECT_FALSE(f.gated);
  EXPECT_EQ(f.sources, kFusedUwb | kFusedReflection | kFusedRange);
  ASSERT_TRUE(f.valid);
  EXPECT_GT(f.p_m.x(), 15.0);  // in front (the UWB's x, 1 m^2 at -20 m, holds it short of the range)
  EXPECT_NEAR(f.p_m.norm(), 20.0, 2.0);
}

TEST(PoseFusion, CombinedAtTheCameraFrameTime) {
  // The UWB pose 0.3 s older than the frame: moved along the reflection's velocity to the frame's
  // time, its covariance grown by (0.1 m/s * 0.3 s)^2; the reflection's own left as it is.
  const Eigen::Matrix3d Pu = 0.04 * Eigen::Matrix3d::Identity(), Pr = 1e-4 * Eigen::Matrix3d::Identity();
  UwbInput u = uwb({5.0, 0.0, 1.0}, Pu);
  u.utime = 700'000;
  ReflectionInput r = refl({5.3, 0.0, 1.0}, Pr);
  r.has_velocity = true;
  r.v_mps = Eigen::Vector3d(1.0, 0.0, 0.0);
  const FusedPose f = fusePair(u, r, FusionParams{});
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.utime, 1'000'000);
  const double vu = 0.04 + 0.03 * 0.03, vr = 1e-4;
  // Moved, the UWB pose is at x 5.3 too: the fused x is 5.3 whatever the weights.
  EXPECT_NEAR(f.p_m.x(), 5.3, 1e-9);
  EXPECT_NEAR(f.cov(0, 0), 1.0 / (1.0 / vu + 1.0 / vr), 1e-12);
}
