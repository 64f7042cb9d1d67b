// SIGINT is honoured within 1 s whatever arrives: a clean stop exits 0 at once; a handler stuck on
// one input lets the stop watchdog end the process (exit code 3, said on stderr) within 0.9 s.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <thread>

#include "runtime/process.hpp"

namespace {

// Forks a process whose Process::run has a 50 ms timer; stuck: the timer's second call never
// returns. Sends SIGINT after 300 ms; the exit code and the seconds from the signal to the exit.
std::pair<int, double> stopAfterSigint(bool stuck) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    glint::runtime::ProcessOptions o;
    o.lcm_url = "memq://";
    o.log_level = "off";
    glint::runtime::Process p("glint-watchdog-test", o);
    int calls = 0;
    p.bus().addTimer(std::chrono::milliseconds(50), [&] {
      if (stuck && ++calls == 2)
        for (;;) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    });
    ::_exit(p.run());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto start = std::chrono::steady_clock::now();
  ::kill(pid, SIGINT);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(3)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return {-1, 3.0};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status), s};
}

}  // namespace

TEST(StopWatchdog, ACleanStopExitsZeroAtOnce) {
  const auto [code, s] = stopAfterSigint(false);
  EXPECT_EQ(code, 0);
  EXPECT_LT(s, 0.5);
}

TEST(StopWatchdog, AStuckHandlerIsEndedWithinOneSecond) {
  const auto [code, s] = stopAfterSigint(true);
  EXPECT_EQ(code, 3);
  EXPECT_GE(s, 0.8);
  EXPECT_LT(s, 1.05);  // 0.9 s, and the scheduling of a loaded machine
}
