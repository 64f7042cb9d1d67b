// The particle filter (constant velocity, Cauchy kernel) on pixel tracks through the real
// calibration: convergence on a static and a moving transmitter, frames without a reflection,
// determinism, rejected input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>

#include "calib_path.hpp"
#include "estimator/reflection.hpp"
#include "synth.hpp"

namespace ge = glint::estimator;
namespace gt = glint::test;
using Eigen::Vector3d;

namespace {
const glint::vision::OcamModel& model() {
  static const auto m = glint::vision::OcamModel::fromFile(gt::defaultCalib());
  return m;
}
}  // namespace

TEST(ReflectionFilter, ConvergesOnStaticTransmitter) {
  gt::SynthSetup s;  // indoor: z_o 1.25 m, 1 deg slopes, 0.3 px noise
  std::mt19937_64 noise(3);
  ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, 11);
  const Vector3d truth(5.0, 0.8, 0.2);
  ge::FrameResult res;
  double trace_first = 0;
  for (int k = 0; k < 120; ++k) {  // 2 s at 60 Hz
    const auto f = gt::synthFrame(model(), s, k / 60.0, truth, noise);
    ASSERT_TRUE(f.has_reflection);
    res = est.update(f.t_s, gt::toMeasurement(model(), f));
    ASSERT_EQ(res.status, ge::FrameStatus::kUpdated) << res.reason;
    ASSERT_TRUE(res.estimate.valid);
    if (k == 0) trace_first = res.estimate.covariance_m2.trace();
  }
  const Vector3d err = res.estimate.position_m - truth;
  // At 5 m the cones' range band is about +-0.4 m (alpha_d 4 deg against a 29 deg gap); the
  // filter settles inside it, laterally and vertically within a few cm per metre.
  EXPECT_LT(std::abs(err.x()), 0.5) << err.transpose();
  EXPECT_LT(std::abs(err.y()), 0.15) << err.transpose();
  EXPECT_LT(std::abs(err.z()), 0.10) << err.transpose();
  EXPECT_LT(res.estimate.velocity_mps.norm(), 0.5);
  // Covariance: symmetric positive definite, and tighter than the first frame's cloud.
  const Eigen::Matrix3d& c = res.estimate.covariance_m2;
  EXPECT_TRUE(c.isApprox(c.transpose()));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvalues().minCoeff(), 0.0);
  EXPECT_LT(c.trace(), trace_first);
}

TEST(ReflectionFilter, TracksMovingTransmitter) {
  gt::SynthSetup s;
  std::mt19937_64 noise(5);
  ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, 12);
  // Crossing sideways at 1 m/s and receding at 0.5 m/s, from (4, -2, 0.3).
  const Vector3d v(0.5, 1.0, 0.0);
  double sum_abs_y = 0;
  int n = 0;
  ge::FrameResult res;
  for (int k = 0; k < 240; ++k) {  // 4 s
    const double t = k / 60.0;
    const Vector3d truth = Vector3d(4, -2, 0.3) + v * t;
    const auto f = gt::synthFrame(model(), s, t, truth, noise);
    res = est.update(t, gt::toMeasurement(model(), f));
    ASSERT_NE(res.status, ge::FrameStatus::kRejected) << res.reason;
    if (t > 1.0) {
      const Vector3d e = res.estimate.position_m - truth;
      EXPECT_LT(std::abs(e.x()), 0.12 * truth.x() + 0.2) << "t=" << t;
      sum_abs_y += std::abs(e.y());
      ++n;
    }
  }
  EXPECT_LT(sum_abs_y / n, 0.15);
  // The constant-velocity state picks up the motion (the range band makes vx noisier).
  EXPECT_NEAR(res.estimate.velocity_mps.y(), v.y(), 0.35);
  EXPECT_NEAR(res.estimate.velocity_mps.x(), v.x(), 0.6);
}

TEST(ReflectionFilter, FramesWithoutReflectionPredictAndFollowTheBearing) {
  gt::SynthSetup s;
  std::mt19937_64 noise(9);
  ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, 13);
  // Before any reflection: no estimate.
  auto f0 = gt::synthFrame(model(), s, 0.0, Vector3d(5, 0, 0.2), noise);
  f0.has_reflection = false;
  auto res = est.update(0.0, gt::toMeasurement(model(), f0));
  EXPECT_EQ(res.status, ge::FrameStatus::kNotInitialized);
  EXPECT_FALSE(res.estimate.valid);
  // One second with reflections, one second without while the transmitter moves sideways.
  Vector3d truth(5, 0, 0.2);
  for (int k = 1; k <= 120; ++k) {
    const double t = k / 60.0;
    if (k > 60) truth.y() = 0.6 * (t - 1.0);  // 0.6 m/s to the left
    auto f = gt::synthFrame(model(), s, t, truth, noise);
    f.has_reflection = k <= 60;
    res = est.update(t, gt::toMeasurement(model(), f));
    EXPECT_EQ(res.status, k <= 60 ? ge::FrameStatus::kUpdated : ge::FrameStatus::kDirectOnly);
  }
  // The bearing is held by the weak direct likelihood, the range by the motion model.
  const Vector3d e = res.estimate.position_m;
  const double bearing_err = std::acos(std::min(1.0, e.normalized().dot(truth.normalized())));
  EXPECT_LT(bearing_err, 3.0 * ge::kDegToRad);
  EXPECT_NEAR(e.norm(), truth.norm(), 0.8);

  // Predict-only mode keeps the estimate but does not pull it to the bearing.
  ge::ParticleFilterParams pf;
  pf.direct_only_likelihood = false;
  ge::ReflectionEstimator est2(ge::ReflectionParams::indoor(), pf, 13);
  auto f = gt::synthFrame(model(), s, 0.0, Vector3d(5, 0, 0.2), noise);
  est2.update(0.0, gt::toMeasurement(model(), f));
  f.has_reflection = false;
  EXPECT_EQ(est2.update(0.1, gt::toMeasurement(model(), f)).status, ge::FrameStatus::kPredicted);
}

