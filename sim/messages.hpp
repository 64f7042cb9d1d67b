// The simulator's events as glint messages: what glint-sim publishes, and what tests and
// benchmarks feed to the agents' code without a bus.
#pragma once

#include <glint/odometry_t.hpp>
#include <glint/truth_t.hpp>
#include <glint/uwb_range_t.hpp>

#include "sim/events.hpp"

namespace glint::sim {

inline glint::uwb_range_t toMessage(const RangeEvent& r) {
  glint::uwb_range_t msg{};
  msg.utime = r.utime;
  msg.sender_id = -1;  // the simulator
  msg.initiator_id = r.id_a;
  msg.responder_id = r.id_b;
  msg.range_m = r.range_m;
  msg.initiator_tag = r.tag_a;
  msg.responder_tag = r.tag_b;
  return msg;
}

inline glint::odometry_t toMessage(const OdometryEvent& o) {
  glint::odometry_t msg{};
  msg.utime = o.utime;
  msg.sender_id = o.id;
  for (int a = 0; a < 3; ++a) msg.vel_mps[a] = o.vel_mps[a];  // frame L_id
  msg.height_m = o.height_m;
  msg.roll_rad = o.roll_rad;
  msg.pitch_rad = o.pitch_rad;
  msg.yaw_rad = o.yaw_rad;
  msg.yaw_rate_radps = o.yaw_rate_radps;
  return msg;
}

inline glint::truth_t toMessage(const TruthEvent& t) {
  glint::truth_t msg{};
  msg.utime = t.utime;
  msg.sender_id = -1;
  msg.num_agents = static_cast<int32_t>(t.agents.size());
  for (const auto& a : t.agents) {
    msg.agent_id.push_back(a.id);
    msg.position_m.push_back({a.position_m.x(), a.position_m.y(), a.position_m.z()});  // frame W
    msg.vel_mps.push_back({a.vel_mps.x(), a.vel_mps.y(), a.vel_mps.z()});
    msg.yaw_rad.push_back(a.yaw_rad);
    msg.frame_yaw_rad.push_back(a.frame_yaw_offset_rad);
  }
  return msg;
}

}  // namespace glint::sim
