// glint (BSD-3-Clause): reflection-based relative localisation (paper 000, Sec. III, Eqs. 4-21).
//
// Frame of everything here: the observer's gravity-aligned frame G (origin at the camera, x forward
// along the optical axis projected on the horizontal, y left, z up; roll and pitch already removed,
// Eqs. 2-3). The reflecting surface is the plane z = -z_o. Inputs are unit bearings in G (the
// camera model and the pixel -> bearing step live in vision/; this library never sees pixels).
//
// Choices where the paper is garbled or leaves a gap:
//  * Eq. 1 lost its squares: R = (r_s^2 + r_p^2) / 2.
//  * "major"/"minor" swap: the VERTICAL spread of the reflection (p_v) sets the cone's vertical
//    half-angle alpha_r (Eq. 10, an elevation difference), the HORIZONTAL spread (p_h) sets v_r
//    (Eq. 11). We follow the geometry, not the words.
//  * alpha_r^max of Table I is NOT a floor under the measured spread by default
//    (AlphaRMode::kMeasured): a 3-4 deg floor on top of the 3-4 deg direct cone doubles the cones'
//    overlap and with it the range bias at long range (derivation at the top of the .cpp).
//    The measured spread is floored by min_half_width_rad (about half a pixel of the fisheye)
//    instead; Table I's alpha_r^max is used when a frame carries no extents. kFloor gives the
//    other reading.
//  * Eq. 12's end point: its x,y terms move z_m up from r along the reflection axis, so its z must
//    be z_m - z_o (z_m = the transmitter's maximum height above the surface), not z_m.
#pragma once

#include "estimator/reflection_depth.hpp"
#include "geometry/fresnel.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace glint::estimator {

