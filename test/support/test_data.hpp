// Where the tests find their data; the one place that decides it (see test/data/README.md).
//  - testDataDir(): test/data in the source tree, real data copied into glint together with its
//    licence. Always present, also in a bare clone.
//  - sharedDir(): the team's shared folder, whose data/ holds real data glint may not
//    redistribute (GPL frames, files without a licence). The environment variable
//    GLINT_SHARED_DIR wins if set and non-empty, else the CMake cache variable of the same name
//    (default <source>/../shared). A test that needs it skips when it is absent:
//    GLINT_SKIP_WITHOUT_SHARED(path) gives the message.
//  - defaultCalib(): the default camera calibration shipped in config/cameras/.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <string>

namespace glint::test {

inline std::filesystem::path testDataDir() { return GLINT_TEST_DATA_DIR; }

inline std::filesystem::path sharedDir() {
  if (const char* env = std::getenv("GLINT_SHARED_DIR"); env && *env) return env;
  return GLINT_SHARED_DIR;
}

inline std::filesystem::path sharedDataDir() { return sharedDir() / "data"; }

inline std::string defaultCalib() {
  return std::string(GLINT_TEST_SOURCE_DIR) + "/config/cameras/calib_results_bf_uv_fe.txt";
}

// The skip message of a test whose non-redistributable data is missing.
inline std::string missingShared(const std::filesystem::path& path) {
  return "not found: " + path.string() +
         " (real data glint may not redistribute, so it is not in test/data; set GLINT_SHARED_DIR "
         "to the folder holding data/ to run this test)";
}

}  // namespace glint::test

// Skip the current GoogleTest test with a clear message when `path` does not exist.
#define GLINT_SKIP_WITHOUT_SHARED(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << glint::test::missingShared(path)
