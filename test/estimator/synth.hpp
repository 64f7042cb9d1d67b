// Synthetic pixel tracks for the reflection estimator: known geometry through a real calibration.
//
// Observer camera at the origin of its gravity frame G (x forward, y left, z up), surface z = -z_o.
// The direct blob is the transmitter T projected with world2cam; the reflection centroid is its
// mirror image T' = (x, y, -2 z_o - z) projected the same way (the ray camera -> T' crosses the
// surface at the specular point). Pixel noise on both centroids.
//
// The reflection's spread, from a Gaussian slope distribution of std sigma_s (a facet tilted by s
// turns the reflected ray by 2 s). Along the viewing direction, moving the surface point changes
// the camera ray's depression beta and the ray to the transmitter together; at the specular point
// d(beta - beta_t)/d(beta) = 1 + z_o / H_t (H_t: transmitter height above the surface), so facets
// up to k sigma_s light a band of half-width 2 k sigma_s H_t / (H_t + z_o) in elevation,
// independent of range. Across it, a sideways tilt turns a grazing ray by only about
// 2 s sin(beta): the spot is elongated vertically, as the paper observes. The farthest lit pixels
// are whole pixels, so p_v and p_h are rounded.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "estimator/reflection.hpp"
#include "vision/camera_frames.hpp"
#include "vision/ocam_model.hpp"

namespace glint::test {

struct SynthSetup {
  double z_o_m = 1.25;             // observer height above the surface
  double slope_sigma_rad = 1.0 * estimator::kDegToRad;  // surface slope std
  double k_sigma = 2.0;            // facets up to k sigma light the spot
  double pixel_sigma_px = 0.3;     // centroid noise, direct and reflection
  double centroid_jitter_rad = 0.0;  // extra wander of the reflection centroid (waves)
  double roll_rad = 0.0, pitch_rad = 0.0;
};

struct SynthFrame {
  double t_s = 0.0;
  Eigen::Vector3d truth_m;  // in G
  double z_o_m = 0.0, roll_rad = 0.0, pitch_rad = 0.0;
  Eigen::Vector2d d_px, r_px, v_px, h_px;
  bool has_reflection = true;
};

inline bool insideImage(const vision::OcamModel& m, const Eigen::Vector2d& px) {
  return px.x() >= 0 && px.y() >= 0 && px.x() <= m.height() - 1 && px.y() <= m.width() - 1;
}

inline Eigen::Vector3d fromAzEl(double az, double el) {
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

inline SynthFrame synthFrame(const vision::OcamModel& model, const SynthSetup& s, double t_s,
                             const Eigen::Vector3d& truth, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  SynthFrame f;
  f.t_s = t_s;
  f.truth_m = truth;
  f.z_o_m = s.z_o_m;
  f.roll_rad = s.roll_rad;
  f.pitch_rad = s.pitch_rad;
  const Eigen::Vector2d noise_d(g(rng), g(rng)), noise_r(g(rng), g(rng));
  f.d_px = vision::gravityToPixel(model, truth, s.roll_rad, s.pitch_rad) + s.pixel_sigma_px * noise_d;
  const Eigen::Vector3d mirrored(truth.x(), truth.y(), -2.0 * s.z_o_m - truth.z());
  double az = std::atan2(mirrored.y(), mirrored.x());
  double el = std::atan2(mirrored.z(), std::hypot(mirrored.x(), mirrored.y()));
  el += s.centroid_jitter_rad * g(rng);
  az += s.centroid_jitter_rad * g(rng) * 0.3;
  f.r_px = vision::gravityToPixel(model, fromAzEl(az, el), s.roll_rad, s.pitch_rad) +
           s.pixel_sigma_px * noise_r;
  const double h_t = s.z_o_m + truth.z();
  const double band = 2.0 * s.k_sigma * s.slope_sigma_rad * h_t / (h_t + s.z_o_m);
  const double across = band * std::sin(-el);
  const Eigen::Vector2d v = vision::gravityToPixel(model, fromAzEl(az, el - band), s.roll_rad, s.pitch_rad);
  const Eigen::Vector2d h = vision::gravityToPixel(
      model, fromAzEl(az + across / std::cos(el), el), s.roll_rad, s.pitch_rad);
  f.v_px = Eigen::Vector2d(std::round(v.x()), std::round(v.y()));
  f.h_px = Eigen::Vector2d(std::round(h.x()), std::round(h.y()));
  f.has_reflection = insideImage(model, f.r_px) && insideImage(model, f.v_px) &&
                     insideImage(model, f.h_px);
  return f;
}

// The measurement the library sees: pixels back to bearings in G.
inline estimator::ReflectionMeasurement toMeasurement(const vision::OcamModel& model,
                                                      const SynthFrame& f) {
  estimator::ReflectionMeasurement m;
  m.z_o_m = f.z_o_m;
  m.direct = vision::pixelToGravity(model, f.d_px.x(), f.d_px.y(), f.roll_rad, f.pitch_rad);
  m.has_reflection = f.has_reflection;
  if (f.has_reflection) {
    m.reflection = vision::pixelToGravity(model, f.r_px.x(), f.r_px.y(), f.roll_rad, f.pitch_rad);
    m.has_extents = true;
    m.reflection_v = vision::pixelToGravity(model, f.v_px.x(), f.v_px.y(), f.roll_rad, f.pitch_rad);
    m.reflection_h = vision::pixelToGravity(model, f.h_px.x(), f.h_px.y(), f.roll_rad, f.pitch_rad);
  }
  return m;
}

// A CSV row of glint-reflect's input.
inline std::string toCsvRow(const SynthFrame& f) {
  char buf[512];
  if (f.has_reflection) {
    std::snprintf(buf, sizeof buf, "%.6f,%.4f,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f,%.0f,%.0f,%.0f,%.0f\n",
                  f.t_s, f.z_o_m, f.roll_rad, f.pitch_rad, f.d_px.x(), f.d_px.y(), f.r_px.x(),
                  f.r_px.y(), f.v_px.x(), f.v_px.y(), f.h_px.x(), f.h_px.y());
  } else {
    std::snprintf(buf, sizeof buf, "%.6f,%.4f,%.6f,%.6f,%.4f,%.4f,,,,,,\n", f.t_s, f.z_o_m,
                  f.roll_rad, f.pitch_rad, f.d_px.x(), f.d_px.y());
  }
  return buf;
}

// A transmitter hovering at range R, azimuth az0, height z (in G) and swaying slowly sideways
// and in range, as a hovering UAV does; 60 Hz frames.
inline Eigen::Vector3d hoverTruth(double range_m, double az0_rad, double z_m, double t_s) {
  const double r = range_m * (1.0 + 0.03 * std::sin(0.7 * t_s));
  const double az = az0_rad + 0.05 * std::sin(0.4 * t_s);
  return Eigen::Vector3d(r * std::cos(az), r * std::sin(az), z_m + 0.1 * std::sin(0.9 * t_s));
}

}  // namespace glint::test