inline constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Reflectance of unpolarised light at a smooth interface (Eq. 1 with its squares restored,
// Snell's law for the transmission angle). Total internal reflection gives 1.
using glint::geometry::fresnelReflectance;  // geometry/fresnel.hpp

// The direct cone's half-widths (alpha_d vertical, v_d horizontal).
enum class DirectConeMode {
  // Default: direct_half_width_rad both ways, the direct bearing's own uncertainty (a pixel of
  // centroid noise, the attitude error, the calibration): a fraction of a degree. The cones'
  // range band scales with alpha_d + alpha_r against their angular gap 2 z_o / R, so Table I's
  // 3-4 deg makes it wider than the range itself beyond ~20 m (derivation in reflection.cpp).
  kMeasured,
  kTable,  // Table I's alpha_d_max_rad / v_d_max_rad (the paper's values)
};

enum class AlphaRMode {
  kMeasured,  // alpha_r = measured vertical spread (>= min_half_width_rad); default
  kFloor,     // alpha_r = max(measured spread, alpha_r_max_rad)
};

// Table I. Default-constructed = indoor experiment 1 (PVC floor).
struct ReflectionParams {
  int samples = 1000;                            // n
  double alpha_r_max_rad = 3.0 * kDegToRad;   // reflection cone, vertical (Table I)
  double alpha_d_max_rad = 4.0 * kDegToRad;   // direct cone, vertical
  double v_d_max_rad = 4.0 * kDegToRad;       // direct cone, horizontal
  double x_max_m = 15.0;                         // x_m: direct cone's extent along x
  double z_max_m = 2.5;                          // z_m: max transmitter height above the surface
  AlphaRMode alpha_r_mode = AlphaRMode::kMeasured;
  // Floor under a measured half-width (both alpha_r and v_r): ~1 px of the BlueFOX fisheye is
  // 0.22 deg near the centre, so a spread "of zero pixels" still means +-half a pixel or so.
  double min_half_width_rad = 0.25 * kDegToRad;
  DirectConeMode direct_mode = DirectConeMode::kMeasured;
  double direct_half_width_rad = 0.5 * kDegToRad;  // DirectConeMode::kMeasured, both ways
  // The direct cone's (vertical, horizontal) half-widths under direct_mode.
  double alphaD() const { return direct_mode == DirectConeMode::kTable ? alpha_d_max_rad : direct_half_width_rad; }
  double vD() const { return direct_mode == DirectConeMode::kTable ? v_d_max_rad : direct_half_width_rad; }

  static ReflectionParams indoor();   // Table I indoor 1-2 (x_m 15 m, z_m 2.5 m)
  static ReflectionParams outdoor();  // Table I outdoor 1/3 (x_m 40 m, z_m 10 m)
};

// One frame's measurement of one transmitter, bearings in G (unit or any positive length).
struct ReflectionMeasurement {
  double z_o_m = 0.0;          // observer camera's height above the surface (> 0)
  Eigen::Vector3d direct;      // b_d, Eq. 2
  bool has_reflection = false;
  Eigen::Vector3d reflection;  // b_r, Eq. 3: the reflection centroid
  // Bearings of the reflection's farthest pixels vertically (p_v) and horizontally (p_h).
  // has_extents = false: the spread is taken from Table I (alpha_r_max_rad both ways).
  bool has_extents = false;
  Eigen::Vector3d reflection_v;
  Eigen::Vector3d reflection_h;
};

// The two finite elliptical cones of Eqs. 9-17, in G.
struct ReflectionCones {
  // Reflection cone (Eq. 13): apex a = mirrored camera, axis d_r through r.
  Eigen::Vector3d apex_m;          // a = (0, 0, -2 z_o), Eq. 9
  Eigen::Vector3d r_m;             // reflection point on the surface, Eq. 6
  Eigen::Vector3d axis_r;          // d_r, unit
  Eigen::Vector3d n1, n2;          // n1: vertical-ish normal (alpha_r), n2: horizontal (v_r)
  double alpha_r_rad = 0.0, v_r_rad = 0.0;
  double l_r_min_m = 0.0, l_r_max_m = 0.0;  // Eq. 18: |a - r| .. |p_r - a|
  // Direct cone (Eq. 15): apex at the camera, axis d_d along b_d.
  Eigen::Vector3d axis_d;          // d_d, unit
  Eigen::Vector3d n3, n4;          // n3: vertical-ish normal (alpha_d), n4: horizontal (v_d)
  double alpha_d_rad = 0.0, v_d_rad = 0.0;
  double l_d_m = 0.0;              // |p_d|, Eq. 17

  // Eq. 13 at one parameter set.
  Eigen::Vector3d reflectionPoint(double gamma_rad, double l_m, double alpha_rad, double v_rad) const;
  // Eqs. 19-21: p (in G) inside the direct cone.
  bool insideDirectCone(const Eigen::Vector3d& p_m) const;
  // The same test against the reflection cone (used by tests).
  bool insideReflectionCone(const Eigen::Vector3d& p_m) const;
};

// Eqs. 4-17. nullopt (and *reason) for NaN/inf, z_o <= 0, zero bearings, a reflection not below
// the horizon, a direct bearing not in front of the camera (x <= 0).
std::optional<ReflectionCones> buildCones(const ReflectionMeasurement& m, const ReflectionParams& p,
                                          std::string* reason = nullptr);

// Eq. 18 then Eqs. 19-21: draws n samples on the reflection cone and appends those inside the
// direct cone to *inliers (cleared first). Returns the number of inliers. The samples' l is drawn
// over the part of [l_r_min, l_r_max] where the reflection cone can reach the direct cone at all
// (a conservative bound, reachableLength): the same inlier distribution as over the whole
// length, with many more of the n samples landing inside.
struct LengthBand {
  double lo_m = 0.0, hi_m = 0.0;
};
LengthBand reachableLength(const ReflectionCones& cones);
int sampleInliers(const ReflectionCones& cones, int n, std::mt19937_64& rng,
                  std::vector<Eigen::Vector3d>* inliers);

// Particle filter (constant velocity, Cauchy kernel). Defaults tuned on the synthetic tracks of
// test/reflection; see the .cpp for what each does.
enum class ObservationSpace {
  // Default. The inliers summarised in (azimuth, elevation, 1/range) seen from the camera, each
  // weighted by 1/range^2. In that space the intersection is symmetric about the truth (the
  // direct-cone test is linear in 1/range), and the 1/range^2 weight turns Eq. 18's samples,
  // uniform along the reflection axis, into samples uniform in 1/range. Removes the range bias
  // of the Cartesian mean (derivation at the top of reflection.cpp).
  kInverseDepth,
  // The paper's literal reading: the inliers' Cartesian mean and scatter.
  kCartesian,
};

struct ParticleFilterParams {
  int particles = 400;
  ObservationSpace observation = ObservationSpace::kInverseDepth;
  double accel_sigma_mps2 = 1.5;      // white-acceleration process noise, per axis
  double init_velocity_sigma_mps = 0.5;
  double init_jitter_m = 0.05;        // spread added to the inliers the filter starts from
  double kernel_scale = 1.0;          // Cauchy scale, in units of the inliers' own spread
  double min_obs_sigma_m = 0.05;      // floor under the inlier cloud's std per axis
  // Frames without a reflection: weight particles by the direct bearing alone (Cauchy kernel on
  // the angular offset, scaled by alpha_d/v_d). false: predict only.
  bool direct_only_likelihood = true;
  double resample_ess_fraction = 0.5;  // resample when ESS < fraction * particles
  // After resampling, jitter positions by roughening * (cloud std per axis) * N^(-1/3) against
  // sample impoverishment on a near-static target.
  double roughening = 0.5;
  double max_dt_s = 1.0;               // a longer gap restarts the filter
  // Sensor resetting: on every frame with inliers, this fraction of the particles is redrawn from
  // the frame's inliers (as the filter starts; velocity from a random particle) before the
  // Cauchy weighting. Without it the cloud, narrow across the line of sight, collapses along it
  // too (the angular kernel drives the resampling), the range kernel then weights every particle
  // alike and the cloud drifts on its velocity: tens of percent of the range beyond 30 m.
  double reset_fraction = 0.02;
  // Time filtering of the estimate's depth beyond what the cloud averages (reflection_depth.hpp):
  // the resetting above makes the cloud's range follow each frame's intersection.
  DepthSmootherParams depth;
};

enum class FrameStatus {
  kUpdated,         // reflection frame with inliers: predict + inlier update
  kDirectOnly,      // no reflection: predict + weak direct-bearing update
  kPredicted,       // predict only (no usable observation this frame)
  kNotInitialized,  // no estimate yet (no reflection frame with inliers so far)
  kRejected,        // bad input (NaN, time going backwards, ...): state untouched, see reason
};

struct PositionEstimate {
  bool valid = false;
  double t_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    // in G
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  // in G
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
};

struct FrameResult {
  FrameStatus status = FrameStatus::kNotInitialized;
  int inliers = 0;
  std::string reason;  // set for kRejected, and for kPredicted when the cones were unusable
  PositionEstimate estimate;
};

// One transmitter's filter. Deterministic for a given seed and input sequence.
class ReflectionEstimator {
 public:
  explicit ReflectionEstimator(const ReflectionParams& params = {},
                               const ParticleFilterParams& pf = {}, std::uint64_t seed = 1);

  FrameResult update(double t_s, const ReflectionMeasurement& m);
  // The last frame's estimate: the cloud's mean and scatter, its range time-filtered (depth).
  PositionEstimate estimate() const;
  bool initialized() const { return initialized_; }
  void reset();

  const ReflectionParams& params() const { return params_; }
  const ParticleFilterParams& filterParams() const { return pf_; }
  // The last frame's inliers (for plots and tests).
  const std::vector<Eigen::Vector3d>& lastInliers() const { return inliers_; }

 private:
  void initFrom(const std::vector<Eigen::Vector3d>& pts);
  void predict(double dt_s);
  void updateInliers(const std::vector<Eigen::Vector3d>& pts);
  void resetFromInliers(const std::vector<Eigen::Vector3d>& pts);
  void updateDirect(const Eigen::Vector3d& b_d);
  void normalizeAndResample();
  PositionEstimate cloudEstimate() const;
  void smoothDepth(FrameStatus status, double z_o_m, PositionEstimate* e);

  ReflectionParams params_;
  ParticleFilterParams pf_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  bool initialized_ = false;
  double t_last_s_ = 0.0;
  bool have_t_ = false;
  std::vector<Eigen::Vector3d> pos_, vel_, scratch_pos_, scratch_vel_;
  std::vector<double> w_;
  std::vector<Eigen::Vector3d> inliers_;
  DepthSmoother depth_;
  PositionEstimate last_;  // estimate() between frames
};

// One filter per transmitter id, each seeded from (seed, id).
class ReflectionTracker {
 public:
  explicit ReflectionTracker(const ReflectionParams& params = {},
                             const ParticleFilterParams& pf = {}, std::uint64_t seed = 1)
      : params_(params), pf_(pf), seed_(seed) {}
  FrameResult update(int id, double t_s, const ReflectionMeasurement& m);
  const ReflectionEstimator* find(int id) const;

 private:
  ReflectionParams params_;
  ParticleFilterParams pf_;
  std::uint64_t seed_;
  std::map<int, ReflectionEstimator> filters_;
};

const char* toString(FrameStatus s);

}  // namespace glint::estimator
