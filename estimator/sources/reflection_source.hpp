// The reflection source (paper 000): per transmitter, the particle filter of ReflectionTracker
// fed with the transmitter's direct blobs and merged reflection (camera_frame.hpp), in G; the
// estimate rotated into L_i at the frame time. Gate: the tracker refuses bad frames (NaN, time
// going backwards, ...). Timeout: an estimate older than max_age_s is neither published nor fused.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "estimator/pose_fusion.hpp"
#include "estimator/reflection.hpp"
#include "estimator/sources/camera_frame.hpp"
#include "estimator/sources/reflection_covariance.hpp"
#include "estimator/sources/source_status.hpp"

namespace glint::estimator {

struct ReflectionSourceParams {
  ReflectionParams reflection = ReflectionParams::indoor();
  ParticleFilterParams filter;
  double max_age_s = 0.5;
  std::uint64_t seed = 1;
  ReflectionCovarianceParams covariance;  // the published covariance from the cloud's
};

class ReflectionSource {
 public:
  explicit ReflectionSource(ReflectionSourceParams params)
      : params_(std::move(params)), tracker_(params_.reflection, params_.filter, params_.seed) {}

  // One frame of transmitter `id` (its view in G, R_LG placing G in L_i at the frame time).
  // Returns the tracker's reason when it refused the frame, else an empty string.
  std::string update(int id, int64_t frame_utime, const TransmitterView& view, const Eigen::Matrix3d& R_LG);

  // The fusion input of `id` at message time now (nullopt: none, or older than max_age_s).
  std::optional<ReflectionInput> input(int id, int64_t now_utime) const;
  SourceStatus status(int id, int64_t now_utime) const;
  // Every transmitter seen with a direct blob so far, in id order (the estimate may be missing).
  template <typename F>
  void forEachTarget(F&& f) const {
    for (const auto& [id, t] : targets_) f(id);
  }

 private:
  struct Target {
    bool has_estimate = false;
    int64_t utime = 0;
    Eigen::Vector3d p_L_m = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov_L_m2 = Eigen::Matrix3d::Zero();
    Eigen::Vector3d v_L_mps = Eigen::Vector3d::Zero();  // the tracker's velocity, L_i (observer's rotation ignored)
    int frames = 0;  // frames with a valid estimate
    int64_t last_reflection_utime = -1;  // the last frame whose reflection updated the filter
    bool last_rejected = false;
  };
  ReflectionSourceParams params_;
  ReflectionTracker tracker_;
  std::map<int, Target> targets_;
};

}  // namespace glint::estimator
