// geometry/ against closed forms and brute force: yaw rotations (matrix, derivative, rotZ),
// angle wrapping and interpolation, SplitMix64's published first outputs, the Fresnel
// reflectance (normal incidence, Brewster's angle, grazing, total internal reflection), and the
// line-of-sight frame.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "geometry/fresnel.hpp"
#include "geometry/line_of_sight.hpp"
#include "geometry/rotation.hpp"

using namespace glint::geometry;

TEST(Rotation, YawMatrixRotZAndDerivativeAgree) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int k = 0; k < 200; ++k) {
    const double yaw = u(rng);
    const Eigen::Vector3d v(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d r = yawRotation(yaw);
    EXPECT_NEAR((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((r * v - rotZ(yaw, v)).norm(), 0.0, 1e-12);
    EXPECT_EQ(rotZ(yaw, v).z(), v.z());
    // The derivative against a central difference.
    const double h = 1e-6;
    const Eigen::Matrix3d numeric = (yawRotation(yaw + h) - yawRotation(yaw - h)) / (2 * h);
    EXPECT_NEAR((yawRotationDerivative(yaw) - numeric).norm(), 0.0, 1e-8);
  }
  // A quarter turn takes x to y.
  EXPECT_NEAR((rotZ(kPi / 2, Eigen::Vector3d::UnitX()) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
}

TEST(Rotation, WrapAngleIsInHalfOpenRangeAndKeepsTheDirection) {
  for (double a = -50.0; a <= 50.0; a += 0.037) {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
    const double t = wrapTwoPi(a);
    EXPECT_GE(t, 0.0);
    EXPECT_LT(t, 2 * kPi);
    EXPECT_NEAR(std::cos(t), std::cos(a), 1e-12);
  }
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);     // pi stays
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);    // -pi is pi
  EXPECT_TRUE(std::isnan(wrapAngle(NAN)));   // non-finite passes through
  EXPECT_TRUE(std::isinf(wrapAngle(INFINITY)));
}

TEST(Rotation, LerpAngleTakesTheShorterArc) {
  EXPECT_NEAR(lerpAngle(0.1, 0.3, 0.5), 0.2, 1e-12);
  // Across +-pi: from 170 deg to -170 deg is 20 deg through 180, not 340 back.
  const double a = 170 * kPi / 180, b = -170 * kPi / 180;
  EXPECT_NEAR(wrapAngle(lerpAngle(a, b, 0.5)), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(lerpAngle(a, b, 1.0) - b), 0.0, 1e-12);
  EXPECT_NEAR(lerpAngle(a, b, 0.0), a, 1e-15);
}

TEST(Rotation, SplitMix64GivesTheReferenceSequence) {
  // The generator's state advances by the golden gamma; seed 0's first outputs (Vigna's
  // reference implementation, also in Java's SplittableRandom).
  uint64_t state = 0;
  auto next = [&] {
    const uint64_t out = splitmix64(state);
    state += 0x9E3779B97F4A7C15ull;
    return out;
  };
  EXPECT_EQ(next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(next(), 0x06C45D188009454Full);
  // Stateless and spread: 10 000 consecutive inputs give 10 000 different outputs.
  std::set<uint64_t> seen;
  for (uint64_t k = 0; k < 10000; ++k) seen.insert(splitmix64(k));
  EXPECT_EQ(seen.size(), 10000u);
}

TEST(Fresnel, ClosedFormsAndLimits) {
  const double n = 1.33;  // air to water
  // Normal incidence: ((n1 - n2) / (n1 + n2))^2 for both polarisations.
  EXPECT_NEAR(fresnelReflectance(0.0, 1.0, n), std::pow((1 - n) / (1 + n), 2), 1e-15);
  // Brewster's angle: r_p = 0, so R = r_s^2 / 2, r_s = cos(2 theta_B) there (n1 = 1).
  const double brewster = std::atan(n);
  EXPECT_NEAR(fresnelReflectance(brewster, 1.0, n), 0.5 * std::pow(std::cos(2 * brewster), 2), 1e-12);
  // Grazing: everything is reflected.
  EXPECT_NEAR(fresnelReflectance(kPi / 2 - 1e-9, 1.0, n), 1.0, 1e-6);
  // Rising with the angle from Brewster's to grazing.
  double last = fresnelReflectance(brewster, 1.0, n);
  for (double a = brewster + 0.01; a < kPi / 2; a += 0.01) {
    const double r = fresnelReflectance(a, 1.0, n);
    EXPECT_GT(r, last);
    last = r;
  }
  // From inside the water beyond the critical angle: total internal reflection.
  EXPECT_EQ(fresnelReflectance(std::asin(1.0 / n) + 0.01, n, 1.0), 1.0);
  EXPECT_LT(fresnelReflectance(std::asin(1.0 / n) - 0.05, n, 1.0), 1.0);
}

TEST(LineOfSight, AnOrthonormalFrameAlongThePosition) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d f = lineOfSightBasis(p);
    EXPECT_NEAR((f.transpose() * f - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(f.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((f.col(0) - p.normalized()).norm(), 0.0, 1e-12);  // depth along the sight line
    EXPECT_NEAR(f.col(1).z(), 0.0, 1e-12);                        // lateral is horizontal
  }
  // Level: the third axis is up; straight up and zero do not break it.
  EXPECT_NEAR((lineOfSightBasis({3, 0, 0}).col(2) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(lineOfSightBasis({0, 0, 5}).determinant(), 1.0, 1e-12);
  EXPECT_EQ(lineOfSightBasis(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
}
