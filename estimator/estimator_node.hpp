// The estimator of one aircraft as a message-in, messages-out node: decoded glint messages go in,
// the relative poses to publish come out. No transport: glint-estimator wraps it around the bus,
// glint-replay around a log, tests call it directly — so live, replayed and tested runs agree.
// This class only converts: glint messages -> plain structs -> Localizer (localizer.hpp, which
// owns the sources and the fusion) -> relative_poses_t.
//
// REL_POSE_<id>, per own broadcast (10 Hz): one SOURCE_UWB pose per neighbour the UWB knows, then
// with the camera path (enableCamera + onBlobs, paper 000) one SOURCE_REFLECTION and one
// SOURCE_MARKER_BASELINE pose per transmitter in view, then one SOURCE_FUSED pose per neighbour
// any source knows. Every pose carries in `sources` the bits of the sources it rests on: its own
// for a single-source pose, the ones the fusion used for a fused pose (0 when invalid).
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/relative_poses_t.hpp>

#include <map>
#include <string>
#include <vector>

#include "estimator/localizer.hpp"
#include "vision/ocam_model.hpp"

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg);
BlobFrame toBlobFrame(const glint::blob_observation_t& msg);
// The one place a relative_pose_t is filled.
glint::relative_pose_t toMessage(int self_id, const LocalizedPose& pose);
glint::relative_poses_t toMessage(int self_id, const LocalizerOutput& out);

class EstimatorNode {
 public:
  EstimatorNode(int self_id, SwarmEstimatorParams params);
  ~EstimatorNode();

  // One agent-state broadcast (the observer's own or a neighbour's). Returns why anything was
  // refused; when the broadcast is the observer's own (10 Hz), *out gets the poses to publish.
  std::vector<std::string> onAgentState(const glint::agent_state_t& msg, std::vector<glint::relative_poses_t>* out);

  // Turns the camera path on (the model must describe the camera whose blobs arrive).
  void enableCamera(const vision::OcamModel& model, CameraEstimationParams params);
  bool cameraEnabled() const { return localizer_.cameraEnabled(); }
  // One camera frame of the observer (BLOBS_<self>). Returns why anything was refused.
  std::vector<std::string> onBlobs(const glint::blob_observation_t& msg);

  int selfId() const { return localizer_.selfId(); }

  // The fusion of each neighbour at the last own broadcast (which sources, gated or not).
  const std::map<int, FusedPose>& lastFusion() const { return localizer_.lastFusion(); }
  // The last own broadcast's estimates and source statuses per neighbour.
  const LocalizerOutput& lastOutput() const { return last_output_; }
  const Localizer& localizer() const { return localizer_; }

 private:
  Localizer localizer_;
  LocalizerOutput last_output_;
};

}  // namespace glint::estimator
