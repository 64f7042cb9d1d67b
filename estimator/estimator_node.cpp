#include "estimator/estimator_node.hpp"

#include <cmath>
#include <string>

#include "sanity/bounds.hpp"
#include "sanity/message_checks.hpp"

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg) {
  AgentStateSample s;
  s.utime = msg.utime;
  s.id = msg.sender_id;
  s.vel_mps = Eigen::Vector3d(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);
  s.height_m = msg.height_m;
  s.yaw_rad = msg.yaw_rad;
  s.yaw_rate_radps = msg.yaw_rate_radps;
  for (const auto& r : msg.ranges)
    s.ranges.push_back({r.utime, r.initiator_id, r.responder_id, r.range_m, r.initiator_tag, r.responder_tag});
  for (size_t k = 0; k < msg.tag_id.size() && k < msg.tag_offset_m.size(); ++k)
    s.tags_m[msg.tag_id[k]] = Eigen::Vector3d(msg.tag_offset_m[k][0], msg.tag_offset_m[k][1], msg.tag_offset_m[k][2]);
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

namespace {

// The time gate's source for the camera's frames (aircraft ids are the agent states' sources).
constexpr int kBlobsSource = -2;

}  // namespace

const char* implausiblePose(const glint::relative_pose_t& p) {
  double n2 = 0;
  for (double v : p.position_m) n2 += v * v;
  if (!std::isfinite(n2) || !std::isfinite(p.yaw_rad)) return "not finite";
  for (double c : p.covariance)
    if (!std::isfinite(c)) return "covariance not finite";
  if (n2 > sanity::bounds::kEstimateMaxM * sanity::bounds::kEstimateMaxM) return "farther than 1 km";
  return "";
}

void markImplausibleInvalid(glint::relative_poses_t* poses, std::vector<std::string>* reasons) {
  for (auto& p : poses->poses) {
    if (!p.valid) continue;
    if (const char* why = implausiblePose(p); *why) {
      reasons->push_back("estimate of aircraft " + std::to_string(p.target_id) + " " + why + ": published invalid");
      const auto keep = p;
      p = glint::relative_pose_t{};
      p.utime = keep.utime;
      p.sender_id = keep.sender_id;
      p.target_id = keep.target_id;
      p.source = keep.source;
      p.stale = keep.stale;
      p.age_s = std::isfinite(keep.age_s) ? keep.age_s : 0.0;
    }
  }
}

EstimatorNode::EstimatorNode(int self_id, SwarmEstimatorParams params, sanity::TimeGateParams time_gate)
    : self_id_(self_id),
      params_{std::move(params), RangeSourceParams{}, FusionParams{}},
      localizer_(std::make_unique<Localizer>(self_id, params_)),
      time_gate_(time_gate) {}
EstimatorNode::~EstimatorNode() = default;

void EstimatorNode::enableCamera(const vision::OcamModel& model, CameraEstimationParams params) {
  camera_.emplace(model, params);
  localizer_->enableCamera(model, std::move(params));
}

void EstimatorNode::restart() {
  localizer_ = std::make_unique<Localizer>(self_id_, params_);
  if (camera_) localizer_->enableCamera(camera_->first, camera_->second);
  last_output_ = LocalizerOutput{};
  ++restarts_;
}

sanity::TimeCheck EstimatorNode::checkTime(int source, int64_t utime) {
  return time_gate_.check(source, utime,
                          wall_clock_us_ && time_gate_.params().max_wall_skew_us > 0
                              ? std::optional<int64_t>(wall_clock_us_())
                              : std::nullopt);
}

std::vector<std::string> EstimatorNode::onBlobs(const glint::blob_observation_t& msg) {
  if (!localizer_->cameraEnabled()) return {"camera path not enabled"};
  if (msg.sender_id != selfId()) return {"blobs of another aircraft"};
  if (msg.num_blobs != static_cast<int>(msg.blobs.size())) return {"inconsistent blob count"};
  if (const char* why = sanity::check(msg); *why) return {why};
  const auto t = checkTime(kBlobsSource, msg.utime);
  if (!t.ok()) return {t.reason};
  std::vector<std::string> reasons;
  if (t.rebased()) {
    restart();
    reasons.push_back("camera clock jumped: the estimator starts over");
  }
  auto more = localizer_->addBlobFrame(toBlobFrame(msg));
  reasons.insert(reasons.end(), more.begin(), more.end());
  return reasons;
}

std::vector<std::string> EstimatorNode::onAgentState(const glint::agent_state_t& msg,
                                                     std::vector<glint::relative_poses_t>* out) {
  if (const char* why = sanity::check(msg); *why) return {why};
  const auto t = checkTime(msg.sender_id, msg.utime);
  if (!t.ok()) return {t.reason};
  std::vector<std::string> reasons;
  const bool own = msg.sender_id == selfId();
  if (t.rebased() && own) {
    restart();  // the observer's own clock is every estimate's reference
    reasons.push_back("own clock jumped: the estimator starts over");
  } else if (t.rebased()) {
    localizer_->forgetAgent(msg.sender_id);  // only that neighbour: the others go on untouched
    ++forgotten_;
    reasons.push_back("clock of aircraft " + std::to_string(msg.sender_id) + " jumped: its estimate starts over");
  }
  // A neighbour's time is judged against the observer's own too: a neighbour on another clock
  // (jumped and re-based, not yet back) would otherwise move the swarm's latest time, and with it
  // every other neighbour's staleness and history.
  if (own) {
    own_utime_ = t.rebased() ? msg.utime : std::max(own_utime_, msg.utime);
  } else if (own_utime_ >= 0) {
    const int64_t d = sanity::saturatingDiff(msg.utime, own_utime_), limit = time_gate_.params().max_forward_us;
    if (d > limit || d < -limit) {
      reasons.push_back("state of aircraft " + std::to_string(msg.sender_id) + " too far from the observer's own time");
      return reasons;
    }
  }
  if (t.rebased()) {
    rejoin_.rebase(msg.sender_id, msg.utime);
  } else {
    std::string why;
    const auto action = rejoin_.onBroadcast(msg.sender_id, msg.utime, own, &why);
    if (action == RejoinPolicy::Action::kRestartAll) restart();
    if (action == RejoinPolicy::Action::kForgetNeighbour) localizer_->forgetAgent(msg.sender_id);
    if (action != RejoinPolicy::Action::kNone) reasons.push_back(why);
  }
  AgentStateSample sample = toSample(msg);
  // A carried range out of bounds, or measured far from its broadcast, is dropped alone.
  std::size_t kept = 0;
  for (std::size_t k = 0; k < msg.ranges.size(); ++k) {
    if (const char* why = sanity::checkCarriedRange(msg.ranges[k], msg.utime); *why) {
      reasons.push_back(why);
      continue;
    }
    sample.ranges[kept++] = sample.ranges[k];
  }
  sample.ranges.resize(kept);
  auto more = localizer_->addAgentState(sample);
  reasons.insert(reasons.end(), more.begin(), more.end());
  if (msg.sender_id == selfId() && out != nullptr) {
    last_output_ = localizer_->update(msg.utime);
    glint::relative_poses_t poses = toMessage(selfId(), last_output_);
    rejoin_.gate(msg.utime, &poses, &reasons);
    markImplausibleInvalid(&poses, &reasons);
    out->push_back(std::move(poses));
  }
  return reasons;
}

}  // namespace glint::estimator
