// Geometry of paper 000's Eqs. 1, 4-21: Fresnel reflectance, the mirrored apex, the two cones,
// the inlier test, input rejection.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "estimator/reflection.hpp"

namespace ge = glint::estimator;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = ge::kDegToRad;

// Exact bearings of a transmitter T seen directly and in the surface z = -z_o (frame G).
ge::ReflectionMeasurement exactMeasurement(const Vector3d& t, double z_o, double spread_rad) {
  ge::ReflectionMeasurement m;
  m.z_o_m = z_o;
  m.direct = t.normalized();
  m.has_reflection = true;
  const Vector3d mirrored(t.x(), t.y(), -2.0 * z_o - t.z());
  m.reflection = mirrored.normalized();
  // Extents: the reflection bearing turned down by spread_rad, and sideways by spread_rad/3.
  const double az = std::atan2(mirrored.y(), mirrored.x());
  const double el = std::atan2(mirrored.z(), std::hypot(mirrored.x(), mirrored.y()));
  auto dir = [](double a, double e) {
    return Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  };
  m.has_extents = true;
  m.reflection_v = dir(az, el - spread_rad);
  m.reflection_h = dir(az + spread_rad / 3.0 / std::cos(el), el);
  return m;
}
}  // namespace

TEST(Fresnel, KnownValues) {
  // Normal incidence: ((n1 - n2)/(n1 + n2))^2.
  EXPECT_NEAR(ge::fresnelReflectance(0.0, 1.0, 1.33), std::pow(0.33 / 2.33, 2), 1e-12);
  EXPECT_NEAR(ge::fresnelReflectance(0.0, 1.0, 1.33), 0.02, 0.001);  // water ~2 %
  EXPECT_NEAR(ge::fresnelReflectance(0.0, 1.0, 1.5), 0.04, 1e-12);   // glass / glazed tiles
  // Brewster's angle: r_p = 0, so R = r_s^2 / 2; for n = 1.5, R_s = 0.1479.
  const double brewster = std::atan(1.5);
  EXPECT_NEAR(ge::fresnelReflectance(brewster, 1.0, 1.5), 0.5 * 0.14793, 2e-4);
  // Water at 60 deg, by hand: sin t = 0.8660/1.33 = 0.6511, cos t = 0.7590;
  // r_s = (0.5 - 1.0095)/(0.5 + 1.0095) = -0.3375, r_p = (0.665 - 0.759)/(0.665 + 0.759) = -0.0660;
  // R = (0.1139 + 0.0044)/2 = 0.0591.
  EXPECT_NEAR(ge::fresnelReflectance(60 * kDeg, 1.0, 1.33), 0.0591, 2e-4);
  // Grazing incidence -> total; reflectance grows with the angle of incidence.
  EXPECT_NEAR(ge::fresnelReflectance(89.999 * kDeg, 1.0, 1.54), 1.0, 1e-3);
  double prev = 0.0;
  for (double a = 0; a < 89.5; a += 5) {
    const double r = ge::fresnelReflectance(a * kDeg, 1.0, 1.54);
    EXPECT_GE(r, prev - 0.01) << a;  // the unpolarised mean dips only slightly near Brewster
    prev = std::max(prev, r);
  }
  // From inside water beyond the critical angle (48.8 deg): total internal reflection.
  EXPECT_DOUBLE_EQ(ge::fresnelReflectance(60 * kDeg, 1.33, 1.0), 1.0);
}

