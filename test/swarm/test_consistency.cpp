// The NEES of glint-eval (swarm/consistency.hpp) on estimates with known error statistics: a
// consistent source gives mean 3 and 95 % inside the band, an over-confident one neither; and a
// fusion of two consistent simulated sources (the estimator's fusePair) stays consistent and
// beats both per axis.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <random>

#include "estimator/pose_fusion.hpp"
#include "swarm/camera_match.hpp"
#include "swarm/consistency.hpp"

namespace ev = glint::eval;
namespace ge = glint::estimator;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

Vector3d draw(const Matrix3d& cov, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::LLT<Matrix3d> llt(cov);
  return llt.matrixL() * Vector3d(g(rng), g(rng), g(rng));
}

}  // namespace

TEST(Consistency, PositionNeesKnownValueAndBadCovariances) {
  const Matrix3d P = Vector3d(1.0, 4.0, 0.25).asDiagonal();
  EXPECT_NEAR(*ev::positionNees(Vector3d(1, 2, 0.5), P), 1.0 + 1.0 + 1.0, 1e-12);
  EXPECT_FALSE(ev::positionNees(Vector3d(1, 0, 0), Matrix3d::Zero()));
  Matrix3d neg = P;
  neg(2, 2) = -1;
  EXPECT_FALSE(ev::positionNees(Vector3d(1, 0, 0), neg));
  Matrix3d asym = P;
  asym(0, 1) = 0.5;
  EXPECT_FALSE(ev::positionNees(Vector3d(1, 0, 0), asym));
  EXPECT_FALSE(ev::positionNees(Vector3d(NAN, 0, 0), P));
}

TEST(Consistency, ConsistentSourceInsideTheBandOverconfidentOneNot) {
  std::mt19937_64 rng(5);
  Matrix3d P;
  P << 0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.01;
  ev::NeesAccumulator honest, overconfident, cautious;
  for (int k = 0; k < 20000; ++k) {
    const Vector3d e = draw(P, rng);
    honest.add(e, P);
    overconfident.add(e, P / 10.0);
    cautious.add(e, 10.0 * P);
  }
  const ev::NeesStats h = honest.stats(), o = overconfident.stats(), c = cautious.stats();
  EXPECT_EQ(h.n, 20000);
  EXPECT_NEAR(h.mean, 3.0, 0.1);
  EXPECT_NEAR(h.inside_95, 0.95, 0.01);
  EXPECT_NEAR(h.above_95, 0.025, 0.005);
  EXPECT_NEAR(h.median, 2.366, 0.1);
  EXPECT_TRUE(h.mean_inside_95());
  EXPECT_NEAR(o.mean, 30.0, 1.5);
  EXPECT_FALSE(o.mean_inside_95());
  EXPECT_LT(o.inside_95, 0.5);
  EXPECT_NEAR(c.mean, 0.3, 0.02);
  EXPECT_LT(c.inside_95, 0.8);  // most fall below the band
}

// UWB strong along x (its range), weak across; the reflection strong across (its bearing), weak
// along: the information-weighted fusion is consistent and better than the better source per axis.
TEST(Consistency, FusionOfConsistentSourcesIsConsistentAndBeatsBothPerAxis) {
  std::mt19937_64 rng(11);
  const Vector3d truth(5.0, 1.0, 0.5);
  const Matrix3d Pu = Vector3d(0.01, 0.25, 0.0025).asDiagonal();
  const Matrix3d Pr = Vector3d(0.16, 0.0025, 0.01).asDiagonal();
  ev::NeesAccumulator nees_u, nees_r, nees_f;
  Vector3d mae_u = Vector3d::Zero(), mae_r = Vector3d::Zero(), mae_f = Vector3d::Zero();
  const int n = 5000;
  ge::PoseFusion fusion;
  for (int k = 0; k < n; ++k) {
    ge::UwbInput u;
    u.utime = 1'000'000 + 100'000 * k;
    u.p_m = truth + draw(Pu, rng);
    u.cov.setZero();
    u.cov.topLeftCorner<3, 3>() = Pu;
    u.cov(3, 3) = 0.01;
    ge::ReflectionInput r;
    r.utime = u.utime;
    r.p_m = truth + draw(Pr, rng);
    r.cov_m2 = Pr;
    const ge::FusedPose f = fusion.fuse(1, u, r);
    ASSERT_TRUE(f.valid);
    nees_u.add(u.p_m - truth, Pu);
    nees_r.add(r.p_m - truth, Pr);
    nees_f.add(f.p_m - truth, f.cov.topLeftCorner<3, 3>());
    mae_u += (u.p_m - truth).cwiseAbs() / n;
    mae_r += (r.p_m - truth).cwiseAbs() / n;
    mae_f += (f.p_m - truth).cwiseAbs() / n;
  }
  for (const auto* acc : {&nees_u, &nees_r, &nees_f}) {
    EXPECT_NEAR(acc->stats().mean, 3.0, 0.3);
    EXPECT_GT(acc->stats().inside_95, 0.9);
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(mae_f[a], std::min(mae_u[a], mae_r[a])) << "axis " << a;
  }
}

TEST(Consistency, MatchedComparisonUsesOnlyInstantsWithEverySource) {
  // Two messages of pair (0, 1): the first carries UWB, reflection and fused estimates, the
  // second only UWB and fused (the target out of view). Only the first is compared.
  auto err = [](int64_t msg, ev::Source s, const Vector3d& e) {
    ev::EstimateError x;
    x.msg_utime = msg;
    x.observer = 0;
    x.target = 1;
    x.source = s;
    x.err_local_m = e;
    x.true_local_m = Vector3d(10, 0, 0);
    x.has_cov = true;
    x.cov_m2 = Vector3d(4.0, 1.0, 0.25).asDiagonal();
    return x;
  };
  const std::vector<ev::EstimateError> errors = {
      err(100, ev::Source::kUwb, {1, 2, 0}), err(100, ev::Source::kReflection, {-2, 0.1, 0.5}),
      err(100, ev::Source::kFused, {0.5, 0.1, 0.1}), err(200, ev::Source::kUwb, {9, 9, 9}),
      err(200, ev::Source::kFused, {9, 9, 9})};
  const ev::MatchedComparison m = ev::compareMatched(errors);
  EXPECT_EQ(m.samples, 1);
  ASSERT_EQ(m.sources.size(), 3u);
  EXPECT_TRUE(m.sources.at(ev::Source::kUwb).mae_m.isApprox(Vector3d(1, 2, 0)));
  EXPECT_TRUE(m.sources.at(ev::Source::kReflection).mae_m.isApprox(Vector3d(2, 0.1, 0.5)));
  EXPECT_NEAR(m.sources.at(ev::Source::kFused).mae_norm_m, Vector3d(0.5, 0.1, 0.1).norm(), 1e-12);
  // Per axis e^2 / P_aa; the line of sight along x: depth = x, lateral = y, up = z.
  const ev::AxisConsistency& a = m.sources.at(ev::Source::kReflection).axes;
  EXPECT_TRUE(a.local().isApprox(Vector3d(4.0 / 4.0, 0.01 / 1.0, 0.25 / 0.25)));
  EXPECT_TRUE(a.lineOfSight().isApprox(a.local()));
  EXPECT_EQ(m.sources.at(ev::Source::kFused).nees.n, 1);
}
