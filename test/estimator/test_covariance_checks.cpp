// The sources' covariance checks on constructed inputs: the reflection's cloud scaled along its
// principal axes and floored in the line-of-sight frame; the UWB pose's covariance grown by a
// distance the observer's own range contradicts and by a jump its track cannot make.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>

#include "estimator/sources/reflection_covariance.hpp"
#include "estimator/sources/uwb_consistency.hpp"

using namespace glint::estimator;

namespace {

double varianceAlong(const Eigen::Matrix3d& c, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d u = dir.normalized();
  return u.dot(c * u);
}

bool positiveSemiDefinite(const Eigen::Matrix3d& c) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (c + c.transpose()));
  return eig.eigenvalues().minCoeff() >= -1e-12;
}

}  // namespace

TEST(ReflectionCovariance, CloudScaledAlongItsLongAxisAndAcrossIt) {
  // A cloud 20 m out, long (0.5 m sd) along a direction tilted 10 deg below the line of sight,
  // 2 cm across it.
  const Eigen::Vector3d p_G(20.0, 0.0, -1.0);
  const Eigen::Vector3d long_axis = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) * p_G.normalized();
  Eigen::Matrix3d cloud = 0.02 * 0.02 * Eigen::Matrix3d::Identity() + (0.25 - 0.0004) * long_axis * long_axis.transpose();
  ReflectionCovarianceParams params;
  params.major_scale = 9.0;
  params.minor_scale = 4.0;
  const Eigen::Matrix3d c = consistentReflectionCovariance(p_G, cloud, 1.5, 0.0, params);
  EXPECT_NEAR(varianceAlong(c, long_axis), 9.0 * 0.25, 1e-9);
  const Eigen::Vector3d across = long_axis.cross(Eigen::Vector3d::UnitY());
  EXPECT_NEAR(varianceAlong(c, across), 4.0 * 0.0004, 1e-9);
  EXPECT_NEAR(varianceAlong(c, Eigen::Vector3d::UnitY()), 4.0 * 0.0004, 1e-9);
  EXPECT_TRUE(positiveSemiDefinite(c));
  // Disabled: the cloud as it is.
  EXPECT_TRUE(consistentReflectionCovariance(p_G, cloud, 1.5, 0.0, ReflectionCovarianceParams::raw()).isApprox(cloud));
}