TEST(ReflectionCones, MirroredApexAndReflectionPoint) {
  const double z_o = 1.3;
  const Vector3d t(6.0, -1.5, 0.4);
  const auto m = exactMeasurement(t, z_o, 1 * kDeg);
  std::string why;
  const auto c = ge::buildCones(m, ge::ReflectionParams::indoor(), &why);
  ASSERT_TRUE(c) << why;
  EXPECT_TRUE(c->apex_m.isApprox(Vector3d(0, 0, -2 * z_o)));
  // r lies on the surface, on the camera's ray b_r.
  EXPECT_NEAR(c->r_m.z(), -z_o, 1e-12);
  EXPECT_NEAR(c->r_m.normalized().dot(m.reflection), 1.0, 1e-12);
  // The reflection axis from a through r passes through the transmitter (noise free).
  const Vector3d at = t - c->apex_m;
  EXPECT_NEAR(at.normalized().dot(c->axis_r), 1.0, 1e-12);
  EXPECT_NEAR((c->r_m - c->apex_m).normalized().dot(c->axis_r), 1.0, 1e-12);
  // Sampling range: from the surface (l_r,min = |a - r|) up to z_m above it.
  EXPECT_NEAR(c->l_r_min_m, (c->r_m - c->apex_m).norm(), 1e-12);
  const Vector3d top = c->apex_m + c->l_r_max_m * c->axis_r;
  EXPECT_NEAR(top.z(), -z_o + ge::ReflectionParams::indoor().z_max_m, 1e-9);
  // Normals: orthonormal, n2 and n4 horizontal.
  EXPECT_NEAR(c->n1.dot(c->axis_r), 0, 1e-12);
  EXPECT_NEAR(c->n2.dot(c->axis_r), 0, 1e-12);
  EXPECT_NEAR(c->n2.z(), 0, 1e-12);
  EXPECT_GT(c->n1.z(), 0);
  EXPECT_NEAR(c->n4.z(), 0, 1e-12);
  EXPECT_NEAR(c->n3.dot(c->axis_d), 0, 1e-12);
  // Eq. 17: |p_d| = x_m / x_d.
  EXPECT_NEAR(c->l_d_m, 15.0 / m.direct.normalized().x(), 1e-9);
}

TEST(ReflectionCones, VerticalSpreadSetsAlphaHorizontalSetsV) {
  // The text's major/minor are swapped (reflection.hpp); the vertical extent sets alpha_r (n1, in the
  // vertical plane), the horizontal extent v_r (n2, horizontal).
  const Vector3d t(8.0, 1.0, 0.2);
  auto m = exactMeasurement(t, 1.2, 1.5 * kDeg);
  const auto c = ge::buildCones(m, ge::ReflectionParams::indoor());
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->alpha_r_rad, 1.5 * kDeg, 1e-9);
  EXPECT_NEAR(c->v_r_rad, 0.5 * kDeg, 1e-3 * kDeg);
  // A spread below the floor is floored; kFloor puts Table I's alpha_r^max under it.
  m = exactMeasurement(t, 1.2, 0.01 * kDeg);
  auto p = ge::ReflectionParams::indoor();
  EXPECT_NEAR(ge::buildCones(m, p)->alpha_r_rad, p.min_half_width_rad, 1e-12);
  EXPECT_NEAR(ge::buildCones(m, p)->v_r_rad, p.min_half_width_rad, 1e-12);
  p.alpha_r_mode = ge::AlphaRMode::kFloor;
  EXPECT_NEAR(ge::buildCones(m, p)->alpha_r_rad, 3 * kDeg, 1e-12);
  // No extents: Table I's spread both ways.
  m.has_extents = false;
  p.alpha_r_mode = ge::AlphaRMode::kMeasured;
  EXPECT_NEAR(ge::buildCones(m, p)->alpha_r_rad, 3 * kDeg, 1e-12);
  EXPECT_NEAR(ge::buildCones(m, p)->v_r_rad, 3 * kDeg, 1e-12);
}

TEST(ReflectionCones, NoiseFreeIntersectionContainsTruth) {
  std::mt19937_64 rng(7);
  std::vector<Vector3d> inliers;
  for (const Vector3d& t : {Vector3d(2, 0.3, 0.0), Vector3d(5, -1, 0.5), Vector3d(9, 2, -0.3),
                            Vector3d(14, -3, 0.8)}) {
    const auto m = exactMeasurement(t, 1.25, 0.8 * kDeg);
    std::string why;
    const auto c = ge::buildCones(m, ge::ReflectionParams::indoor(), &why);
    ASSERT_TRUE(c) << why;
    EXPECT_TRUE(c->insideDirectCone(t)) << t.transpose();
    EXPECT_TRUE(c->insideReflectionCone(t)) << t.transpose();
    const int n = ge::sampleInliers(*c, 1000, rng, &inliers);
    ASSERT_GT(n, 20) << t.transpose();
    double best = 1e9;
    Vector3d mean = Vector3d::Zero();
    for (const auto& p : inliers) {
      EXPECT_TRUE(c->insideDirectCone(p));
      EXPECT_TRUE(c->insideReflectionCone(p));
      best = std::min(best, (p - t).norm());
      mean += p;
    }
    mean /= n;
    // Some inlier falls within a few cm per metre of range of the truth; the cloud's centre lies
    // within the cones' range band (bias derived in reflection.cpp, ~< 20 % here).
    EXPECT_LT(best, 0.05 * t.norm()) << t.transpose();
    EXPECT_LT((mean - t).norm(), 0.2 * t.norm()) << t.transpose();
  }
}

