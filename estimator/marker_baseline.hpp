// glint (BSD-3-Clause): the UVDAR-like marker-spacing baseline that paper 000 compares against
// (Table III). Written from the public description of UVDAR, not from its code.
//
// Distance from the known spacing of the transmitter's LEDs: two markers s metres apart seen an
// angle phi apart are at d = s / (2 tan(phi / 2)) (the pair taken broadside to the line of sight;
// foreshortening is not modelled, as the baseline knows nothing of the transmitter's yaw). The
// bearing is the normalised mean of the markers' unit bearings. One marker gives a bearing only.
// Uncertainty: UVDAR's simulator model (range std 20 % with two markers, 10 % with three or more:
// the unknown foreshortening and which pair is the farthest apart) and, beside it, what the
// geometry gives: the angle phi between the two markers is measured with the error of two
// bearings, sigma_phi = sqrt(2) * bearing_sigma, and d ~ s / phi, so the range's relative error
// from it is sigma_phi / phi, about 1.6 % per metre of range (8 % at 5 m, 48 % at 30 m: 1 px of
// 0.35 m spacing is a large part of the range there). The range variance is the sum of both; a bearing std across the line of sight.
//
// Frame: whatever frame the bearings are in (the tools use the observer's gravity-aligned frame).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace glint::estimator {

struct MarkerBaselineParams {
  double marker_spacing_m = 0.35;     // distance between the two farthest-apart markers in view
  double range_sigma_frac_two = 0.20;    // range std / range with two markers
  double range_sigma_frac_three = 0.10;  // with three or more
  double bearing_sigma_rad = 0.004;      // ~1 px of the fisheye near the centre
  double min_angle_rad = 1e-5;           // markers closer than this: treated as one (merged)
};

struct MarkerEstimate {
  bool valid = false;          // false: bad input (see reason)
  bool has_position = false;   // false: a bearing only (one marker, or markers merged)
  int markers = 0;
  Eigen::Vector3d bearing = Eigen::Vector3d::Zero();  // unit
  double range_m = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();  // range along the bearing, bearing across
  double angle_rad = 0.0;        // phi, the angle between the pair farthest apart
  double angle_sigma_rad = 0.0;  // its std (two bearings' error)
  std::string reason;
};

// Bearings of one transmitter's markers in one frame (any positive length).
MarkerEstimate estimateFromMarkers(const std::vector<Eigen::Vector3d>& bearings,
                                   const MarkerBaselineParams& params = {});

// Range from the angle between two bearings for a spacing s: s / (2 tan(phi/2)).
double rangeFromSpacing(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing_m);

}  // namespace glint::estimator
