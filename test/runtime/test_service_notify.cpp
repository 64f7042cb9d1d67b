// The service manager's notification protocol (runtime/service_notify.hpp): the notifier and the
// listener against each other, the environment's rules, and a real glint process against this
// test as a stand-in supervisor: READY=1, a WATCHDOG=1 every quarter period from its loop, none
// while it is stopped (SIGSTOP: a hang), again after SIGCONT, STOPPING=1 on SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "runtime/child_process.hpp"
#include "runtime/service_notify.hpp"

using glint::runtime::ChildProcess;
using glint::runtime::NotifyListener;
using glint::runtime::ServiceNotifier;
using namespace std::chrono_literals;

namespace {

std::string uniqueName(const std::string& what) { return "@glint-test-" + std::to_string(getpid()) + "-" + what; }

// Lines received within `for_ms`.
std::vector<std::string> listen(NotifyListener& l, std::chrono::milliseconds for_ms) {
  std::vector<std::string> out;
  const auto end = std::chrono::steady_clock::now() + for_ms;
  while (std::chrono::steady_clock::now() < end) {
    for (auto& line : l.receive()) out.push_back(line);
    std::this_thread::sleep_for(5ms);
  }
  return out;
}

int count(const std::vector<std::string>& lines, const std::string& what) {
  int n = 0;
  for (const auto& l : lines) n += l == what;
  return n;
}

struct ScopedEnv {
  explicit ScopedEnv(std::vector<std::pair<std::string, std::string>> vars) : vars_(std::move(vars)) {
    for (const auto& [k, v] : vars_) v.empty() ? ::unsetenv(k.c_str()) : ::setenv(k.c_str(), v.c_str(), 1);
  }
  ~ScopedEnv() {
    for (const auto& [k, v] : vars_) ::unsetenv(k.c_str());
  }
  std::vector<std::pair<std::string, std::string>> vars_;
};

}  // namespace

TEST(ServiceNotify, NotifierAndListenerAgree) {
  const std::string name = uniqueName("pair");
  NotifyListener listener(name);
  ScopedEnv env({{"NOTIFY_SOCKET", name}, {"WATCHDOG_USEC", "400000"}, {"WATCHDOG_PID", ""}});
  ServiceNotifier n;
  ASSERT_TRUE(n.enabled());
  EXPECT_EQ(n.watchdogUs(), 400000);
  EXPECT_TRUE(n.send("READY=1\nSTATUS=up"));
  EXPECT_TRUE(n.send("WATCHDOG=1"));
  const auto lines = listen(listener, 50ms);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "READY=1");
  EXPECT_EQ(lines[1], "STATUS=up");
  EXPECT_EQ(lines[2], "WATCHDOG=1");
}

TEST(ServiceNotify, TheEnvironmentsRules) {
  {
    ScopedEnv env({{"NOTIFY_SOCKET", ""}, {"WATCHDOG_USEC", "400000"}});
    ServiceNotifier n;  // no socket: nothing to do
    EXPECT_FALSE(n.enabled());
    EXPECT_FALSE(n.send("READY=1"));
  }
  {
    ScopedEnv env({{"NOTIFY_SOCKET", "relative/path"}, {"WATCHDOG_USEC", ""}});
    EXPECT_FALSE(ServiceNotifier().enabled());
  }
  {
    ScopedEnv env({{"NOTIFY_SOCKET", uniqueName("x")}, {"WATCHDOG_USEC", "400000"}, {"WATCHDOG_PID", "1"}});
    ServiceNotifier n;  // another process's watchdog
    EXPECT_TRUE(n.enabled());
    EXPECT_EQ(n.watchdogUs(), 0);
  }
  for (const char* bad : {"-5", "0", "12abc", "99999999999999999999"}) {
    ScopedEnv env({{"NOTIFY_SOCKET", uniqueName("y")}, {"WATCHDOG_USEC", bad}});
    EXPECT_EQ(ServiceNotifier().watchdogUs(), 0) << bad;
  }
  EXPECT_THROW(NotifyListener("no-slash"), std::runtime_error);
}

// glint-controller as any glint process: the test is its supervisor.
TEST(ServiceNotify, AProcessPingsFromItsLoopAndNotWhileStopped) {
  const std::string name = uniqueName("controller");
  NotifyListener listener(name);
  ChildProcess child({std::string(GLINT_BIN_DIR) + "/glint-controller", "--id", "0", "--lcm-url", "memq://",
                      "--log-level", "warn"},
                     ::testing::TempDir() + "/glint_notify_controller.log",
                     {{"NOTIFY_SOCKET", name}, {"WATCHDOG_USEC", "400000"}, {"WATCHDOG_PID", ""}});
  // A quarter of 400 ms: a ping every 100 ms.
  const auto running = listen(listener, 1500ms);
  EXPECT_EQ(count(running, "READY=1"), 1) << child.output();
  const int pings = count(running, "WATCHDOG=1");
  EXPECT_GE(pings, 10) << child.output();
  EXPECT_LE(pings, 16);
  child.signal(SIGSTOP);
  listen(listener, 50ms);  // a ping already on its way
  EXPECT_EQ(count(listen(listener, 800ms), "WATCHDOG=1"), 0) << "pings from a stopped process";
  child.signal(SIGCONT);
  EXPECT_GE(count(listen(listener, 600ms), "WATCHDOG=1"), 3);
  child.signal(SIGTERM);
  EXPECT_EQ(child.waitExit(5000ms), 0) << child.output();
  EXPECT_EQ(count(listen(listener, 50ms), "STOPPING=1"), 1);
}
