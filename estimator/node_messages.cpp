#include "estimator/node_messages.hpp"

#include <cmath>
#include <string>

#include "sanity/bounds.hpp"
#include "sanity/carried_range.hpp"

namespace glint::estimator {

AgentStateSample toSample(const glint::agent_state_t& msg) {
  AgentStateSample s;
  s.utime = msg.utime;
  s.id = msg.sender_id;
  s.vel_mps = Eigen::Vector3d(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);
  s.height_m = msg.height_m;
  s.yaw_rad = msg.yaw_rad;
  s.yaw_rate_radps = msg.yaw_rate_radps;
  for (const auto& c : msg.ranges) {
    const glint::uwb_range_t r = sanity::uncarry(c, msg.utime, msg.sender_id);
    s.ranges.push_back({r.utime, r.initiator_id, r.responder_id, r.range_m, r.initiator_tag, r.responder_tag});
  }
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

}  // namespace glint::estimator
