// A child process with its output in a file: what glint-launch and the multi-process tests use
// to start, watch and stop processes.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace glint::runtime {

class ChildProcess {
 public:
  // Environment changes for the child: NAME=value, or an empty value to remove NAME.
  using Environment = std::vector<std::pair<std::string, std::string>>;
  // Starts argv (argv[0] looked up in PATH when it has no '/'); stdout and stderr go to log_path
  // (empty: this process's own); the child's environment is this process's with env applied.
  ChildProcess(std::vector<std::string> argv, std::string log_path, const Environment& env = {});
  ~ChildProcess();  // kills a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  const std::vector<std::string>& argv() const { return argv_; }
  void signal(int sig) const;
  bool alive();  // reaps the child once it has exited
  // Waits up to timeout for the exit; the exit code, or -1 on timeout, -(128+sig) when killed.
  int waitExit(std::chrono::milliseconds timeout);
  // SIGTERM, then SIGKILL after grace; returns the exit code as waitExit.
  int stop(std::chrono::milliseconds grace, int first_signal = 15 /*SIGTERM*/);
  bool exited() const { return exited_; }
  int exitCode() const;     // valid once exited()
  std::string describeExit() const;  // "exit code 3", "killed by signal 11"
  std::string output() const;        // the log file's contents

 private:
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
};

}  // namespace glint::runtime
