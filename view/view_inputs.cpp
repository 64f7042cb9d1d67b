#include "view/view_inputs.hpp"

#include <cmath>

#include "geometry/compact_covariance.hpp"
#include "sanity/message_checks.hpp"

namespace glint::view {

int channelId(const std::string& channel) {
  const auto cut = channel.find_last_of('_');
  if (cut == std::string::npos || cut + 1 >= channel.size() || channel.size() - cut - 1 > 4) return -1;
  int id = 0;
  for (std::size_t k = cut + 1; k < channel.size(); ++k) {
    if (channel[k] < '0' || channel[k] > '9') return -1;
    id = id * 10 + (channel[k] - '0');
  }
  return sanity::agentIdHolds(id) ? id : -1;
}

const char* toInput(const glint::truth_t& m, TruthInput* out) {
  if (const char* why = sanity::check(m); *why) return why;
  out->utime = m.utime;
  out->agents.clear();
  for (int k = 0; k < m.num_agents; ++k) {
    AgentTruth a;
    a.id = m.agent_id[k];
    for (int i = 0; i < 3; ++i) {
      a.position_m[i] = m.position_m[k][i];
      a.vel_mps[i] = m.vel_mps[k][i];
    }
    a.yaw_rad = m.yaw_rad[k];
    a.frame_yaw_rad = m.frame_yaw_rad[k];
    out->agents.push_back(a);
  }
  return "";
}

const char* toInput(const glint::relative_poses_t& m, const std::string& channel, EstimatesInput* out) {
  if (const char* why = sanity::check(m); *why) return why;
  // Observer i speaks on REL_POSE_i only: anything else is someone speaking for it.
  if (channelId(channel) != m.sender_id) return "relative poses sender is not the channel's aircraft";
  out->utime = m.utime;
  out->observer_id = m.sender_id;
  out->poses.clear();
  for (const auto& p : m.poses) {
    EstimateInput e;
    e.target_id = p.target_id;
    e.source = p.source;
    e.sources = p.sources;
    e.valid = p.valid;
    e.stale = p.stale;
    if (p.valid) {
      for (int i = 0; i < 3; ++i) e.position_m[i] = p.position_m[i];
      e.yaw_rad = p.yaw_rad;
      // Not in the bounds table: a non-finite or absurd covariance only loses its ellipse.
      for (int i = 0; i < 16; ++i) {
        const double c = p.covariance[i];
        e.covariance[i] = (std::isfinite(c) && std::abs(c) <= 1e6) ? c : NAN;
      }
    }
    e.num_measurements = p.num_measurements < 0 ? 0 : p.num_measurements;
    e.age_s = (std::isfinite(p.age_s) && p.age_s >= 0 && p.age_s <= 1e6) ? p.age_s : 0;
    out->poses.push_back(e);
  }
  return "";
}

const char* toInput(const glint::pose_summary_t& m, const std::string& channel, EstimatesInput* out) {
  if (const char* why = sanity::check(m); *why) return why;
  if (channelId(channel) != m.sender_id) return "pose summary sender is not the channel's aircraft";
  out->utime = m.utime;
  out->observer_id = m.sender_id;
  out->poses.clear();
  for (int k = 0; k < m.num_poses; ++k) {
    EstimateInput e;
    e.target_id = m.target_id[k];
    e.sources = m.sources[k];
    e.valid = (m.flags[k] & glint::pose_summary_t::FLAG_VALID) != 0;
    e.stale = (m.flags[k] & glint::pose_summary_t::FLAG_STALE) != 0;
    if (e.valid) {
      for (int i = 0; i < 3; ++i) e.position_m[i] = 0.01 * m.position_cm[k][i];
      e.yaw_rad = 1e-3 * m.yaw_mrad[k];
      for (double& c : e.covariance) c = 0;
      double sigma[4];
      for (int i = 0; i < 4; ++i) {
        sigma[i] = geometry::sigmaFromCode(m.sigma_code[k][i]);
        e.covariance[5 * i] = sigma[i] * sigma[i];
      }
      e.covariance[1] = e.covariance[4] = 0.01 * m.xy_correlation_pct[k] * sigma[0] * sigma[1];
    }
    out->poses.push_back(e);
  }
  return "";
}

const char* toInput(const glint::formation_t& m, FormationInput* out) {
  if (const char* why = sanity::check(m); *why) return why;
  out->utime = m.utime;
  out->leader_id = m.leader_id;
  out->offsets_m.clear();
  for (int k = 0; k < m.num_agents; ++k)
    out->offsets_m.push_back({m.agent_id[k], Vec3{m.offset_m[k][0], m.offset_m[k][1], m.offset_m[k][2]}});
  return "";
}

const char* toInput(const glint::status_t& m, const std::string& channel, StatusInput* out) {
  if (!sanity::senderIdHolds(m.sender_id)) return "status sender id out of bounds";
  if (m.utime < 0 || m.utime > sanity::bounds::kUtimeMaxUs) return "status time out of bounds";
  for (double v : {m.uptime_s, m.receive_rate_hz, m.publish_rate_hz})
    if (!std::isfinite(v) || v < 0 || v > 1e9) return "status rate or uptime not finite or out of bounds";
  for (int64_t v : {m.messages_received, m.messages_published, m.decode_errors, m.rejected_inputs, m.dropped})
    if (v < 0) return "status counter negative";
  if (channel.size() > 128) return "status channel name too long";
  out->channel = channel;
  out->wall_utime = m.utime;
  out->sender_id = m.sender_id;
  out->process = m.process;
  out->state = m.state;
  out->uptime_s = m.uptime_s;
  out->received = m.messages_received;
  out->published = m.messages_published;
  out->decode_errors = m.decode_errors;
  out->rejected = m.rejected_inputs;
  out->dropped = m.dropped;
  out->receive_rate_hz = m.receive_rate_hz;
  out->publish_rate_hz = m.publish_rate_hz;
  out->detail = m.detail;
  return "";
}

}  // namespace glint::view
