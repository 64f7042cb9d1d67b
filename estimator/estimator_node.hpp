// The estimator of one aircraft as a message-in, messages-out node: decoded glint messages go in,
// the relative poses to publish come out. No transport: glint-estimator wraps it around the bus,
// glint-replay around a log, tests call it directly — so live, replayed and tested runs agree.
//
// Camera path (paper 000, enableCamera + onBlobs): the observer's blob observations (BLOBS_<id>)
// feed, per identified transmitter, the reflection tracker (the transmitter's direct blobs and
// their reflection, with the reflection's extents) and the UVDAR-like marker-spacing baseline
// (the transmitter's direct blobs). Both estimate in the camera's gravity-aligned frame G (origin
// at the camera, x forward along the optical axis projected on the horizontal, y left, z up); the
// node rotates them into the observer's odometry frame L_i by the observer's odometry yaw at the
// frame time (from its own AGENT_STATE; yaw in L_i of the body, the camera looks along body x
// pitched down by the mount) and adds them to REL_POSE_<id> as extra poses, one per target and
// source (SOURCE_REFLECTION, SOURCE_MARKER_BASELINE). The camera is assumed at the body origin.
//
// Fusion (issue 6, pose_fusion.hpp): after them, one SOURCE_FUSED pose per neighbour, the UWB pose
// and the reflection estimate fused (frame L_i, message time). Its covariance is the fused one;
// cost is the fusion objective (the pair's squared Mahalanobis disagreement; the UWB cost when
// UWB alone, 0 reflection alone); num_measurements is the sum over the sources used; a
// reflection-only estimate has yaw 0 with variance pi^2. The range term is the median of the
// observer's own ranges with the neighbour over the last 0.3 s of its broadcasts. Which sources a fused pose used is in
// lastFusion() (glint-estimator logs each change per neighbour), not in the message.
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/relative_poses_t.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimator/marker_baseline.hpp"
#include "estimator/pose_fusion.hpp"
#include "estimator/reflection.hpp"
#include "estimator/swarm_estimator.hpp"
#include "vision/ocam_model.hpp"

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg);

struct CameraEstimationParams {
  ReflectionParams reflection = ReflectionParams::indoor();
  ParticleFilterParams filter;
  MarkerBaselineParams baseline;
  double mount_pitch_rad = 0.0;     // camera pitched down from body x (> 0: down)
  double max_estimate_age_s = 0.5;  // older estimates are not published
  double max_yaw_age_s = 1.0;       // own agent state older than this: frame not converted
  std::uint64_t seed = 1;
};

// Pixel (row, col) of `model` -> unit bearing in the gravity-aligned camera frame G, for a camera
// pitched down by mount_pitch_rad on a body with the given roll/pitch.
Eigen::Vector3d pixelToG(const vision::OcamModel& model, double row_px, double col_px, double roll_rad,
                         double pitch_rad, double mount_pitch_rad);

class EstimatorNode {
 public:
  EstimatorNode(int self_id, SwarmEstimatorParams params);
  ~EstimatorNode();

  // One agent-state broadcast (the observer's own or a neighbour's). Returns why anything was
  // refused; when the broadcast is the observer's own (10 Hz), *out gets the poses to publish
  // (UWB poses first, as before; then the camera's, if any).
  std::vector<std::string> onAgentState(const glint::agent_state_t& msg, std::vector<glint::relative_poses_t>* out);

  // Turns the camera path on (the model must describe the camera whose blobs arrive).
  void enableCamera(const vision::OcamModel& model, CameraEstimationParams params);
  bool cameraEnabled() const { return camera_ != nullptr; }
  // One camera frame of the observer (BLOBS_<self>). Returns why anything was refused.
  std::vector<std::string> onBlobs(const glint::blob_observation_t& msg);

  int selfId() const { return swarm_.selfId(); }

  // The fusion of each neighbour at the last own broadcast (which sources, gated or not).
  const std::map<int, FusedPose>& lastFusion() const { return last_fusion_; }

 private:
  struct Camera;
  void appendCameraPoses(int64_t utime, glint::relative_poses_t* poses);
  void appendFusedPoses(int64_t utime, const std::vector<NeighbourPose>& uwb, glint::relative_poses_t* poses);

  SwarmEstimator swarm_;
  std::unique_ptr<Camera> camera_;
  // The observer's own heading (frame L_i) from its agent state.
  std::optional<int64_t> own_utime_;
  double own_yaw_rad_ = 0.0, own_yaw_rate_radps_ = 0.0;
  PoseFusion fusion_;
  // The observer's own UWB ranges per neighbour (from its broadcasts), for the fusion's range term.
  std::map<int, std::vector<std::pair<int64_t, double>>> own_ranges_m_;
  std::map<int, FusedPose> last_fusion_;
};

}  // namespace glint::estimator
