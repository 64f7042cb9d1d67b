// Fusion of the UWB relative pose and the camera's reflection estimate of one neighbour. No LCM:
// plain Eigen in, plain Eigen out.
//
// Both inputs are in the observer's odometry frame L_i (gravity aligned, origin at the observer):
//  - UWB (paper 001): position p_u and yaw, 4x4 covariance over (x, y, z, yaw) [m^2, rad^2];
//  - reflection (paper 000): position p_r, 3x3 covariance [m^2]; no heading.
// The position is the information-weighted combination P = (P_u^-1 + P_r^-1)^-1,
// p = P (P_u^-1 p_u + P_r^-1 p_r) (the Kalman update of the UWB position by the reflection as a
// direct measurement); the heading and its variance stay the UWB's (the camera has none; the
// position-yaw cross-covariance is dropped, see carryYaw). Its objective at the optimum,
//   J = |p - p_u|^2_{P_u^-1} + |p - p_r|^2_{P_r^-1} = d^T (P_u + P_r)^-1 d,  d = p_r - p_u,
// is the disagreement's squared Mahalanobis distance (the "cost" of the fused pose).
//
// The UWB range to the neighbour (median of the observer's latest ranges with it), when given,
// is a third likelihood term (|p| - r)^2 / sigma_r^2, beside the UWB pose's: it fixes the reflection's weak direction, the depth along its line of
// sight, while the reflection fixes the bearing. Solved by Gauss-Newton (a few iterations, from
// the linear fusion); the range is counted a second time next to the UWB pose (which rests on
// ranges too), so sigma_r is set wider than the ranging noise.
//
// Guards against overconfident covariances:
//  - time: everything is combined at the camera frame's time (fuse_at_camera_time): the UWB pose
//    (a joint pose refers to t_N, up to 0.5 s before the message time) is moved there along the
//    reflection tracker's velocity, its position covariance grown by (velocity_sigma * skew)^2
//    (without a velocity: left in place, grown by (max relative speed * skew)^2). The motion's
//    uncertainty goes to the coarser source: moved the other way (the reflection to the UWB
//    time, as before), 3 cm of it over 0.3 s swamped the reflection's 5 mm height indoors and
//    gave the UWB's height a weight it does not have;
//  - observed spread: a per-neighbour running mean of J over the fused (not gated) pairs
//    (expected 3 for consistent inputs); when larger, both input covariances are scaled by
//    mean(J)/3 (capped), so the fused covariance covers the disagreement the two sources show;
//  - gate: J (on the inputs' own covariances, not the scaled ones: the scaling must not let a
//    wrong pose in) above a chi-square(3) threshold means the two disagree; the
//    UWB pose is dropped or the reflection is: with a range, the UWB pose is dropped (it is
//    fitted to the ranges, so its failure — a wrong bearing/heading before convergence or after a
//    flip — is invisible in the range, whereas the reflection's bearing is a direct per-frame
//    measurement) unless the reflection's own distance disagrees with the range (> range_gate_sigma);
//    without a range, the source whose covariance has the smaller trace is kept, unchanged;
//  - height check (before the gate): the two heights alone beyond chi-square(1)
//    (height_gate_chi2) on their own variances release the reflection's height: its covariance
//    grown by the squared disagreement along z and along its line of sight, its azimuth kept
//    (and the UWB height kept as a z measurement should the UWB pose be gated after all). The
//    UWB height rests on the range finders (its variance from their residuals,
//    sources/uwb_height.hpp), which do not fail with the UWB's bearing; a reflection off in
//    height at the right distance (a wrong reflection, the cones astray in elevation; metres of
//    height error at 4 m in scenario fusion) is what the range cannot see. Dropping such a
//    reflection whole lost its bearing to the UWB's, metres off over water.
// Height per axis (height_per_axis): the fused z is the information-weighted mean of the two z
// alone (their variances), not of the 3-D fusion. Over water the reflection's covariance is its
// particle cloud stretched 200 times along the long axis (reflection_covariance.hpp): the
// height-depth correlation that stretching makes is not reliable enough to move the height by
// (the UWB's, from the range finders, is within centimetres); the 3-D fusion moves the fused
// height past the UWB's, the per-axis one keeps it close (figures: docs/estimator-tuning.md).
// One source missing (no reflection in view / too old, UWB invalid or stale): the other passes
// through unchanged; the result says which sources it used (FusionSources). Deterministic.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace glint::estimator {

