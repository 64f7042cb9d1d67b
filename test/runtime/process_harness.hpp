// Helpers for multi-process tests: a private network namespace for the whole test process (so
// nothing leaves the machine and parallel tests cannot hear each other), the InNamespace fixture
// that enters it, and child processes with their stderr kept in a file.
#pragma once

#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "runtime/child_process.hpp"

namespace glint::testing {

inline constexpr const char* kTestLcmUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

// Moves this process into a new network namespace with lo up and 224.0.0.0/4 routed to lo.
// Returns an empty string on success, else why it could not (not root, no unshare).
inline std::string enterPrivateNetworkNamespace() {
  static std::optional<std::string> result;
  if (result) return *result;
  if (geteuid() != 0) return *(result = std::string("needs root for unshare(CLONE_NEWNET)"));
  if (unshare(CLONE_NEWNET) != 0) return *(result = std::string("unshare(CLONE_NEWNET) failed"));
  if (std::system("ip link set lo up && ip route add 224.0.0.0/4 dev lo") != 0)
    return *(result = std::string("could not bring lo up / add the multicast route (iproute2 missing?)"));
  return *(result = std::string());
}

inline std::string binDir() {
  if (const char* env = std::getenv("GLINT_BIN_DIR")) return env;
  return GLINT_BIN_DIR;
}

using Child = glint::runtime::ChildProcess;

// A test that runs inside the private network namespace (skipped when it cannot be entered).
class InNamespace : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = enterPrivateNetworkNamespace();
    if (!why.empty()) GTEST_SKIP() << "multi-process tests skipped: " << why;
  }
  // Unique per test process: several builds may run the suite at once.
  std::string logPath(const std::string& name) const {
    return ::testing::TempDir() + "/" + name + "_" + std::to_string(getpid()) + ".log";
  }
};

inline int countOccurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) ++n;
  return n;
}

}  // namespace glint::testing
