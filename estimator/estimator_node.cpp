#include "estimator/estimator_node.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "vision/camera_frames.hpp"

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

namespace {

glint::relative_pose_t toPose(int self_id, int64_t utime, const NeighbourPose& n) {
  glint::relative_pose_t p{};
  p.utime = n.utime >= 0 ? n.utime : utime;  // a joint pose refers to t_N, up to 0.5 s back
  p.sender_id = self_id;
  p.target_id = n.id;
  p.source = glint::relative_pose_t::SOURCE_UWB;
  p.valid = n.pose.valid && n.pose.p_m.allFinite() && std::isfinite(n.pose.yaw_rad);
  p.stale = n.stale;
  if (p.valid) {
    for (int a = 0; a < 3; ++a) p.position_m[a] = n.pose.p_m[a];
    p.yaw_rad = n.pose.yaw_rad;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p.covariance[4 * r + c] = n.pose.cov(r, c);
    p.cost = n.pose.cost;
    p.heading_margin = n.pose.heading_margin;
  }
  p.num_measurements = n.pose.num_ranges;
  p.age_s = n.age_s;
  return p;
}

}  // namespace

Eigen::Vector3d pixelToG(const vision::OcamModel& model, double row_px, double col_px, double roll_rad,
                         double pitch_rad, double mount_pitch_rad) {
  // camera -> body: R_body_camera = Ry(mount_pitch) (positive: looking down); body -> G: roll/pitch.
  const Eigen::Vector3d b_cam = vision::pixelToBody(model, row_px, col_px);
  const Eigen::Vector3d b_body = Eigen::AngleAxisd(mount_pitch_rad, Eigen::Vector3d::UnitY()) * b_cam;
  return vision::compensateRollPitch(b_body, roll_rad, pitch_rad).normalized();
}

// Per-target camera state: the filters live in G, the published figures in L_i.
struct EstimatorNode::Camera {
  Camera(const vision::OcamModel& m, CameraEstimationParams p)
      : model(m), params(std::move(p)), tracker(params.reflection, params.filter, params.seed) {}
  vision::OcamModel model;
  CameraEstimationParams params;
  ReflectionTracker tracker;
  struct Target {
    // Reflection: the latest estimate, already in L_i.
    bool has_reflection = false;
    int64_t reflection_utime = 0;
    Eigen::Vector3d reflection_L_m = Eigen::Vector3d::Zero();
    Eigen::Matrix3d reflection_cov_L = Eigen::Matrix3d::Zero();
    int reflection_frames = 0;
    // Baseline: per-frame estimates (in L_i) since the last publication, averaged there.
    std::vector<std::pair<int64_t, Eigen::Vector3d>> baseline_L_m;
    Eigen::Matrix3d baseline_cov_L = Eigen::Matrix3d::Zero();
  };
  std::map<int, Target> targets;
  int64_t last_frame_utime = -1;
};

EstimatorNode::EstimatorNode(int self_id, SwarmEstimatorParams params) : swarm_(self_id, std::move(params)) {}
EstimatorNode::~EstimatorNode() = default;

void EstimatorNode::enableCamera(const vision::OcamModel& model, CameraEstimationParams params) {
  camera_ = std::make_unique<Camera>(model, std::move(params));
}

