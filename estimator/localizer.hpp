// The localizer of one observer: its measurement sources (sources/: UWB, reflection, marker
// baseline, range), each with its own measurement formation, gate and timeout, and the fusion of
// UWB, reflection and range on top (PoseFusion). Plain structs in (AgentStateSample, BlobFrame),
// per neighbour the per-source estimates, the fused one with the bits of the sources it used,
// and each source's status out. No LCM: EstimatorNode converts the messages.
//
// Frames: every estimate out is in the observer's odometry frame L_i (gravity aligned, origin at
// the observer). The camera path estimates in the camera's gravity-aligned frame G and rotates
// into L_i by the observer's odometry yaw at the frame time (from its own agent states; the
// camera looks along body x, pitched down by the mount, and sits at the body origin).
//
// The fused pose: the UWB pose, the reflection estimate and the median of the observer's own
// ranges over the range window (pose_fusion.hpp). Its covariance is the fused one; cost is the
// fusion objective (the pair's squared Mahalanobis disagreement; the UWB cost when UWB alone, 0
// reflection alone); num_measurements is the sum over the sources used; a reflection-only
// estimate has yaw 0 with variance pi^2; age_s is that of the freshest source used.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimator/marker_baseline.hpp"
#include "estimator/pose_fusion.hpp"
#include "estimator/reflection.hpp"
#include "estimator/sources/camera_frame.hpp"
#include "estimator/sources/marker_baseline_source.hpp"
#include "estimator/sources/range_source.hpp"
#include "estimator/sources/uwb_consistency.hpp"
#include "estimator/sources/reflection_source.hpp"
#include "estimator/sources/source_status.hpp"
#include "estimator/sources/uwb_source.hpp"
#include "estimator/swarm_estimator.hpp"
#include "vision/ocam_model.hpp"

namespace glint::estimator {

struct CameraEstimationParams {
  ReflectionParams reflection = ReflectionParams::indoor();
  ParticleFilterParams filter;
  MarkerBaselineParams baseline;
  ReflectionCovarianceParams reflection_covariance;  // the published covariance (sources/reflection_covariance.hpp)
  double mount_pitch_rad = 0.0;     // camera pitched down from body x (> 0: down)
  double max_estimate_age_s = 0.5;  // older estimates are not published
  double max_yaw_age_s = 1.0;       // own agent state older than this: frame not converted
  std::uint64_t seed = 1;
};

struct LocalizerParams {
  SwarmEstimatorParams swarm;
  RangeSourceParams range;
  FusionParams fusion;
};

enum class PoseKind { kUwb, kReflection, kMarkerBaseline, kFused };

// One estimate of one neighbour, as published. Fields an invalid UWB or fused estimate does not
// have are zero.
struct LocalizedPose {
  int target_id = 0;
  PoseKind kind = PoseKind::kUwb;
  unsigned sources = 0;  // kSourceBit*: its own bit; a fused pose, the sources it used (0 if invalid)
  int64_t utime = 0;     // µs, time the estimate refers to
  bool valid = false;
  bool stale = false;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();  // L_i
  double yaw_rad = 0.0;                           // the camera's: 0, variance pi^2
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();  // (x, y, z, yaw)
  double cost = 0.0;
  double heading_margin = 0.0;
  int num_measurements = 0;
  double age_s = 0.0;
};

struct NeighbourEstimates {
  int id = 0;
  std::optional<LocalizedPose> uwb, reflection, marker_baseline;  // missing: the source has none to publish
  LocalizedPose fused;
  FusedPose fusion;  // the fusion's details (gated, inflation, Mahalanobis distance)
  SourceStatus uwb_status, reflection_status, marker_baseline_status, range_status;
};

struct LocalizerOutput {
  int64_t utime = 0;
  std::map<int, NeighbourEstimates> neighbours;  // every neighbour a source knows, by id
  // In publication order: every UWB pose, then the camera's (reflection, marker baseline) per
  // neighbour, then every fused pose; neighbours by id within each.
  std::vector<LocalizedPose> poses() const;
};

class Localizer {
 public:
  Localizer(int self_id, LocalizerParams params);
  ~Localizer();

  int selfId() const { return uwb_.selfId(); }
  // Any agent's broadcast (the observer's own or a neighbour's). Returns why anything was refused.
  std::vector<std::string> addAgentState(const AgentStateSample& state);
  // Neighbour id's clock jumped (a restart, a new log): what the UWB source and the fusion kept of
  // it is dropped, every other neighbour goes on untouched. The camera and range sources rest on
  // the observer's own clock and keep theirs.
  void forgetAgent(int id);

  // Turns the camera path on (the model must describe the camera whose frames arrive).
  void enableCamera(const vision::OcamModel& model, CameraEstimationParams params);
  bool cameraEnabled() const { return camera_ != nullptr; }
  // One frame of the observer's camera. Returns why anything was refused.
  std::vector<std::string> addBlobFrame(const BlobFrame& frame);

  // Every source's estimates at message time now (the observer's own broadcast) and their fusion.
  // Starts a new period of the marker baseline.
  LocalizerOutput update(int64_t now_utime);

  // The fusion of each neighbour at the last update (which sources, gated or not).
  const std::map<int, FusedPose>& lastFusion() const { return last_fusion_; }
  const UwbSource& uwb() const { return uwb_; }
  UwbSource& uwb() { return uwb_; }  // warm restart
  const RobustRangeCounts& uwbRobustCounts() const { return uwb_.swarm().robustCounts(); }
  const RangeSource& range() const { return range_; }

 private:
  struct Camera;
  void addCameraEstimates(int64_t now_utime, std::map<int, NeighbourEstimates>* out);
  void fuse(int64_t now_utime, const std::map<int, RangeInput>& ranges, std::map<int, NeighbourEstimates>* out);

  UwbSource uwb_;
  RangeSource range_;
  OwnHeading heading_;
  PoseFusion fusion_;
  UwbConsistency uwb_check_;  // the UWB covariance against the own range and the pose's track
  std::unique_ptr<Camera> camera_;
  std::map<int, FusedPose> last_fusion_;
};

}  // namespace glint::estimator
