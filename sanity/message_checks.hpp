// The bounds table (sanity/bounds.hpp) applied to every glint message type, on receipt. Each
// check returns why the message is refused, or "" (the message is plausible). A refused message
// is counted by the receiving process (Bus::reject) and never reaches its algorithms: a finite but
// absurd value (a velocity of 1e20 m/s) would otherwise be integrated and published.
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/blob_observation_t.hpp>
#include <glint/carried_range_t.hpp>
#include <glint/formation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/pose_summary_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include "sanity/bounds.hpp"

namespace glint::sanity {

inline const char* check(const glint::uwb_range_t& m) {
  if (!utimeHolds(m.utime)) return "range time out of bounds";
  if (!senderIdHolds(m.sender_id)) return "range sender id out of bounds";
  if (!agentIdHolds(m.initiator_id) || !agentIdHolds(m.responder_id)) return "range aircraft id out of bounds";
  if (m.initiator_tag < -1 || m.initiator_tag > bounds::kTagIdMax || m.responder_tag < -1 ||
      m.responder_tag > bounds::kTagIdMax)
    return "range tag id out of bounds";
  if (!bounds::kRangeM.holds(m.range_m) || !(m.range_m > 0)) return "range not in (0, 1000] m";
  return "";
}

inline const char* check(const glint::odometry_t& m) {
  if (!utimeHolds(m.utime)) return "odometry time out of bounds";
  if (!agentIdHolds(m.sender_id)) return "odometry sender id out of bounds";
  for (double v : m.vel_mps)
    if (!bounds::kSpeedMps.holds(v)) return "odometry velocity not finite or beyond 50 m/s";
  if (!bounds::kHeightM.holds(m.height_m)) return "odometry height not finite or out of [-10, 1000] m";
  if (!bounds::kTiltRad.holds(m.roll_rad) || !bounds::kTiltRad.holds(m.pitch_rad))
    return "odometry roll/pitch not finite or beyond pi";
  if (!bounds::kYawRad.holds(m.yaw_rad)) return "odometry yaw not finite or out of bounds";
  if (!bounds::kYawRateRadps.holds(m.yaw_rate_radps)) return "odometry yaw rate not finite or beyond 20 rad/s";
  return "";
}

inline const char* check(const glint::agent_state_t& m) {
  if (!utimeHolds(m.utime)) return "agent state time out of bounds";
  if (!agentIdHolds(m.sender_id)) return "agent state sender id out of bounds";
  for (float v : m.vel_mps)
    if (!bounds::kSpeedMps.holds(v)) return "agent state velocity not finite or beyond 50 m/s";
  if (!bounds::kHeightM.holds(m.height_m)) return "agent state height not finite or out of [-10, 1000] m";
  if (!bounds::kYawRad.holds(m.yaw_rad)) return "agent state yaw not finite or out of bounds";
  if (!bounds::kYawRateRadps.holds(m.yaw_rate_radps)) return "agent state yaw rate not finite or beyond 20 rad/s";
  if (m.num_ranges < 0 || m.num_ranges > bounds::kMaxRangesPerState ||
      m.num_ranges != static_cast<int32_t>(m.ranges.size()))
    return "agent state range count out of bounds or inconsistent";
  if (m.num_tags < 0 || m.num_tags > bounds::kMaxTagsPerAgent || m.num_tags != static_cast<int32_t>(m.tag_id.size()) ||
      m.tag_offset_m.size() != m.tag_id.size())
    return "agent state tag count out of bounds or inconsistent";
  for (size_t k = 0; k < m.tag_id.size(); ++k) {
    if (m.tag_id[k] < 0 || m.tag_id[k] > bounds::kTagIdMax) return "agent state tag id out of bounds";
    for (size_t l = 0; l < k; ++l)
      if (m.tag_id[l] == m.tag_id[k]) return "agent state tag ids not distinct";
    for (float x : m.tag_offset_m[k])
      if (!bounds::kTagOffsetM.holds(x)) return "agent state tag offset not finite or beyond 5 m";
  }
  return "";
}

// A range carried in an agent state: ids, tags and distance within bounds, measured near the
// state's time (|age| <= 10 s; an int32 holds ±2147 s, so no further wrap is possible).
inline const char* checkCarriedRange(const glint::carried_range_t& r, int64_t state_utime) {
  if (!agentIdHolds(r.initiator_id) || !agentIdHolds(r.responder_id)) return "carried range aircraft id out of bounds";
  if (r.initiator_tag < -1 || r.initiator_tag > bounds::kTagIdMax || r.responder_tag < -1 ||
      r.responder_tag > bounds::kTagIdMax)
    return "carried range tag id out of bounds";
  if (r.range_mm < bounds::kCarriedRangeMinMm || r.range_mm > bounds::kCarriedRangeMaxMm)
    return "carried range not in [1 mm, 1000 m]";
  if (r.age_us > bounds::kRangeInStateSkewUs || r.age_us < -bounds::kRangeInStateSkewUs)
    return "carried range time far from its agent state's";
  if (!utimeHolds(state_utime - r.age_us)) return "carried range time out of bounds";
  return "";
}

inline const char* check(const glint::formation_t& m) {
  if (!utimeHolds(m.utime)) return "formation time out of bounds";
  if (!senderIdHolds(m.sender_id)) return "formation sender id out of bounds";
  if (!agentIdHolds(m.leader_id)) return "formation leader id out of bounds";
  if (m.num_agents < 0 || m.num_agents > bounds::kMaxAgents || m.num_agents != static_cast<int32_t>(m.agent_id.size()) ||
      m.offset_m.size() != m.agent_id.size())
    return "formation agent count out of bounds or inconsistent";
  for (int k = 0; k < m.num_agents; ++k) {
    if (!agentIdHolds(m.agent_id[k])) return "formation aircraft id out of bounds";
    for (double v : m.offset_m[k])
      if (!bounds::kOffsetM.holds(v)) return "formation offset not finite or beyond 1 km";
  }
  return "";
}

inline const char* check(const glint::relative_poses_t& m) {
  if (!utimeHolds(m.utime)) return "relative poses time out of bounds";
  if (!agentIdHolds(m.sender_id)) return "relative poses sender id out of bounds";
  if (m.num_poses < 0 || m.num_poses > bounds::kMaxPoses || m.num_poses != static_cast<int32_t>(m.poses.size()))
    return "relative pose count out of bounds or inconsistent";
  for (const auto& p : m.poses) {
    if (!agentIdHolds(p.target_id)) return "relative pose target id out of bounds";
    if (!p.valid) continue;  // an invalid pose carries no numbers worth checking
    if (!utimeHolds(p.utime)) return "relative pose time out of bounds";
    double n2 = 0;
    for (double v : p.position_m) {
      if (!std::isfinite(v)) return "relative pose position not finite";
      n2 += v * v;
    }
    if (!(n2 <= bounds::kEstimateMaxM * bounds::kEstimateMaxM)) return "relative pose position beyond 1 km";
    if (!bounds::kYawRad.holds(p.yaw_rad)) return "relative pose yaw not finite or out of bounds";
  }
  return "";
}

inline const char* check(const glint::pose_summary_t& m) {
  if (!utimeHolds(m.utime)) return "pose summary time out of bounds";
  if (!agentIdHolds(m.sender_id)) return "pose summary sender id out of bounds";
  const std::size_t n = static_cast<std::size_t>(std::max<int32_t>(m.num_poses, 0));
  if (m.num_poses < 0 || m.num_poses > m.num_neighbours || m.num_neighbours > bounds::kMaxPoses ||
      m.target_id.size() != n || m.flags.size() != n || m.sources.size() != n || m.position_cm.size() != n ||
      m.yaw_mrad.size() != n || m.sigma_code.size() != n || m.xy_correlation_pct.size() != n)
    return "pose summary count out of bounds or inconsistent";
  for (std::size_t k = 0; k < n; ++k) {
    if (m.position_cm[k].size() != 3 || m.sigma_code[k].size() != 4) return "pose summary row of the wrong size";
    if (!agentIdHolds(m.target_id[k])) return "pose summary target id out of bounds";
    if (m.yaw_mrad[k] < -3142 || m.yaw_mrad[k] > 3142) return "pose summary yaw out of [-pi, pi]";
    if (m.xy_correlation_pct[k] < -100 || m.xy_correlation_pct[k] > 100) return "pose summary correlation out of [-100, 100] %";
  }
  return "";
}

inline const char* check(const glint::velocity_cmd_t& m) {
  if (!utimeHolds(m.utime)) return "command time out of bounds";
  if (!agentIdHolds(m.sender_id) || !agentIdHolds(m.target_id)) return "command aircraft id out of bounds";
  if (m.mode != glint::velocity_cmd_t::MODE_VELOCITY && m.mode != glint::velocity_cmd_t::MODE_HOVER)
    return "command mode unknown";
  for (double v : m.vel_mps)
    if (!bounds::kCommandSpeedMps.holds(v)) return "commanded velocity not finite or beyond 50 m/s";
  if (!bounds::kYawRateRadps.holds(m.yaw_rate_radps)) return "commanded yaw rate not finite or beyond 20 rad/s";
  return "";
}

inline const char* check(const glint::blob_observation_t& m) {
  if (!utimeHolds(m.utime)) return "blob frame time out of bounds";
  if (!agentIdHolds(m.sender_id)) return "blob frame sender id out of bounds";
  if (m.image_height_px < 0 || m.image_height_px > bounds::kMaxImageSidePx || m.image_width_px < 0 ||
      m.image_width_px > bounds::kMaxImageSidePx)
    return "blob frame image size out of bounds";
  if (!bounds::kHeightM.holds(m.height_m)) return "blob frame height not finite or out of [-10, 1000] m";
  if (!bounds::kTiltRad.holds(m.roll_rad) || !bounds::kTiltRad.holds(m.pitch_rad))
    return "blob frame roll/pitch not finite or beyond pi";
  if (m.num_blobs < 0 || m.num_blobs > bounds::kMaxBlobs || m.num_blobs != static_cast<int32_t>(m.blobs.size()))
    return "blob count out of bounds or inconsistent";
  for (const auto& b : m.blobs) {
    if (!bounds::kPixel.holds(b.row_px) || !bounds::kPixel.holds(b.col_px)) return "blob centroid beyond 1e5 px";
    if (!bounds::kPixel.holds(b.extent_v_px) || !bounds::kPixel.holds(b.extent_h_px)) return "blob extent beyond 1e5 px";
    if (b.area_px < 0) return "blob area negative";
  }
  return "";
}

inline const char* check(const glint::truth_t& m) {
  if (!utimeHolds(m.utime)) return "truth time out of bounds";
  const auto n = static_cast<std::size_t>(m.num_agents);
  if (m.num_agents < 0 || m.num_agents > bounds::kMaxAgents || m.agent_id.size() != n || m.position_m.size() != n ||
      m.vel_mps.size() != n || m.yaw_rad.size() != n || m.frame_yaw_rad.size() != n)
    return "truth agent count out of bounds or inconsistent";
  for (std::size_t k = 0; k < n; ++k) {
    if (!agentIdHolds(m.agent_id[k])) return "truth aircraft id out of bounds";
    for (int a = 0; a < 3; ++a) {
      if (!bounds::kPositionM.holds(m.position_m[k][a])) return "truth position not finite or beyond 10 km";
      if (!bounds::kSpeedMps.holds(m.vel_mps[k][a])) return "truth velocity not finite or beyond 50 m/s";
    }
    if (!bounds::kYawRad.holds(m.yaw_rad[k]) || !bounds::kYawRad.holds(m.frame_yaw_rad[k]))
      return "truth yaw not finite or out of bounds";
  }
  return "";
}

inline const char* check(const glint::image_t& m) {
  if (!utimeHolds(m.utime)) return "image time out of bounds";
  if (m.width_px <= 0 || m.width_px > bounds::kMaxImageSidePx || m.height_px <= 0 ||
      m.height_px > bounds::kMaxImageSidePx)
    return "image size out of bounds";
  if (m.row_stride_bytes < m.width_px || m.size_bytes != static_cast<int32_t>(m.data.size()) ||
      static_cast<int64_t>(m.row_stride_bytes) * (m.height_px - 1) + m.width_px > m.size_bytes)
    return "image stride or byte count inconsistent";
  return "";
}

}  // namespace glint::sanity
