// Command authority where the command takes effect: glint-sim (and any flight bridge) moves
// aircraft i only on a CMD_VEL_<i> whose target_id is i, with plausible values
// (sanity/message_checks.hpp). The command's own utime is not used for its timeout: the caller
// stamps it with its own receipt time (World::setVelocityCommand), which no field can change.
#pragma once

#include <glint/velocity_cmd_t.hpp>

#include <Eigen/Core>

#include <string>

#include "sanity/message_checks.hpp"

namespace glint::sim {

// The aircraft a CMD_VEL_<i> channel commands, or -1 for any other channel.
inline int commandChannelId(const std::string& channel) {
  static const std::string prefix = "CMD_VEL_";
  if (channel.size() <= prefix.size() || channel.size() > prefix.size() + 4 || channel.compare(0, prefix.size(), prefix) != 0)
    return -1;
  int id = 0;
  for (std::size_t k = prefix.size(); k < channel.size(); ++k) {
    if (channel[k] < '0' || channel[k] > '9') return -1;
    id = 10 * id + (channel[k] - '0');
  }
  return id;
}

// Why the command may not move its aircraft ("" when it may); *vel_own_mps gets the velocity to
// apply (zero for MODE_HOVER), in the aircraft's own frame.
inline std::string commandRefusal(const std::string& channel, const glint::velocity_cmd_t& cmd, int num_agents,
                                  Eigen::Vector3d* vel_own_mps) {
  const int id = commandChannelId(channel);
  if (id < 0) return "not a CMD_VEL_<id> channel";
  if (cmd.target_id != id) return "command target does not match its channel";
  if (id >= num_agents) return "command for an unknown aircraft";
  if (const char* why = sanity::check(cmd); *why) return why;
  *vel_own_mps = cmd.mode == glint::velocity_cmd_t::MODE_HOVER
                     ? Eigen::Vector3d::Zero()
                     : Eigen::Vector3d(cmd.vel_mps[0], cmd.vel_mps[1], cmd.vel_mps[2]);
  return "";
}

}  // namespace glint::sim
