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

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimator/localizer.hpp"
#include "estimator/node_messages.hpp"
#include "estimator/rejoin_policy.hpp"
#include "sanity/time_gate.hpp"
#include "vision/ocam_model.hpp"

namespace glint::estimator {

// What arrives is checked first (sanity/): bounds on every field, and each sender's message time
// against what it said before (a far-future broadcast would otherwise make every later one "out
// of order" while the estimate stayed valid). A sender whose clock really jumped (a restart, a
// new log) is taken afresh after a few consistent broadcasts: a neighbour is forgotten alone
// (Localizer::forgetAgent; the other neighbours' estimates go on untouched) and its broadcasts
// are used again once they are back within the gate's window of the observer's own time; the
// observer's own clock jumping restarts the whole localizer (every history is on the old time). What goes out is checked too: a pose beyond plausibility
// (non-finite, or |p| > 1 km) is published valid = false, with the reason returned.
class EstimatorNode {
 public:
  EstimatorNode(int self_id, SwarmEstimatorParams params, sanity::TimeGateParams time_gate = {});
  ~EstimatorNode();

  // One agent-state broadcast (the observer's own or a neighbour's). Returns why anything was
  // refused; when the broadcast is the observer's own (10 Hz), *out gets the poses to publish.
  std::vector<std::string> onAgentState(const glint::agent_state_t& msg, std::vector<glint::relative_poses_t>* out);

  // Turns the camera path on (the model must describe the camera whose blobs arrive).
  void enableCamera(const vision::OcamModel& model, CameraEstimationParams params);
  bool cameraEnabled() const { return localizer_->cameraEnabled(); }
  // One camera frame of the observer (BLOBS_<self>). Returns why anything was refused.
  std::vector<std::string> onBlobs(const glint::blob_observation_t& msg);

  int selfId() const { return localizer_->selfId(); }

  // The fusion of each neighbour at the last own broadcast (which sources, gated or not).
  const std::map<int, FusedPose>& lastFusion() const { return localizer_->lastFusion(); }
  // The last own broadcast's estimates and source statuses per neighbour.
  const LocalizerOutput& lastOutput() const { return last_output_; }
  const Localizer& localizer() const { return *localizer_; }
  Localizer& localizer() { return *localizer_; }  // warm restart
  // The NLOS accounting of the UWB estimators (estimator/robust_ranges.hpp).
  const RobustRangeCounts& robustCounts() const { return localizer_->uwbRobustCounts(); }
  // The receiver's wall clock for the time gate's optional wall check (live buses only).
  void setWallClock(std::function<int64_t()> wall_clock_us) { wall_clock_us_ = std::move(wall_clock_us); }
  const sanity::TimeGate<int>& timeGate() const { return time_gate_; }
  int64_t restarts() const { return restarts_; }
  // Neighbours forgotten because their clock jumped (each jump that re-based one).
  int64_t forgotten() const { return forgotten_; }
  // A neighbour back from a long silence starts afresh, invalid until re-acquired (rejoin_policy.hpp).
  void setRejoin(RejoinParams params) { rejoin_ = RejoinPolicy(params); }
  const RejoinPolicy& rejoin() const { return rejoin_; }

 private:
  sanity::TimeCheck checkTime(int source, int64_t utime);
  void restart();  // a new, empty localizer with the same parameters (and camera)

  int self_id_;
  LocalizerParams params_;
  std::optional<std::pair<vision::OcamModel, CameraEstimationParams>> camera_;
  std::unique_ptr<Localizer> localizer_;
  LocalizerOutput last_output_;
  sanity::TimeGate<int> time_gate_;  // sources: aircraft ids (AGENT_STATE), kBlobsSource
  std::function<int64_t()> wall_clock_us_;
  int64_t restarts_ = 0, forgotten_ = 0;
  int64_t own_utime_ = -1;  // latest own broadcast accepted (µs); -1: none yet
  RejoinPolicy rejoin_;
};

}  // namespace glint::estimator
