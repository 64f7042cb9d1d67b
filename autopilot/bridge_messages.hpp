// The bridge's plain structs as glint messages and back: the one place an odometry sample becomes
// an odometry_t (the live bridge and glint-import's telemetry logs both publish through it) and a
// velocity_cmd_t becomes a bridge command.
#pragma once

#include <glint/odometry_t.hpp>
#include <glint/velocity_cmd_t.hpp>

#include "autopilot/bridge.hpp"
#include "autopilot/telemetry.hpp"

namespace glint::autopilot {

inline glint::odometry_t toMessage(const OdometrySample& s, int aircraft_id) {
  glint::odometry_t m{};
  m.utime = s.utime;
  m.sender_id = aircraft_id;
  for (int a = 0; a < 3; ++a) m.vel_mps[a] = s.vel_mps[a];  // L_i
  m.height_m = s.height_m;
  m.roll_rad = s.roll_rad;
  m.pitch_rad = s.pitch_rad;
  m.yaw_rad = s.yaw_rad;
  m.yaw_rate_radps = s.yaw_rate_radps;
  return m;
}

// A checked command (sanity::check passed) as the bridge's command, in L_i.
inline VelocityCommand fromMessage(const glint::velocity_cmd_t& cmd) {
  VelocityCommand c;
  c.hover = cmd.mode == glint::velocity_cmd_t::MODE_HOVER;
  if (!c.hover) c.vel_mps = {cmd.vel_mps[0], cmd.vel_mps[1], cmd.vel_mps[2]};
  c.yaw_rate_radps = c.hover ? 0.0 : cmd.yaw_rate_radps;
  return c;
}

}  // namespace glint::autopilot
