#include "runtime/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace glint::runtime {

namespace {

// This process's environment with the changes applied, as "NAME=value" strings (built before the
// fork: the child of a threaded parent may only exec).
std::vector<std::string> childEnvironment(const ChildProcess::Environment& env) {
  std::vector<std::string> out;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    bool replaced = false;
    for (const auto& [key, value] : env) replaced = replaced || key == name;
    if (!replaced) out.push_back(entry);
  }
  for (const auto& [key, value] : env)
    if (!value.empty()) out.push_back(key + "=" + value);
  return out;
}

}  // namespace

ChildProcess::ChildProcess(std::vector<std::string> argv, std::string log_path, const Environment& env)
    : argv_(std::move(argv)), log_path_(std::move(log_path)) {
  if (argv_.empty()) throw std::invalid_argument("ChildProcess: empty argv");
  std::vector<std::string> environment = childEnvironment(env);
  std::vector<char*> envp;
  for (auto& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<char*> args;
  for (auto& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    const int fd = log_path_.empty() ? -1 : open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    setpgid(0, 0);  // its own group: a Ctrl-C meant for the parent does not hit it twice
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // and it stops if the parent dies without stopping it
    if (getppid() == 1) _exit(127);    // the parent died before prctl took effect
    execvpe(args[0], args.data(), envp.data());
    _exit(127);
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exited_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

void ChildProcess::signal(int sig) const {
  if (pid_ > 0 && !exited_) kill(pid_, sig);
}

bool ChildProcess::alive() {
  if (exited_ || pid_ <= 0) return false;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) {
    exited_ = true;
    status_ = status;
    return false;
  }
  return true;
}

int ChildProcess::exitCode() const {
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) return -(128 + WTERMSIG(status_));
  return -1;
}

int ChildProcess::waitExit(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (alive()) {
    if (std::chrono::steady_clock::now() > deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return exitCode();
}

int ChildProcess::stop(std::chrono::milliseconds grace, int first_signal) {
  if (!alive()) return exitCode();
  signal(first_signal);
  if (waitExit(grace) != -1 || exited_) return exitCode();
  signal(SIGKILL);
  waitExit(std::chrono::milliseconds(2000));
  return exitCode();
}

std::string ChildProcess::describeExit() const {
  if (!exited_) return "running";
  if (WIFEXITED(status_)) return "exit code " + std::to_string(WEXITSTATUS(status_));
  if (WIFSIGNALED(status_)) return "killed by signal " + std::to_string(WTERMSIG(status_));
  return "unknown exit";
}

std::string ChildProcess::output() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace glint::runtime
