#include "estimator/pose_fusion.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

#include "geometry/rotation.hpp"

namespace glint::estimator {

namespace {

// Symmetric, with the position variances floored.
Eigen::Matrix3d regularised(const Eigen::Matrix3d& c, double min_var_m2) {
  Eigen::Matrix3d s = 0.5 * (c + c.transpose());
  for (int a = 0; a < 3; ++a) s(a, a) = std::max(s(a, a), min_var_m2);
  return s;
}

bool usable(const UwbInput& u) { return u.p_m.allFinite() && std::isfinite(u.yaw_rad) && u.cov.allFinite(); }
bool usable(const ReflectionInput& r) { return r.p_m.allFinite() && r.cov_m2.allFinite(); }

FusedPose uwbOnly(const UwbInput& u, double inflation) {
  FusedPose f;
  f.valid = true;
  f.sources = kFusedUwb;
  f.p_m = u.p_m;
  f.yaw_rad = geometry::wrapTwoPi(u.yaw_rad);
  f.cov = 0.5 * (u.cov + u.cov.transpose());
  f.inflation = inflation;
  f.cost = u.cost;
  f.heading_margin = u.heading_margin;
  f.num_measurements = u.num_measurements;
  return f;
}

FusedPose reflectionOnly(const ReflectionInput& r, const Eigen::Matrix3d& cov_m2, double inflation) {
  FusedPose f;
  f.valid = true;
  f.sources = kFusedReflection;
  f.p_m = r.p_m;
  f.yaw_rad = 0.0;  // no heading from the camera: yaw variance pi^2 (as the reflection pose)
  f.cov.topLeftCorner<3, 3>() = cov_m2;
  f.cov(3, 3) = M_PI * M_PI;
  f.inflation = inflation;
  f.num_measurements = r.num_measurements;
  return f;
}

}  // namespace

std::string fusionSourcesName(unsigned sources) {
  std::string name;
  auto add = [&](unsigned bit, const char* what) {
    if ((sources & bit) == 0) return;
    if (!name.empty()) name += "+";
    name += what;
  };
  add(kFusedUwb, "uwb");
  add(kFusedReflection, "reflection");
  add(kFusedRange, "range");
  return name.empty() ? "none" : name;
}

namespace {

// The heading of the fused pose: the UWB's yaw and yaw variance, unchanged, beside the new
// position estimate (p_f, P_f); no position-yaw cross-covariance. (Carrying the yaw through the
// AML pose's position-yaw correlation — the Kalman update of (p, yaw) — made the heading slightly
// worse in scenario fusion: that correlation is not reliable enough to move the heading by.)
void carryYaw(const UwbInput& u, const Eigen::Matrix4d& P, const Eigen::Vector3d& /*p_f*/, const Eigen::Matrix3d& P_f,
              FusedPose* f) {
  f->yaw_rad = geometry::wrapTwoPi(u.yaw_rad);
  f->cov.setZero();
  f->cov.topLeftCorner<3, 3>() = P_f;
  f->cov(3, 3) = P(3, 3);
}

}  // namespace

namespace {

// The reflection estimate skew_s later, along its velocity; the covariance grown by what the
// motion over the skew may add.
ReflectionInput atTime(const ReflectionInput& r_in, double skew_s, const FusionParams& params) {
  ReflectionInput r = r_in;
  const double grow_m = (r.has_velocity ? params.velocity_sigma_mps : params.max_relative_speed_mps) * std::abs(skew_s);
  if (r.has_velocity) r.p_m += r.v_mps * skew_s;
  r.cov_m2 = regularised(r.cov_m2, params.min_variance_m2) + grow_m * grow_m * Eigen::Matrix3d::Identity();
  return r;
}

// The UWB pose dt_s later, along the reflection tracker's relative velocity (the same target's);
// its position covariance grown by what the motion over dt_s may add, its heading kept.
UwbInput uwbAtTime(const UwbInput& u_in, const ReflectionInput& r, double dt_s, const FusionParams& params) {
  UwbInput u = u_in;
  const bool v_ok = r.has_velocity && r.v_mps.allFinite();
  const double grow_m = (v_ok ? params.velocity_sigma_mps : params.max_relative_speed_mps) * std::abs(dt_s);
  if (v_ok) u.p_m += r.v_mps * dt_s;
  u.cov.topLeftCorner<3, 3>() += grow_m * grow_m * Eigen::Matrix3d::Identity();
  u.utime = r.utime;
  return u;
}

// The height alone from the two heights' variances, the horizontal left as the 3-D fusion made
// it; the height's correlations dropped (the fused covariance block-diagonal: horizontal, z).
void heightPerAxis(const UwbInput& u, const Eigen::Matrix4d& P, const Eigen::Matrix3d& R_m2, const ReflectionInput& r,
                   Eigen::Vector3d* p, Eigen::Matrix3d* P_f) {
  const double iu = 1.0 / P(2, 2), ir = 1.0 / R_m2(2, 2);
  if (!(std::isfinite(iu) && std::isfinite(ir) && iu + ir > 0)) return;
  p->z() = (iu * u.p_m.z() + ir * r.p_m.z()) / (iu + ir);
  P_f->row(2).setZero();
  P_f->col(2).setZero();
  (*P_f)(2, 2) = 1.0 / (iu + ir);
}

// Does the reflection's own distance agree with the range? (Decides a gated pair.) The
// reflection's depth is its weak direction (the cones' range band grows with the range); its
// bearing is a direct per-frame measurement. A depth the range contradicts is released to the
// range: the covariance along the line of sight grown by the squared disagreement, the bearing
// kept. True when the reflection may go with the range (it agreed, or its depth was released).
bool releaseDepthToRange(const ReflectionInput& r, const RangeInput& range, double var_range_m2,
                         const FusionParams& params, Eigen::Matrix3d* R_m2) {
  if (!(r.p_m.norm() > 1e-6)) return false;
  const Eigen::Vector3d g = r.p_m.normalized();
  const double var = g.dot(*R_m2 * g) + var_range_m2;
  if (std::abs(r.p_m.norm() - range.range_m) <= params.range_gate_sigma * std::sqrt(var)) return true;
  const double miss_m = r.p_m.norm() - range.range_m;
  *R_m2 += (miss_m * miss_m) * g * g.transpose();
  return true;
}

// The heights alone, on their own variances: the UWB's rests on the range finders
// (uwb_height.hpp), which do not fail with its bearing. A reflection height they contradict (a
// wrong reflection, the cones astray in elevation) is released: its covariance grown by the
// squared disagreement along z and along the line of sight (its distance went with its height),
// its azimuth kept. True when released.
bool releaseHeight(const UwbInput& u, const ReflectionInput& r, const FusionParams& params, Eigen::Matrix3d* R_m2) {
  if (!(params.height_gate_chi2 > 0)) return false;
  const double dz_m = r.p_m.z() - u.p_m.z(), var_dz_m2 = u.cov(2, 2) + (*R_m2)(2, 2);
  if (!(var_dz_m2 > 0 && dz_m * dz_m > params.height_gate_chi2 * var_dz_m2)) return false;
  const Eigen::Vector3d g = r.p_m.norm() > 1e-6 ? Eigen::Vector3d(r.p_m.normalized()) : Eigen::Vector3d::UnitZ();
  *R_m2 += dz_m * dz_m * (Eigen::Vector3d::UnitZ() * Eigen::Vector3d::UnitZ().transpose() + g * g.transpose());
  return true;
}

FusedPose fuseAt(const std::optional<UwbInput>& uwb_in, const ReflectionInput& r, const FusionParams& params,
                 double inflation, const std::optional<RangeInput>& range_in, int64_t t_ref_us) {
  const bool have_u = uwb_in && usable(*uwb_in);
  const bool have_range = range_in && std::isfinite(range_in->range_m) && range_in->range_m > 0 &&
                          std::abs(static_cast<double>(t_ref_us - range_in->utime)) * 1e-6 <= params.max_range_age_s;
  Eigen::Matrix3d R_m2 = r.cov_m2;  // at the UWB time already (atTime)
  const double var_range_m2 = params.range_sigma_m * params.range_sigma_m;

  const bool refl_agrees_with_range = have_range && releaseDepthToRange(r, *range_in, var_range_m2, params, &R_m2);
  const bool height_released = have_u && releaseHeight(*uwb_in, r, params, &R_m2);

  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  double j = 0.0;
  bool use_uwb = have_u, gated = false;
  if (have_u) {
    const UwbInput& u = *uwb_in;
    P = 0.5 * (u.cov + u.cov.transpose());
    P.topLeftCorner<3, 3>() = regularised(P.topLeftCorner<3, 3>(), params.min_variance_m2);
    // Spread guard: both covariances scaled alike (the weights stay, the fused covariance grows).
    P *= inflation;
    R_m2 *= inflation;
    const Eigen::Vector3d d_m = r.p_m - u.p_m;  // disagreement, L_i
    const Eigen::Matrix3d S = P.topLeftCorner<3, 3>() + R_m2;
    j = d_m.dot(S.ldlt().solve(d_m));
    // The gate on the inputs' own covariances (J * inflation): the spread scaling must not open it.
    if (!std::isfinite(j) || j * inflation > params.gate_chi2) {
      gated = true;
      bool keep_uwb;
      if (have_range) keep_uwb = false;  // the reflection's bearing and the range agree: the UWB pose is off
      else keep_uwb = u.cov.topLeftCorner<3, 3>().trace() <= r.cov_m2.trace();
      if (keep_uwb) {
        FusedPose f = uwbOnly(u, inflation);
        f.gated = true;
        f.mahalanobis2 = std::isfinite(j) ? j : 0.0;
        return f;
      }
      use_uwb = false;
      R_m2 /= inflation;  // the reflection alone: its own covariance
    }
  }
  const bool use_range = have_range && refl_agrees_with_range;
  if (!use_uwb && !use_range) {
    FusedPose f = reflectionOnly(r, R_m2, gated ? inflation : 1.0);
    f.gated = gated;
    f.mahalanobis2 = gated && std::isfinite(j) ? j : 0.0;
    if (have_u) carryYaw(*uwb_in, P / inflation, f.p_m, R_m2, &f);  // heading: the UWB's
    return f;
  }

  // Information form: J(p) = |p - p_u|^2_Iu + |p - p_r|^2_Ir + (|p| - r)^2 / var_range.
  Eigen::Matrix3d I_sum = R_m2.inverse();
  Eigen::Vector3d b = I_sum * r.p_m;
  if (use_uwb) {
    const Eigen::Matrix3d Iu = P.topLeftCorner<3, 3>().inverse();
    I_sum += Iu;
    b += Iu * uwb_in->p_m;
  } else if (have_u && (params.keep_gated_uwb_height || height_released) && P(2, 2) > 0.0) {
    // A gated UWB pose failed in bearing (the gate's case); its height rests on the range
    // finders, not on the bearing: kept as a measurement of z alone.
    const double var_z_m2 = P(2, 2) / inflation;
    I_sum(2, 2) += 1.0 / var_z_m2;
    b(2) += uwb_in->p_m.z() / var_z_m2;
  }
  Eigen::Vector3d p = I_sum.ldlt().solve(b);  // the linear fusion
  Eigen::Matrix3d H = I_sum;
  if (use_range) {
    // Gauss-Newton on the range term: |p| ~ g^T p (g = p0/|p0|), so g^T p = r enters linearly.
    // A linear fusion behind the reflection's line of sight (its depth released, the UWB's
    // undetermined) would converge to the mirror image: started on the reflection's bearing then.
    if (p.dot(r.p_m) <= 0.0 && r.p_m.norm() > 1e-6) p = r.p_m;
    for (int it = 0; it < params.gauss_newton_iterations; ++it) {
      if (p.norm() < 1e-6) break;
      const Eigen::Vector3d g = p.normalized();
      H = I_sum + g * g.transpose() / var_range_m2;
      p = H.ldlt().solve(b + g * range_in->range_m / var_range_m2);
    }
  }
  Eigen::Matrix3d P_f = H.inverse();
  if (use_uwb && params.height_per_axis) heightPerAxis(*uwb_in, P, R_m2, r, &p, &P_f);

  FusedPose f;
  f.sources = kFusedReflection | (use_uwb ? kFusedUwb : 0u) | (use_range ? kFusedRange : 0u);
  f.gated = gated;
  f.p_m = p;
  f.mahalanobis2 = std::isfinite(j) ? j : 0.0;
  f.inflation = inflation;
  f.num_measurements = r.num_measurements;
  if (have_u) {
    // The heading is the UWB's (also when its position was gated out: the camera has none).
    carryYaw(*uwb_in, P / inflation, p, P_f, &f);
    f.heading_margin = uwb_in->heading_margin;
    if (use_uwb) f.num_measurements += uwb_in->num_measurements;
  } else {
    f.cov.setZero();
    f.cov.topLeftCorner<3, 3>() = P_f;
    f.yaw_rad = 0.0;
    f.cov(3, 3) = M_PI * M_PI;
  }
  f.cov = 0.5 * (f.cov + f.cov.transpose());
  // The objective at the optimum (the pair's J when the UWB pose is used).
  f.cost = use_uwb ? j : 0.0;
  if (use_range) f.cost += std::pow(p.norm() - range_in->range_m, 2) / var_range_m2;
  f.valid = f.p_m.allFinite() && f.cov.allFinite() && std::isfinite(f.yaw_rad);
  return f;
}

}  // namespace

FusedPose fusePair(const std::optional<UwbInput>& uwb_in, const std::optional<ReflectionInput>& refl_in,
                   const FusionParams& params, double inflation, const std::optional<RangeInput>& range_in) {
  inflation = std::clamp(std::isfinite(inflation) ? inflation : 1.0, 1.0, params.max_inflation);
  const bool have_u = uwb_in && usable(*uwb_in);
  bool have_r = refl_in && usable(*refl_in) && (!refl_in->has_velocity || refl_in->v_mps.allFinite());
  const int64_t t_ref_us = have_u ? uwb_in->utime : (have_r ? refl_in->utime : 0);
  double skew_s = 0.0;  // signed: the UWB time minus the frame time
  if (have_r && have_u) {
    skew_s = static_cast<double>(uwb_in->utime - refl_in->utime) * 1e-6;
    if (std::abs(skew_s) > params.max_skew_s) have_r = false;  // too far to stand for the UWB time
  }
  if (!have_u && !have_r) return {};
  if (!have_r) {
    FusedPose f = uwbOnly(*uwb_in, 1.0);
    f.utime = t_ref_us;
    return f;
  }
  if (have_u && params.fuse_at_camera_time) {
    // At the camera frame's time: the UWB pose moved there, the reflection left as it is.
    const UwbInput u = uwbAtTime(*uwb_in, *refl_in, -skew_s, params);
    FusedPose f = fuseAt(u, atTime(*refl_in, 0.0, params), params, inflation, range_in, refl_in->utime);
    f.utime = refl_in->utime;
    return f;
  }
  FusedPose f = fuseAt(uwb_in, atTime(*refl_in, skew_s, params), params, inflation, range_in, t_ref_us);
  f.utime = t_ref_us;
  return f;
}

FusedPose PoseFusion::fuse(int target_id, const std::optional<UwbInput>& uwb, const std::optional<ReflectionInput>& refl,
                           const std::optional<RangeInput>& range) {
  Track& t = tracks_[target_id];
  const double inflation = std::clamp(t.mean_j / 3.0, 1.0, params_.max_inflation);
  FusedPose f = fusePair(uwb, refl, params_, inflation, range);
  if (uwb && refl && f.mahalanobis2 > 0.0 && !f.gated) {
    // The raw (unscaled) disagreement of the fused pairs enters the running mean: pairs that pass
    // the gate but disagree more than their covariances say (J > 3 on average) scale the fused
    // covariance up by mean(J)/3.
    const double j_raw = f.mahalanobis2 * inflation;
    const double w = 1.0 / std::min(static_cast<double>(++t.pairs), params_.spread_window);
    t.mean_j += w * (j_raw - t.mean_j);
  }
  return f;
}

}  // namespace glint::estimator