TEST(ReflectionCones, InlierTestEllipticalCrossSection) {
  ge::ReflectionParams p = ge::ReflectionParams::indoor();
  p.direct_mode = ge::DirectConeMode::kTable;
  p.alpha_d_max_rad = 2 * kDeg;  // vertical narrower than horizontal, to tell the axes apart
  p.v_d_max_rad = 5 * kDeg;
  const auto m = exactMeasurement(Vector3d(6, 0, 0), 1.0, 1 * kDeg);
  const auto c = ge::buildCones(m, p);
  ASSERT_TRUE(c);
  auto at = [](double az, double el, double r) -> Vector3d {
    return r * Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  };
  EXPECT_TRUE(c->insideDirectCone(at(0, 0, 5)));
  EXPECT_TRUE(c->insideDirectCone(at(4.9 * kDeg, 0, 5)));   // horizontal: v_d = 5 deg
  EXPECT_FALSE(c->insideDirectCone(at(5.1 * kDeg, 0, 5)));
  EXPECT_TRUE(c->insideDirectCone(at(0, 1.9 * kDeg, 5)));   // vertical: alpha_d = 2 deg
  EXPECT_FALSE(c->insideDirectCone(at(0, 2.1 * kDeg, 5)));
  EXPECT_FALSE(c->insideDirectCone(at(0, -2.1 * kDeg, 5)));
  // On the ellipse's diagonal: (0.7^2 + 0.7^2) < 1 in, (0.75^2 + 0.75^2) > 1 out.
  EXPECT_TRUE(c->insideDirectCone(at(0.7 * 5 * kDeg, 0.7 * 2 * kDeg, 5)));
  EXPECT_FALSE(c->insideDirectCone(at(0.75 * 5 * kDeg, 0.75 * 2 * kDeg, 5)));
  // Eq. 20: behind the camera and beyond |p_d| = x_m / x_d out.
  EXPECT_FALSE(c->insideDirectCone(at(0, 0, -1)));
  EXPECT_TRUE(c->insideDirectCone(at(0, 0, 14.9)));
  EXPECT_FALSE(c->insideDirectCone(at(0, 0, 15.1)));
}

TEST(ReflectionCones, RejectsBadInputWithReason) {
  const auto good = exactMeasurement(Vector3d(5, 0, 0), 1.0, 1 * kDeg);
  const auto p = ge::ReflectionParams::indoor();
  const double nan = std::nan("");
  auto expectFail = [&](ge::ReflectionMeasurement m, const std::string& needle) {
    std::string why;
    EXPECT_FALSE(ge::buildCones(m, p, &why));
    EXPECT_NE(why.find(needle), std::string::npos) << why;
  };
  auto m = good;
  m.z_o_m = nan;
  expectFail(m, "not finite");
  m = good;
  m.z_o_m = -1;
  expectFail(m, "z_o");
  m = good;
  m.direct.y() = nan;
  expectFail(m, "direct bearing is not finite");
  m = good;
  m.reflection.x() = std::numeric_limits<double>::infinity();
  expectFail(m, "reflection bearing is not finite");
  m = good;
  m.reflection_v.z() = nan;
  expectFail(m, "extent");
  m = good;
  m.reflection.z() = 0.1;  // above the horizon: no surface point
  expectFail(m, "below the horizon");
  m = good;
  m.direct = Vector3d(-1, 0, 0);
  expectFail(m, "in front");
  m = good;
  m.has_reflection = false;
  expectFail(m, "no reflection");
}
