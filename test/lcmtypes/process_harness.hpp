// Helpers for multi-process tests: a private network namespace for the whole test process (so
// nothing leaves the machine and parallel tests cannot hear each other), and child processes
// with their stderr kept in a file.
#pragma once

#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <fcntl.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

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

class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log_path) : log_path_(log_path) {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  void signal(int sig) { kill(pid_, sig); }
  bool alive() {
    if (exited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      status_ = status;
      return false;
    }
    return true;
  }
  // Waits up to timeout for the exit; returns the exit code, or -1 on timeout / signal death.
  int waitExit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (alive()) {
      if (std::chrono::steady_clock::now() > deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  std::string output() const {
    std::ifstream in(log_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string log_path_;
};

inline int countOccurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) ++n;
  return n;
}

}  // namespace glint::testing
