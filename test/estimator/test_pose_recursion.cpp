// estimator/pose_recursion.hpp: the recursive objective of the range-only estimator against a
// brute-force evaluation -- f_{k+1}(s) = w_{k+1}^2 + alpha f_k(A s + b) for random objectives and
// steps, and after many steps sum_k alpha^(N-k) w_k(s)^2 with every w_k chained back from s by
// hand; zero at the true pose and heading on exact ranges, positive at a wrong heading; the height
// term; the per-heading oracle class.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "estimator/pose_recursion.hpp"

using namespace glint::estimator;

namespace {
double f(const HeadingObjective& o, const Eigen::Vector4d& s) { return s.dot(o.Q * s) - 2.0 * o.c.dot(s) + o.e; }

// s_k from s_{k+1}: p_k = p + u and the linearised residual w_k (the header's formula).
Eigen::Vector4d back(const Eigen::Vector4d& s, const Eigen::Vector3d& u, double d_prev, double d_new) {
  const Eigen::Vector3d p = s.head<3>();
  const double w = -u.dot(p) / d_prev + (d_new / d_prev) * s(3) - (u.squaredNorm() + d_new * d_new - d_prev * d_prev) / (2 * d_prev);
  Eigen::Vector4d out;
  out << p + u, w;
  return out;
}

Eigen::Vector4d randomVec(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return Eigen::Vector4d(n(rng), n(rng), n(rng), n(rng));
}
}  // namespace

TEST(PoseRecursion, ResetIsTheFirstResidualSquared) {
  HeadingObjective o;
  o.Q.setConstant(3.0);
  o.c.setConstant(1.0);
  o.e = 7.0;
  resetObjective(o);
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Q(3, 3) = 1.0;
  EXPECT_EQ(o.Q, Q);
  EXPECT_TRUE(o.c.isZero());
  EXPECT_EQ(o.e, 0.0);
  EXPECT_DOUBLE_EQ(f(o, Eigen::Vector4d(4, -2, 1, 0.5)), 0.25);
}

TEST(PoseRecursion, OneStepIsSubstitutionOfTheLinearisedResidual) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.05, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // A random symmetric PSD objective (any f_k the recursion may hold).
    Eigen::Matrix4d M;
    for (int k = 0; k < 4; ++k) M.col(k) = randomVec(rng, 1.0);
    HeadingObjective o;
    o.Q = M * M.transpose();
    o.c = randomVec(rng, 1.0);
    o.e = 5.0 * u01(rng);
    const HeadingObjective old = o;
    const Eigen::Vector3d u = randomVec(rng, 0.5).head<3>();
    const double d_prev = 1.0 + 5.0 * u01(rng), d_new = 1.0 + 5.0 * u01(rng), alpha = u01(rng);
    propagateObjective(o, u, d_prev, d_new, alpha);
    EXPECT_TRUE(o.Q.isApprox(o.Q.transpose(), 1e-12));
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector4d s = randomVec(rng, 2.0);
      const double expected = s(3) * s(3) + alpha * f(old, back(s, u, d_prev, d_new));
      EXPECT_NEAR(f(o, s), expected, 1e-9 * (1.0 + std::abs(expected))) << trial;
    }
    if (HasFailure()) break;
  }
}

TEST(PoseRecursion, ManyStepsAreTheForgettingSumOfSquaredResiduals) {
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 0.3);
  const int N = 40;
  const double alpha = 0.93;
  std::vector<Eigen::Vector3d> us;
  std::vector<double> ds = {4.0};
  HeadingObjective o;
  resetObjective(o);
  for (int k = 1; k < N; ++k) {
    us.emplace_back(n(rng), n(rng), 0.2 * n(rng));
    ds.push_back(std::max(0.5, ds.back() + n(rng)));
    propagateObjective(o, us.back(), ds[k - 1], ds[k], alpha);
  }
  // Each start s_N: w_N^2 + alpha w_{N-1}^2 + ..., each s_{k-1} from s_k.
  for (int t = 0; t < 10; ++t) {
    const Eigen::Vector4d sN = randomVec(rng, 3.0);
    Eigen::Vector4d s = sN;
    double sum = s(3) * s(3), weight = 1.0;
    for (int k = N - 1; k >= 1; --k) {
      s = back(s, us[k - 1], ds[k - 1], ds[k]);
      weight *= alpha;
      sum += weight * s(3) * s(3);
    }
    EXPECT_NEAR(f(o, sN), sum, 1e-8 * (1.0 + sum)) << t;
  }
}