// The UWB relative pose of one neighbour, frame L_i.
struct UwbInput {
  int64_t utime = 0;                                   // µs, time the estimate refers to
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();       // neighbour position in L_i
  double yaw_rad = 0.0;                                // heading of L_tgt in L_i
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity();   // (x, y, z, yaw), m^2 / rad^2
  double cost = 0.0;                                   // UWB estimator objective
  double heading_margin = 0.0;
  int num_measurements = 0;
};

// The reflection estimate of one neighbour, frame L_i.
struct ReflectionInput {
  int64_t utime = 0;                                   // µs, time of the camera frame
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();       // neighbour position in L_i
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Identity();
  int num_measurements = 0;
  bool has_velocity = false;                           // the tracker's velocity, L_i: moves p_m to the UWB time
  Eigen::Vector3d v_mps = Eigen::Vector3d::Zero();
};

// The UWB range to the neighbour (observer's own ranging), m.
struct RangeInput {
  int64_t utime = 0;   // µs
  double range_m = 0.0;
};

// kFusedUwb: the UWB pose; kFusedRange: the UWB range term; kFusedReflection: the reflection.
enum FusionSources : unsigned { kFusedNone = 0u, kFusedUwb = 1u, kFusedReflection = 2u, kFusedRange = 4u };
std::string fusionSourcesName(unsigned sources);  // "none", "uwb", "reflection+range", "uwb+reflection+range", ...

struct FusionParams {
  double max_relative_speed_mps = 2.0;  // time alignment of the reflection to the UWB time (no velocity)
  double velocity_sigma_mps = 0.1;      // ... with the tracker's velocity: its error over the skew
  double max_skew_s = 0.5;              // reflection older than this: not fused
  double gate_chi2 = 16.27;             // chi-square, 3 dof, p = 0.999
  double height_gate_chi2 = 10.83;      // the heights alone: chi-square, 1 dof, p = 0.999 (<= 0: no check)
  double spread_window = 50.0;          // running mean of J over about this many pairs
  double max_inflation = 25.0;          // cap of the spread scaling of the covariances
  double min_variance_m2 = 1e-4;        // floor on each input's position variances (1 cm)
  double range_sigma_m = 0.2;           // range term (wider than the ranging noise: double counted)
  double range_gate_sigma = 4.0;        // reflection distance vs range, in combined sigmas
  double max_range_age_s = 0.5;         // older range: not used
  int gauss_newton_iterations = 5;
  bool keep_gated_uwb_height = false;   // a gated UWB pose still gives the height (its z variance)
  bool fuse_at_camera_time = true;      // combine at the camera frame's time (else at the UWB pose's)
  bool height_per_axis = true;          // the fused height from the two heights alone (see above)
};

struct FusedPose {
  bool valid = false;
  int64_t utime = 0;              // µs, the time the estimate refers to (the camera frame's when fused, else the source's)
  unsigned sources = kFusedNone;  // which inputs the estimate rests on (FusionSources bits)
  bool gated = false;             // both were present but disagreed: one was dropped
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();      // frame L_i
  double yaw_rad = 0.0;  // [0, 2pi): the UWB's (carried through the fusion); 0, variance pi^2 if no UWB pose
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();      // (x, y, z, yaw)
  double mahalanobis2 = 0.0;      // J of the pair (0 if a single source)
  double inflation = 1.0;         // spread scaling applied to the input covariances
  double cost = 0.0;              // J when fused, the UWB cost when UWB alone, 0 reflection alone
  double heading_margin = 0.0;    // the UWB's (0 without UWB)
  int num_measurements = 0;       // sum over the used sources
};

// One fusion of a pair (either may be missing). `inflation` >= 1 scales both input covariances
// (the spread guard); the time alignment is applied here.
// The range term is used only together with the reflection (the UWB pose alone already rests on it).
FusedPose fusePair(const std::optional<UwbInput>& uwb, const std::optional<ReflectionInput>& refl,
                   const FusionParams& params, double inflation = 1.0,
                   const std::optional<RangeInput>& range = std::nullopt);

// Per-neighbour state (the running spread) around fusePair.
class PoseFusion {
 public:
  explicit PoseFusion(FusionParams params = {}) : params_(params) {}
  FusedPose fuse(int target_id, const std::optional<UwbInput>& uwb, const std::optional<ReflectionInput>& refl,
                 const std::optional<RangeInput>& range = std::nullopt);
  const FusionParams& params() const { return params_; }
  void forget(int target_id) { tracks_.erase(target_id); }

 private:
  struct Track {
    double mean_j = 3.0;  // running mean of J (prior: consistent)
    int pairs = 0;
  };
  FusionParams params_;
  std::map<int, Track> tracks_;
};

}  // namespace glint::estimator
