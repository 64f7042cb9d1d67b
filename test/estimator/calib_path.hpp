// The calibration the reflection tests use: the committed default (always present). Other real
// calibrations under $GLINT_SHARED_DIR/data/ocamcalib (else the compile-time default).
#pragma once
#include <cstdlib>
#include <filesystem>
#include <string>

namespace glint::test {
inline std::string defaultCalib() {
  return std::string(GLINT_SOURCE_DIR) + "/config/cameras/calib_results_bf_uv_fe.txt";
}
#ifdef GLINT_SHARED_DIR
inline std::filesystem::path sharedDir() {
  if (const char* env = std::getenv("GLINT_SHARED_DIR"); env && *env) return env;
  return GLINT_SHARED_DIR;
}
#endif
}  // namespace glint::test