std::vector<std::string> EstimatorNode::onBlobs(const glint::blob_observation_t& msg) {
  if (!camera_) return {"camera path not enabled"};
  if (msg.sender_id != swarm_.selfId()) return {"blobs of another aircraft"};
  if (msg.num_blobs != static_cast<int>(msg.blobs.size())) return {"inconsistent blob count"};
  if (!std::isfinite(msg.height_m) || !(msg.height_m > 0) || !std::isfinite(msg.roll_rad) || !std::isfinite(msg.pitch_rad))
    return {"height/attitude not finite or height not positive"};
  Camera& cam = *camera_;
  if (msg.utime <= cam.last_frame_utime) return {"blob observation out of order"};
  cam.last_frame_utime = msg.utime;
  // The observer's heading in L_i at the frame time: its latest own agent state, carried on by
  // its yaw rate (10 Hz states, so at most ~0.1 s of extrapolation).
  if (!own_utime_) return {};  // no heading yet: the frame cannot be placed in L_i
  const double dt_s = (msg.utime - *own_utime_) * 1e-6;
  if (std::abs(dt_s) > cam.params.max_yaw_age_s) return {"own agent state too old to place the frame in L_i"};
  const double yaw_rad = own_yaw_rad_ + own_yaw_rate_radps_ * std::clamp(dt_s, -0.2, 0.2);
  const Eigen::Matrix3d R_LG = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();

  struct Seen {
    std::vector<Eigen::Vector3d> direct;  // G
    std::vector<double> direct_area;
    std::vector<const glint::blob_t*> reflections;
  };
  std::map<int, Seen> seen;
  for (const auto& b : msg.blobs) {
    if (b.transmitter_id < 0 || b.transmitter_id == swarm_.selfId()) continue;
    if (!std::isfinite(b.row_px) || !std::isfinite(b.col_px)) continue;
    if (b.blob_class == glint::blob_t::CLASS_DIRECT) {
      seen[b.transmitter_id].direct.push_back(
          pixelToG(cam.model, b.row_px, b.col_px, msg.roll_rad, msg.pitch_rad, cam.params.mount_pitch_rad));
      seen[b.transmitter_id].direct_area.push_back(std::max(1, b.area_px));
    } else if (b.blob_class == glint::blob_t::CLASS_REFLECTION) {
      seen[b.transmitter_id].reflections.push_back(&b);
    }
  }
  std::vector<std::string> reasons;
  const double t_s = msg.utime * 1e-6;
  auto toG = [&](double row, double col) {
    return pixelToG(cam.model, row, col, msg.roll_rad, msg.pitch_rad, cam.params.mount_pitch_rad);
  };
  for (const auto& [id, s] : seen) {
    if (s.direct.empty()) continue;  // a reflection alone: no direct cone
    Camera::Target& tgt = cam.targets[id];
    ReflectionMeasurement m;
    m.z_o_m = msg.height_m;
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < s.direct.size(); ++k) d += s.direct_area[k] * s.direct[k];
    m.direct = d.normalized();  // the markers' area-weighted mean bearing
    if (!s.reflections.empty()) {
      // The transmitter's reflections merged: area-weighted centroid; the farthest pixels
      // vertically / horizontally over all of them (each blob's extent from its own centroid).
      double area = 0, row = 0, col = 0;
      for (const auto* r : s.reflections) {
        const double a = std::max(1, r->area_px);
        area += a;
        row += a * r->row_px;
        col += a * r->col_px;
      }
      row /= area;
      col /= area;
      double ext_v = 0.5, ext_h = 0.5;  // at least half a pixel
      for (const auto* r : s.reflections) {
        ext_v = std::max(ext_v, std::abs(r->row_px - row) + r->extent_v_px);
        ext_h = std::max(ext_h, std::abs(r->col_px - col) + r->extent_h_px);
      }
      m.has_reflection = true;
      m.reflection = toG(row, col);
      m.has_extents = true;
      m.reflection_v = toG(row + ext_v, col);
      m.reflection_h = toG(row, col + ext_h);
    }
    const FrameResult res = cam.tracker.update(id, t_s, m);
    if (res.status == FrameStatus::kRejected) {
      reasons.push_back("reflection: " + res.reason);
    } else if (res.estimate.valid) {
      tgt.has_reflection = true;
      tgt.reflection_utime = static_cast<int64_t>(std::llround(res.estimate.t_s * 1e6));
      tgt.reflection_L_m = R_LG * res.estimate.position_m;
      tgt.reflection_cov_L = R_LG * res.estimate.covariance_m2 * R_LG.transpose();
      ++tgt.reflection_frames;
    }
    // Baseline: the direct markers' spacing.
    if (s.direct.size() >= 2) {
      const MarkerEstimate b = estimateFromMarkers(s.direct, cam.params.baseline);
      if (b.valid && b.has_position && b.position_m.allFinite()) {
        tgt.baseline_L_m.emplace_back(msg.utime, R_LG * b.position_m);
        tgt.baseline_cov_L = R_LG * b.covariance_m2 * R_LG.transpose();
      }
    }
  }
  return reasons;
}

