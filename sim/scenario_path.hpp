// Where scenarios live: a path as given, else config/scenarios/NAME.yaml under $GLINT_CONFIG_DIR,
// the install prefix's share/glint/config, or the source tree's config/ (compiled in; the build
// tree). runtime/data_dir.hpp says why in that order.
#pragma once
#include <fstream>
#include <string>

#include "runtime/data_dir.hpp"

namespace glint::sim {

inline std::string configDir() {
  return runtime::dataDir("GLINT_CONFIG_DIR", "config", GLINT_DEFAULT_CONFIG_DIR);
}

inline std::string resolveScenarioPath(const std::string& name_or_path) {
  if (std::ifstream(name_or_path).good()) return name_or_path;
  return configDir() + "/scenarios/" + name_or_path + ".yaml";
}

// The camera's calibration file: an absolute path as given, else relative to configDir().
inline std::string calibrationPath(const std::string& calibration) {
  if (!calibration.empty() && calibration.front() == '/') return calibration;
  return configDir() + "/" + calibration;
}

}  // namespace glint::sim
