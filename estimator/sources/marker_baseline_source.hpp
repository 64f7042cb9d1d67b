// The marker-baseline source (the UVDAR-like baseline of paper 000's Table III): per frame, the
// distance from the spacing of a transmitter's direct markers (estimateFromMarkers, in G) rotated
// into L_i; per publication period, the mean of the period's per-frame estimates, stamped at their
// mean time, with the last frame's covariance (not divided by their number: what dominates it, the
// unknown foreshortening and the markers' spacing of a pixel or two, is the same in every frame of
// a period). Gate: a frame needs two markers or more, a finite position, and the markers' angle
// at least min_angle_sigmas of its own error apart (below, the spacing is not measured: blobs
// closing in on each other bias the range long by more than any covariance from the geometry
// says; one marker, or markers merged into one, give a bearing only), and the pair farthest apart
// not more apart in elevation than tan(30 deg) of their azimuth difference (the arms lie in the
// body plane; over water a reflection taken for a direct marker, 2 h / d below it, gave 1.5 m
// for 20 m with a covariance of 0.3 m: NEES 1.6e5). Timeout: a period whose
// newest estimate is older than max_age_s is dropped.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "estimator/marker_baseline.hpp"
#include "estimator/sources/source_status.hpp"

namespace glint::estimator {

struct MarkerBaselineSourceParams {
  MarkerBaselineParams baseline;
  double max_age_s = 0.5;
  double min_angle_sigmas = 2.0;  // phi / sigma_phi below this: a bearing only (range error above 50 %)
  double max_vertical_ratio = 0.58;  // the pair apart in elevation by more than tan(30 deg) of azimuth: gated
};

// The period's mean estimate of one transmitter, L_i.
struct MarkerBaselineEstimate {
  int64_t utime = 0;  // µs, mean time of the period's frames
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Zero();
  int frames = 0;
  double age_s = 0.0;  // message time since the period's newest frame
};

class MarkerBaselineSource {
 public:
  explicit MarkerBaselineSource(MarkerBaselineSourceParams params) : params_(std::move(params)) {}

  // One frame's direct-marker bearings (G) of transmitter `id`.
  void update(int id, int64_t frame_utime, const std::vector<Eigen::Vector3d>& direct_G, const Eigen::Matrix3d& R_LG);
  // The period's estimate at message time now, and the start of a new period (the frames are
  // dropped either way). nullopt: no usable frame in the period, or all too old.
  std::optional<MarkerBaselineEstimate> takePeriod(int id, int64_t now_utime);
  // The status as takePeriod would see it (call before it).
  SourceStatus status(int id, int64_t now_utime) const;

 private:
  struct Target {
    std::vector<std::pair<int64_t, Eigen::Vector3d>> p_L_m;  // this period's per-frame estimates
    Eigen::Matrix3d cov_L_m2 = Eigen::Matrix3d::Zero();       // the latest frame's
    bool last_gated = false;  // the latest frame gave no position
    bool last_invalid = false;
  };
  MarkerBaselineSourceParams params_;
  std::map<int, Target> targets_;
};

}  // namespace glint::estimator
