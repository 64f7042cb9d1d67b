// A FORMATION message as the evaluation's shape, once for glint-launch's progress line and
// glint-eval, so both score against the same offsets (entries that are not 3 finite numbers are
// left out).
#pragma once

#include <glint/formation_t.hpp>

#include <algorithm>

#include <Eigen/Core>

#include "swarm/eval.hpp"

namespace glint::eval {

inline FormationShape toFormationShape(const glint::formation_t& msg) {
  FormationShape shape;
  shape.utime = msg.utime;
  shape.leader_id = msg.leader_id;
  const int n = std::min<int>({msg.num_agents, static_cast<int>(msg.agent_id.size()), static_cast<int>(msg.offset_m.size())});
  for (int k = 0; k < n; ++k) {
    if (msg.offset_m[k].size() != 3) continue;
    const Eigen::Vector3d offset_m(msg.offset_m[k][0], msg.offset_m[k][1], msg.offset_m[k][2]);
    if (offset_m.allFinite()) shape.offsets_m[msg.agent_id[k]] = offset_m;
  }
  return shape;
}

}  // namespace glint::eval