namespace {

glint::relative_pose_t cameraPose(int self_id, int target, int8_t source, int64_t utime, const Eigen::Vector3d& p_L,
                                  const Eigen::Matrix3d& cov_L, int n, double age_s) {
  glint::relative_pose_t p{};
  p.utime = utime;
  p.sender_id = self_id;
  p.target_id = target;
  p.source = source;
  p.valid = p_L.allFinite();
  p.stale = false;
  for (int a = 0; a < 3; ++a) p.position_m[a] = p_L[a];
  p.yaw_rad = 0.0;  // the camera gives no heading: yaw variance pi^2
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.covariance[4 * r + c] = cov_L(r, c);
  p.covariance[15] = M_PI * M_PI;
  p.num_measurements = n;
  p.age_s = age_s;
  return p;
}

}  // namespace

void EstimatorNode::appendCameraPoses(int64_t utime, glint::relative_poses_t* poses) {
  Camera& cam = *camera_;
  const int64_t max_age_us = static_cast<int64_t>(cam.params.max_estimate_age_s * 1e6);
  for (auto& [id, t] : cam.targets) {
    if (t.has_reflection && utime - t.reflection_utime <= max_age_us) {
      poses->poses.push_back(cameraPose(swarm_.selfId(), id, glint::relative_pose_t::SOURCE_REFLECTION,
                                        t.reflection_utime, t.reflection_L_m, t.reflection_cov_L, t.reflection_frames,
                                        (utime - t.reflection_utime) * 1e-6));
    }
    if (!t.baseline_L_m.empty()) {
      // The mean of the period's per-frame baseline estimates, stamped at their mean time.
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double t_sum = 0;
      for (const auto& [u, p] : t.baseline_L_m) {
        sum += p;
        t_sum += static_cast<double>(u);
      }
      const double n = static_cast<double>(t.baseline_L_m.size());
      const int64_t u_mean = static_cast<int64_t>(std::llround(t_sum / n));
      if (utime - t.baseline_L_m.back().first <= max_age_us) {
        poses->poses.push_back(cameraPose(swarm_.selfId(), id, glint::relative_pose_t::SOURCE_MARKER_BASELINE, u_mean,
                                          sum / n, t.baseline_cov_L / n, static_cast<int>(n),
                                          (utime - t.baseline_L_m.back().first) * 1e-6));
      }
      t.baseline_L_m.clear();
    }
  }
}

