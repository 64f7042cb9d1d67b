// Where the shared data sets are: env GLINT_SHARED_DIR, else the compile-time default.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <string>

namespace glint::test {
inline std::filesystem::path sharedDir() {
  if (const char* env = std::getenv("GLINT_SHARED_DIR"); env && *env) return env;
  return GLINT_SHARED_DIR;
}
}  // namespace glint::test
