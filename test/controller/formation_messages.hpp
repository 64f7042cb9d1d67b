// FORMATION messages the controller-node tests share.
#pragma once

#include <glint/formation_t.hpp>

namespace glint::testing {

// Leader 0; followers 1 and 2 at offsets (1, 1, 0) m and (-1, 1, 0) m from it.
inline formation_t threeAircraftFormation() {
  formation_t f{};
  f.leader_id = 0;
  f.agent_id = {0, 1, 2};
  f.offset_m = {{0, 0, 0}, {1, 1, 0}, {-1, 1, 0}};
  f.num_agents = 3;
  return f;
}

}  // namespace glint::testing