TEST(PoseRecursion, ExactRangesGiveZeroAtTheTruthOnly) {
  // j circles i's frame; j's frame is rotated by psi_true; exact ranges.
  const double psi_true = 0.7, tau = 5.0, dt = 0.1;
  std::vector<double> yaws;
  for (int k = 0; k < 36; ++k) yaws.push_back(k * 2 * M_PI / 36);
  yaws.push_back(psi_true);
  BruteForceHeadingRecursion rec(yaws, tau);
  auto pi = [](double t) { return Eigen::Vector3d(0.3 * t, 0.1 * std::sin(t), 1.0 + 0.05 * t); };
  auto pj = [](double t) { return Eigen::Vector3d(4.0 + std::cos(0.8 * t), 2.0 * std::sin(0.5 * t), 1.5 - 0.1 * t); };
  const Eigen::Matrix3d Rt = glint::geometry::yawRotation(psi_true);
  rec.start(0.0, (pj(0) - pi(0)).norm());
  for (int k = 1; k <= 60; ++k) {
    const double t0 = (k - 1) * dt, t1 = k * dt;
    const Eigen::Vector3d disp_i = pi(t1) - pi(t0);
    const Eigen::Vector3d disp_j = Rt.transpose() * (pj(t1) - pj(t0));  // in j's own frame
    rec.step(t1, disp_i, disp_j, (pj(t1) - pi(t1)).norm());
  }
  EXPECT_DOUBLE_EQ(rec.latestRange(), (pj(6.0) - pi(6.0)).norm());
  ASSERT_EQ(rec.size(), yaws.size());
  EXPECT_EQ(rec.yaw(36), psi_true);
  Eigen::Vector4d truth;
  truth << pj(6.0) - pi(6.0), 0.0;
  const double at_truth = f(rec.objective(36), truth);
  EXPECT_NEAR(at_truth, 0.0, 1e-9);
  // The minimum over s of each heading's objective: -c^T Q^-1 c + e (Q positive definite here).
  auto minimum = [](const HeadingObjective& o) { return o.e - o.c.dot(o.Q.ldlt().solve(o.c)); };
  EXPECT_NEAR(minimum(rec.objective(36)), 0.0, 1e-6);
  for (size_t k = 0; k < 36; ++k) {
    const double dpsi = std::remainder(yaws[k] - psi_true, 2 * M_PI);
    if (std::abs(dpsi) > 0.3) {
      EXPECT_GT(minimum(rec.objective(k)), 1e-3) << yaws[k];
    }
  }
}

TEST(PoseRecursion, HeightTermAddsWeightedSquare) {
  std::mt19937 rng(2);
  HeadingObjective o;
  resetObjective(o);
  propagateObjective(o, Eigen::Vector3d(0.2, -0.1, 0.05), 3.0, 3.1, 0.9);
  const HeadingObjective old = o;
  addHeightTerm(o, 0.75, 400.0);
  for (int t = 0; t < 20; ++t) {
    const Eigen::Vector4d s = randomVec(rng, 2.0);
    EXPECT_NEAR(f(o, s), f(old, s) + 400.0 * std::pow(s(2) - 0.75, 2), 1e-9 * (1 + f(o, s)));
  }
  addHeightTerm(o, 0.0, 0.0);  // weight 0: no change
  EXPECT_EQ(o.Q(2, 2), old.Q(2, 2) + 400.0);
}

TEST(PoseRecursion, OracleForgetsByElapsedTime) {
  // Two steps of different length: alpha = exp(-dt/tau) each, exactly as propagateObjective by hand.
  BruteForceHeadingRecursion rec({0.0, 1.0}, 2.0);
  rec.start(10.0, 3.0);
  rec.step(10.5, Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0.1, 0), 3.05);
  rec.step(11.5, Eigen::Vector3d(0, 0.2, 0), Eigen::Vector3d(0.1, 0, 0), 2.9);
  for (size_t k = 0; k < 2; ++k) {
    HeadingObjective o;
    resetObjective(o);
    const Eigen::Matrix3d R = glint::geometry::yawRotation(rec.yaw(k));
    propagateObjective(o, Eigen::Vector3d(0.1, 0, 0) - R * Eigen::Vector3d(0, 0.1, 0), 3.0, 3.05, std::exp(-0.25));
    propagateObjective(o, Eigen::Vector3d(0, 0.2, 0) - R * Eigen::Vector3d(0.1, 0, 0), 3.05, 2.9, std::exp(-0.5));
    EXPECT_TRUE(rec.objective(k).Q.isApprox(o.Q, 1e-14));
    EXPECT_TRUE(rec.objective(k).c.isApprox(o.c, 1e-14));
    EXPECT_NEAR(rec.objective(k).e, o.e, 1e-14);
  }
  EXPECT_EQ(rec.latestRange(), 2.9);
}
