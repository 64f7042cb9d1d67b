#include "estimator/estimator_node.hpp"

#include <cmath>

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg) {
  AgentStateSample s;
  s.utime = msg.utime;
  s.id = msg.sender_id;
  s.vel_mps = Eigen::Vector3d(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);
  s.height_m = msg.height_m;
  s.yaw_rad = msg.yaw_rad;
  s.yaw_rate_radps = msg.yaw_rate_radps;
  for (const auto& r : msg.ranges) s.ranges.push_back({r.utime, r.initiator_id, r.responder_id, r.range_m});
  return s;
}

BlobFrame toBlobFrame(const glint::blob_observation_t& msg) {
  BlobFrame f;
  f.utime = msg.utime;
  f.height_m = msg.height_m;
  f.roll_rad = msg.roll_rad;
  f.pitch_rad = msg.pitch_rad;
  f.blobs.reserve(msg.blobs.size());
  for (const auto& b : msg.blobs) {
    BlobSample s;
    s.transmitter_id = b.transmitter_id;
    s.kind = b.blob_class == glint::blob_t::CLASS_DIRECT       ? BlobKind::kDirect
             : b.blob_class == glint::blob_t::CLASS_REFLECTION ? BlobKind::kReflection
                                                               : BlobKind::kOther;
    s.row_px = b.row_px;
    s.col_px = b.col_px;
    s.area_px = b.area_px;
    s.extent_v_px = b.extent_v_px;
    s.extent_h_px = b.extent_h_px;
    f.blobs.push_back(s);
  }
  return f;
}

namespace {

int8_t sourceOf(PoseKind kind) {
  switch (kind) {
    case PoseKind::kUwb: return glint::relative_pose_t::SOURCE_UWB;
    case PoseKind::kReflection: return glint::relative_pose_t::SOURCE_REFLECTION;
    case PoseKind::kMarkerBaseline: return glint::relative_pose_t::SOURCE_MARKER_BASELINE;
    case PoseKind::kFused: return glint::relative_pose_t::SOURCE_FUSED;
  }
  return 0;
}

}  // namespace

glint::relative_pose_t toMessage(int self_id, const LocalizedPose& pose) {
  glint::relative_pose_t p{};
  p.utime = pose.utime;
  p.sender_id = self_id;
  p.target_id = pose.target_id;
  p.source = sourceOf(pose.kind);
  p.valid = pose.valid;
  p.stale = pose.stale;
  for (int a = 0; a < 3; ++a) p.position_m[a] = pose.p_m[a];
  p.yaw_rad = pose.yaw_rad;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.covariance[4 * r + c] = pose.cov(r, c);
  p.cost = pose.cost;
  p.heading_margin = pose.heading_margin;
  p.num_measurements = pose.num_measurements;
  p.age_s = pose.age_s;
  p.sources = static_cast<int16_t>(pose.sources);
  return p;
}

glint::relative_poses_t toMessage(int self_id, const LocalizerOutput& out) {
  glint::relative_poses_t poses{};
  poses.utime = out.utime;
  poses.sender_id = self_id;
  for (const auto& p : out.poses()) poses.poses.push_back(toMessage(self_id, p));
  poses.num_poses = static_cast<int32_t>(poses.poses.size());
  return poses;
}

EstimatorNode::EstimatorNode(int self_id, SwarmEstimatorParams params)
    : localizer_(self_id, LocalizerParams{std::move(params), RangeSourceParams{}, FusionParams{}}) {}
EstimatorNode::~EstimatorNode() = default;

void EstimatorNode::enableCamera(const vision::OcamModel& model, CameraEstimationParams params) {
  localizer_.enableCamera(model, std::move(params));
}

std::vector<std::string> EstimatorNode::onBlobs(const glint::blob_observation_t& msg) {
  if (!localizer_.cameraEnabled()) return {"camera path not enabled"};
  if (msg.sender_id != selfId()) return {"blobs of another aircraft"};
  if (msg.num_blobs != static_cast<int>(msg.blobs.size())) return {"inconsistent blob count"};
  return localizer_.addBlobFrame(toBlobFrame(msg));
}

std::vector<std::string> EstimatorNode::onAgentState(const glint::agent_state_t& msg,
                                                     std::vector<glint::relative_poses_t>* out) {
  auto reasons = localizer_.addAgentState(toSample(msg));
  if (msg.sender_id == selfId() && out != nullptr) {
    last_output_ = localizer_.update(msg.utime);
    out->push_back(toMessage(selfId(), last_output_));
  }
  return reasons;
}

}  // namespace glint::estimator
