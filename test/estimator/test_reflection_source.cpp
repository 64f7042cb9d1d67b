// ReflectionSource (estimator/sources/reflection_source.cpp) on exact bearings of a transmitter
// above a mirror, beside a twin ReflectionTracker fed the same frames: no estimate until a frame
// with a reflection; a refused frame says why; the estimate, its velocity and its covariance are
// the filter's rotated into L_i, the covariance made consistent with the time since the last
// reflection; the estimate near the truth; the timeout to the microsecond.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

#include "estimator/sources/reflection_source.hpp"

namespace ge = glint::estimator;
using ge::SourceReason;

namespace {

constexpr double kZoM = 1.25;  // the camera above the surface
const Eigen::Vector3d kTruthG(5.0, 1.0, 0.3);

Eigen::Vector3d fromAzEl(double az, double el) {
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

// The transmitter's direct bearing and its reflection's centroid (the mirror image's bearing),
// with the reflection's farthest pixels 0.4 deg below and 0.2 deg beside it.
ge::TransmitterView viewOf(const Eigen::Vector3d& p_G, bool with_reflection) {
  ge::TransmitterView v;
  const Eigen::Vector3d mirrored(p_G.x(), p_G.y(), -2.0 * kZoM - p_G.z());
  v.direct = {p_G.normalized()};
  v.measurement.z_o_m = kZoM;
  v.measurement.direct = p_G.normalized();
  v.measurement.has_reflection = with_reflection;
  if (with_reflection) {
    const double az = std::atan2(mirrored.y(), mirrored.x());
    const double el = std::atan2(mirrored.z(), std::hypot(mirrored.x(), mirrored.y()));
    v.measurement.reflection = fromAzEl(az, el);
    v.measurement.has_extents = true;
    v.measurement.reflection_v = fromAzEl(az, el - 0.4 * ge::kDegToRad);
    v.measurement.reflection_h = fromAzEl(az + 0.2 * ge::kDegToRad, el);
  }
  return v;
}

ge::ReflectionSourceParams params() {
  ge::ReflectionSourceParams p;
  p.reflection = ge::ReflectionParams::indoor();
  p.covariance = ge::ReflectionCovarianceParams::indoor();  // the depth grows without reflections
  p.max_age_s = 0.5;
  p.seed = 7;
  return p;
}

int64_t frameUtime(int k) { return 2'000'000 + 33'333LL * k; }

}  // namespace

TEST(ReflectionSourceUnit, NoEstimateUntilAFrameWithAReflection) {
  ge::ReflectionSource src(params());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (int k = 0; k < 5; ++k) EXPECT_EQ(src.update(4, frameUtime(k), viewOf(kTruthG, false), I), "");
  const ge::SourceStatus st = src.status(4, frameUtime(5));
  EXPECT_FALSE(st.valid);
  EXPECT_FALSE(st.gated);
  EXPECT_EQ(st.reason, SourceReason::kNoEstimate);
  EXPECT_FALSE(src.input(4, frameUtime(5)).has_value());
  std::vector<int> ids;
  src.forEachTarget([&](int id) { ids.push_back(id); });
  EXPECT_EQ(ids, std::vector<int>{4});  // in view, without an estimate
  EXPECT_EQ(src.status(5, frameUtime(5)).reason, SourceReason::kNoData);
}

TEST(ReflectionSourceUnit, ARefusedFrameSaysWhyAndChangesNothing) {
  ge::ReflectionSource src(params());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  ge::TransmitterView bad = viewOf(kTruthG, true);
  bad.measurement.z_o_m = -1.0;  // a camera below the surface
  EXPECT_NE(src.update(2, frameUtime(0), bad, I), "");
  ge::SourceStatus st = src.status(2, frameUtime(0));
  EXPECT_FALSE(st.valid);
  EXPECT_TRUE(st.gated);
  EXPECT_EQ(st.reason, SourceReason::kRejected);
  // The next good frames start the filter as if the bad one had not been.
  ge::ReflectionSource clean(params());
  for (int k = 1; k <= 10; ++k) {
    EXPECT_EQ(src.update(2, frameUtime(k), viewOf(kTruthG, true), I), "");
    EXPECT_EQ(clean.update(2, frameUtime(k), viewOf(kTruthG, true), I), "");
  }
  const auto a = src.input(2, frameUtime(10)), b = clean.input(2, frameUtime(10));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->p_m, b->p_m);
  EXPECT_EQ(a->num_measurements, 10);
  // Time going backwards is refused with the estimate kept.
  EXPECT_NE(src.update(2, frameUtime(5), viewOf(kTruthG, true), I), "");
  st = src.status(2, frameUtime(10));
  EXPECT_TRUE(st.valid);
  EXPECT_TRUE(st.gated);
  EXPECT_EQ(st.reason, SourceReason::kRejected);
  EXPECT_EQ(src.input(2, frameUtime(10))->p_m, b->p_m);
}

TEST(ReflectionSourceUnit, TheFiltersEstimateRotatedIntoTheOdometryFrame) {
  const ge::ReflectionSourceParams p = params();
  ge::ReflectionSource src(p);
  ge::ReflectionTracker twin(p.reflection, p.filter, p.seed);  // the same filter, in G
  const Eigen::Matrix3d R_LG = Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ge::FrameResult last;
  int64_t last_reflection_utime = 0;
  const auto check = [&](int k) {
    const auto in = src.input(1, frameUtime(k));
    ASSERT_TRUE(in.has_value());
    ASSERT_TRUE(last.estimate.valid);
    EXPECT_EQ(in->utime, frameUtime(k));
    EXPECT_EQ(in->p_m, (R_LG * last.estimate.position_m).eval());
    EXPECT_TRUE(in->has_velocity);
    EXPECT_EQ(in->v_mps, (R_LG * last.estimate.velocity_mps).eval());
    const double t_no_reflection_s = (frameUtime(k) - last_reflection_utime) * 1e-6;
    const Eigen::Matrix3d cov_G = ge::consistentReflectionCovariance(
        last.estimate.position_m, last.estimate.covariance_m2, kZoM, t_no_reflection_s, p.covariance);
    EXPECT_LT((in->cov_m2 - R_LG * cov_G * R_LG.transpose()).cwiseAbs().maxCoeff(), 1e-15) << "frame " << k;
  };
  // One second of frames with the reflection, then 0.3 s without.
  for (int k = 0; k < 30; ++k) {
    const ge::TransmitterView v = viewOf(kTruthG, true);
    ASSERT_EQ(src.update(1, frameUtime(k), v, R_LG), "");
    last = twin.update(1, frameUtime(k) * 1e-6, v.measurement);
    ASSERT_EQ(last.status, ge::FrameStatus::kUpdated);
    last_reflection_utime = frameUtime(k);
  }
  check(29);
  const auto in = src.input(1, frameUtime(29));
  EXPECT_EQ(in->num_measurements, 30);
  // Near the truth: the bearing within a degree, the range within 10 %.
  const Eigen::Vector3d truth_L = R_LG * kTruthG;
  const double bearing_deg = std::acos(std::clamp(in->p_m.normalized().dot(truth_L.normalized()), -1.0, 1.0)) / ge::kDegToRad;
  EXPECT_LT(bearing_deg, 1.0);
  EXPECT_LT(std::abs(in->p_m.norm() - truth_L.norm()), 0.10 * truth_L.norm()) << in->p_m.transpose();
  const Eigen::Matrix3d with_reflection = in->cov_m2;
  for (int k = 30; k < 39; ++k) {
    const ge::TransmitterView v = viewOf(kTruthG, false);
    ASSERT_EQ(src.update(1, frameUtime(k), v, R_LG), "");
    last = twin.update(1, frameUtime(k) * 1e-6, v.measurement);
    ASSERT_EQ(last.status, ge::FrameStatus::kDirectOnly);
  }
  check(38);
  EXPECT_EQ(src.input(1, frameUtime(38))->num_measurements, 39);
  // 0.3 s without a reflection: the depth (along the line of sight) is less certain.
  const Eigen::Vector3d los = truth_L.normalized();
  EXPECT_GT(los.dot(src.input(1, frameUtime(38))->cov_m2 * los), los.dot(with_reflection * los));
  // The timeout: max_age_s after the estimate's time it is still there, a microsecond later not.
  const int64_t t = frameUtime(38);
  EXPECT_TRUE(src.input(1, t + 500'000).has_value());
  EXPECT_TRUE(src.status(1, t + 500'000).valid);
  EXPECT_FALSE(src.input(1, t + 500'001).has_value());
  const ge::SourceStatus st = src.status(1, t + 500'001);
  EXPECT_FALSE(st.valid);
  EXPECT_EQ(st.reason, SourceReason::kStale);
  EXPECT_NEAR(st.age_s, 0.500001, 1e-9);
}