TEST(ReflectionFilter, DeterministicUnderSeed) {
  gt::SynthSetup s;
  auto run = [&](std::uint64_t seed) {
    std::mt19937_64 noise(21);
    ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, seed);
    Vector3d last;
    for (int k = 0; k < 30; ++k) {
      const auto f = gt::synthFrame(model(), s, k / 60.0, Vector3d(6, 1, 0), noise);
      last = est.update(f.t_s, gt::toMeasurement(model(), f)).estimate.position_m;
    }
    return last;
  };
  EXPECT_EQ(run(4), run(4));
  EXPECT_NE(run(4), run(5));
  // reset() restarts the same sequence.
  ge::ReflectionEstimator a(ge::ReflectionParams::indoor(), {}, 4);
  std::mt19937_64 noise(21);
  const auto f = gt::synthFrame(model(), s, 0.0, Vector3d(6, 1, 0), noise);
  const auto m = gt::toMeasurement(model(), f);
  const Vector3d p1 = a.update(0.0, m).estimate.position_m;
  a.reset();
  EXPECT_EQ(a.update(0.0, m).estimate.position_m, p1);
}

TEST(ReflectionFilter, RejectsNaNAndTimeGoingBackwards) {
  gt::SynthSetup s;
  std::mt19937_64 noise(1);
  ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, 2);
  const auto f = gt::synthFrame(model(), s, 1.0, Vector3d(4, 0, 0), noise);
  const auto good = gt::toMeasurement(model(), f);
  ASSERT_EQ(est.update(1.0, good).status, ge::FrameStatus::kUpdated);
  const Vector3d before = est.estimate().position_m;
  auto m = good;
  m.direct.x() = std::nan("");
  auto r = est.update(1.1, m);
  EXPECT_EQ(r.status, ge::FrameStatus::kRejected);
  EXPECT_NE(r.reason.find("not finite"), std::string::npos) << r.reason;
  m = good;
  m.z_o_m = std::nan("");
  EXPECT_EQ(est.update(1.1, m).status, ge::FrameStatus::kRejected);
  m = good;
  m.reflection_h.y() = std::nan("");
  EXPECT_EQ(est.update(1.1, m).status, ge::FrameStatus::kRejected);
  EXPECT_EQ(est.update(std::nan(""), good).status, ge::FrameStatus::kRejected);
  r = est.update(0.5, good);
  EXPECT_EQ(r.status, ge::FrameStatus::kRejected);
  EXPECT_EQ(r.reason, "time went backwards");
  EXPECT_EQ(est.estimate().position_m, before);  // rejected frames leave the state alone
  // Geometrically unusable reflection (above the horizon): not rejected, the direct bearing is used.
  m = good;
  m.reflection.z() = 0.2;
  r = est.update(1.2, m);
  EXPECT_EQ(r.status, ge::FrameStatus::kDirectOnly);
  EXPECT_NE(r.reason.find("horizon"), std::string::npos) << r.reason;
}

TEST(ReflectionTracker, OneFilterPerTransmitter) {
  gt::SynthSetup s;
  std::mt19937_64 noise(1);
  ge::ReflectionTracker tr(ge::ReflectionParams::indoor(), {}, 99);
  const Vector3d a(4, 1, 0), b(7, -2, 0.5);
  for (int k = 0; k < 60; ++k) {
    const double t = k / 60.0;
    tr.update(1, t, gt::toMeasurement(model(), gt::synthFrame(model(), s, t, a, noise)));
    tr.update(2, t, gt::toMeasurement(model(), gt::synthFrame(model(), s, t, b, noise)));
  }
  ASSERT_TRUE(tr.find(1) && tr.find(2));
  EXPECT_EQ(tr.find(3), nullptr);
  EXPECT_LT((tr.find(1)->estimate().position_m - a).norm(), 0.6);
  EXPECT_LT((tr.find(2)->estimate().position_m - b).norm(), 1.0);
}
