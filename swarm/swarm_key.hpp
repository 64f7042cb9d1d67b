// Which swarm key a launched run signs with: --swarm-key when given, else the scenario's
// swarm_key (a path relative to the scenario file, made absolute by sim::loadScenario), else none.
// A scenario's key is checked here, before anything starts, so a missing, unreadable or too short
// key file is one clear error naming the scenario rather than a child dying at start-up.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "runtime/signing.hpp"
#include "swarm/swarm_config.hpp"

namespace glint::swarm {

// The absolute path of the run's key file ("" for an unsigned run); throws std::runtime_error.
inline std::string runSwarmKeyPath(const std::string& command_line_key, const SwarmConfig& config) {
  std::string path = command_line_key;
  if (path.empty() && !config.scenario.swarm_key_path.empty()) {
    path = config.scenario.swarm_key_path;
    try {
      (void)runtime::SwarmKey::fromFile(path);
    } catch (const std::exception& e) {
      throw std::runtime_error(config.scenario_path + ": swarm_key: " + e.what());
    }
  }
  // The children get an absolute path, whatever their working directory.
  return path.empty() ? path : std::filesystem::absolute(path).string();
}

}  // namespace glint::swarm