TEST(ReflectionCovariance, FloorsFollowTheLineOfSightGeometry) {
  // A collapsed cloud (1 mm) at 30 m: the floors set it. Bearing 0.1 deg -> 5.2 cm lateral,
  // elevation 1 deg -> 52 cm up; the gap's 0.05 deg with the transmitter h = 1.5 + 0.5 m above
  // the surface -> 30^2 / 4 * 8.7e-4 = 0.196 m of depth; 2 s without a reflection at 0.5 m/s
  // adds 1 m of depth in quadrature.
  const Eigen::Vector3d p_G(30.0, 0.0, 0.5);
  const Eigen::Matrix3d cloud = 1e-6 * Eigen::Matrix3d::Identity();
  ReflectionCovarianceParams params;
  params.bearing_sigma_rad = 0.1 * M_PI / 180.0;
  params.elevation_sigma_rad = 1.0 * M_PI / 180.0;
  params.gap_sigma_rad = 0.05 * M_PI / 180.0;
  params.depth_growth_mps = 0.5;
  const double range_m = p_G.norm();
  const Eigen::Matrix3d F = lineOfSightBasis(p_G);
  const Eigen::Matrix3d c0 = F.transpose() * consistentReflectionCovariance(p_G, cloud, 1.5, 0.0, params) * F;
  const double sd_depth = range_m * range_m / (2.0 * 2.0) * params.gap_sigma_rad;
  EXPECT_NEAR(std::sqrt(c0(0, 0)), sd_depth, 1e-6);
  EXPECT_NEAR(std::sqrt(c0(1, 1)), range_m * params.bearing_sigma_rad, 1e-6);
  EXPECT_NEAR(std::sqrt(c0(2, 2)), range_m * params.elevation_sigma_rad, 1e-6);
  const Eigen::Matrix3d c2 = F.transpose() * consistentReflectionCovariance(p_G, cloud, 1.5, 2.0, params) * F;
  EXPECT_NEAR(c2(0, 0), sd_depth * sd_depth + 1.0, 1e-6);
  EXPECT_NEAR(c2(1, 1), c0(1, 1), 1e-12);
  // The line-of-sight frame: depth along p, lateral horizontal.
  EXPECT_NEAR(F.col(0).dot(p_G.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(F.col(1).z(), 0.0, 1e-12);
  EXPECT_TRUE(F.transpose().isApprox(F.inverse()));
}

TEST(UwbConsistency, DistanceTheRangeContradictsGrowsTheCovariance) {
  UwbConsistency check;  // range sigma 0.1 m, gate 3 sigma, lateral factor 3
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 0.01;  // 10 cm
  const Eigen::Vector3d p(8.0, 6.0, 0.0);                     // 10 m out
  // Agrees (10.2 m): only the height floor (10 cm) applies.
  const Eigen::Matrix4d ok = check.check(1, 1'000'000, p, cov, RangeInput{1'000'000, 10.2});
  EXPECT_NEAR(ok(0, 0), 0.01, 1e-12);
  EXPECT_NEAR(ok(2, 2), 0.01, 1e-12);
  // Contradicts by 3 m: lateral grown by (3 * 3)^2 both ways, the line of sight by 3^2 more.
  UwbConsistency check2;
  const Eigen::Matrix4d bad = check2.check(1, 1'000'000, p, cov, RangeInput{1'000'000, 7.0});
  const Eigen::Vector3d g = p.normalized(), lat(-0.6, 0.8, 0.0);
  EXPECT_NEAR(varianceAlong(bad.topLeftCorner<3, 3>(), lat), 0.01 + 81.0, 1e-9);
  EXPECT_NEAR(varianceAlong(bad.topLeftCorner<3, 3>(), g), 0.01 + 81.0 + 9.0, 1e-9);
  EXPECT_NEAR(bad(3, 3), 0.01, 1e-12);  // the heading untouched
  // A range too old (1 s) is not used.
  UwbConsistency check3;
  EXPECT_NEAR(check3.check(1, 2'000'000, p, cov, RangeInput{1'000'000, 7.0})(0, 0), 0.01, 1e-12);
}

TEST(UwbConsistency, JumpTheTrackCannotMakeIsHeldAndDecays) {
  UwbConsistency check;  // 3 m/s, hold 3 s
  const Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 0.01;
  check.check(2, 1'000'000, Eigen::Vector3d(5, 0, 0), cov, std::nullopt);
  // 0.1 s later 4 m aside: 4 - 0.3 = 3.7 m beyond the motion.
  const Eigen::Matrix4d j = check.check(2, 1'100'000, Eigen::Vector3d(5, 4, 0), cov, std::nullopt);
  EXPECT_NEAR(j(0, 0), 0.01 + 3.7 * 3.7, 1e-9);
  EXPECT_NEAR(j(1, 1), 0.01 + 3.7 * 3.7, 1e-9);
  EXPECT_NEAR(j(2, 2), 0.01, 1e-12);
  // Steady afterwards: held, decaying by exp(-dt / 3 s).
  const Eigen::Matrix4d h = check.check(2, 4'100'000, Eigen::Vector3d(5, 4, 0), cov, std::nullopt);
  EXPECT_NEAR(h(0, 0), 0.01 + 3.7 * 3.7 * std::exp(-1.0), 1e-9);
  // Another neighbour is not affected; a forgotten one starts afresh.
  EXPECT_NEAR(check.check(3, 4'100'000, Eigen::Vector3d(0, 9, 0), cov, std::nullopt)(0, 0), 0.01, 1e-12);
  check.forget(2);
  EXPECT_NEAR(check.check(2, 4'200'000, Eigen::Vector3d(-5, 0, 0), cov, std::nullopt)(0, 0), 0.01, 1e-12);
}