void EstimatorNode::appendFusedPoses(int64_t utime, const std::vector<NeighbourPose>& uwb,
                                     glint::relative_poses_t* poses) {
  // Per neighbour: its UWB pose (if valid and not stale) and its reflection estimate (if recent).
  std::map<int, std::optional<UwbInput>> uwb_in;
  std::map<int, std::optional<ReflectionInput>> refl_in;
  std::map<int, std::pair<bool, double>> stale_age;  // the UWB's stale flag and age
  for (const auto& n : uwb) {
    stale_age[n.id] = {n.stale, n.age_s};
    auto& slot = uwb_in[n.id];
    if (!n.pose.valid || n.stale) continue;
    UwbInput u;
    u.utime = utime;
    u.p_m = n.pose.p_m;
    u.yaw_rad = n.pose.yaw_rad;
    u.cov = n.pose.cov;
    u.cost = n.pose.cost;
    u.heading_margin = n.pose.heading_margin;
    u.num_measurements = n.pose.num_ranges;
    slot = u;
  }
  if (camera_) {
    const int64_t max_age_us = static_cast<int64_t>(camera_->params.max_estimate_age_s * 1e6);
    for (const auto& [id, t] : camera_->targets) {
      auto& slot = refl_in[id];
      if (!t.has_reflection || utime - t.reflection_utime > max_age_us) continue;
      ReflectionInput r;
      r.utime = t.reflection_utime;
      r.p_m = t.reflection_L_m;
      r.cov_m2 = t.reflection_cov_L;
      r.num_measurements = t.reflection_frames;
      slot = r;
    }
  }
  // The range term: median of the own ranges with each neighbour over the last 0.3 s.
  constexpr int64_t kRangeWindowUs = 300'000;
  std::map<int, RangeInput> range_in;
  for (auto& [id, rs] : own_ranges_m_) {
    rs.erase(std::remove_if(rs.begin(), rs.end(), [&](const auto& x) { return utime - x.first > kRangeWindowUs; }),
             rs.end());
    if (rs.empty()) continue;
    std::vector<double> v;
    v.reserve(rs.size());
    int64_t newest = rs.front().first;
    for (const auto& [u, r] : rs) {
      v.push_back(r);
      newest = std::max(newest, u);
    }
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    range_in[id] = RangeInput{newest, v[v.size() / 2]};
  }
  std::map<int, bool> ids;  // every neighbour either source knows, in id order
  for (const auto& [id, u] : uwb_in) ids[id] = true;
  for (const auto& [id, r] : refl_in) ids[id] = true;
  last_fusion_.clear();
  for (const auto& [id, unused] : ids) {
    (void)unused;
    const auto u_it = uwb_in.find(id);
    const auto r_it = refl_in.find(id);
    const std::optional<UwbInput> u = u_it != uwb_in.end() ? u_it->second : std::nullopt;
    const std::optional<ReflectionInput> r = r_it != refl_in.end() ? r_it->second : std::nullopt;
    const auto g_it = range_in.find(id);
    const std::optional<RangeInput> g = g_it != range_in.end() ? std::optional<RangeInput>(g_it->second) : std::nullopt;
    const FusedPose f = fusion_.fuse(id, u, r, g);
    last_fusion_[id] = f;
    glint::relative_pose_t p{};
    p.utime = utime;
    p.sender_id = swarm_.selfId();
    p.target_id = id;
    p.source = glint::relative_pose_t::SOURCE_FUSED;
    p.valid = f.valid;
    const auto sa = stale_age.find(id);
    // Stale only when no source is left (the UWB fell silent and nothing in view).
    p.stale = !f.valid && sa != stale_age.end() && sa->second.first;
    if (f.valid) {
      for (int a = 0; a < 3; ++a) p.position_m[a] = f.p_m[a];
      p.yaw_rad = f.yaw_rad;
      for (int rr = 0; rr < 4; ++rr)
        for (int c = 0; c < 4; ++c) p.covariance[4 * rr + c] = f.cov(rr, c);
      p.cost = f.cost;
      p.heading_margin = f.heading_margin;
      p.num_measurements = f.num_measurements;
    }
    // Age: of the freshest source used.
    double age_s = sa != stale_age.end() ? sa->second.second : 0.0;
    if ((f.sources & kFusedReflection) != 0 && r) age_s = (utime - r->utime) * 1e-6;
    if ((f.sources & kFusedUwb) != 0 && sa != stale_age.end()) age_s = std::min(age_s, sa->second.second);
    p.age_s = age_s;
    poses->poses.push_back(p);
  }
}

std::vector<std::string> EstimatorNode::onAgentState(const glint::agent_state_t& msg,
                                                     std::vector<glint::relative_poses_t>* out) {
  auto reasons = swarm_.addAgentState(toSample(msg));
  if (msg.sender_id == swarm_.selfId() && std::isfinite(msg.yaw_rad) && std::isfinite(msg.yaw_rate_radps) &&
      (!own_utime_ || msg.utime > *own_utime_)) {
    own_utime_ = msg.utime;
    own_yaw_rad_ = msg.yaw_rad;
    own_yaw_rate_radps_ = msg.yaw_rate_radps;
    const int self = swarm_.selfId();
    for (const auto& rg : msg.ranges) {
      if (!std::isfinite(rg.range_m) || rg.range_m <= 0) continue;
      const int other = rg.initiator_id == self ? rg.responder_id : (rg.responder_id == self ? rg.initiator_id : -1);
      if (other >= 0 && other != self) own_ranges_m_[other].emplace_back(rg.utime, rg.range_m);
    }
  }
  if (msg.sender_id == swarm_.selfId() && out != nullptr) {
    glint::relative_poses_t poses{};
    poses.utime = msg.utime;
    poses.sender_id = swarm_.selfId();
    const std::vector<NeighbourPose> uwb = swarm_.estimates(msg.utime);
    for (const auto& n : uwb) poses.poses.push_back(toPose(swarm_.selfId(), msg.utime, n));
    if (camera_) appendCameraPoses(msg.utime, &poses);
    appendFusedPoses(msg.utime, uwb, &poses);
    poses.num_poses = static_cast<int32_t>(poses.poses.size());
    out->push_back(std::move(poses));
  }
  return reasons;
}

}  // namespace glint::estimator
