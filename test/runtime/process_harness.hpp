// Helpers for multi-process tests: a private network namespace for the whole test process (so
// nothing leaves the machine and parallel tests cannot hear each other), the InNamespace fixture
// that enters it, child processes with their stderr kept in a file, a process's heartbeats heard
// on a bus, and the files a run leaves (whole files, JSON).
#pragma once

#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <glint/status_t.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "runtime/bus.hpp"
#include "runtime/child_process.hpp"
#include "runtime/lcm_url.hpp"

namespace glint::testing {

inline constexpr const char* kTestLcmUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

// The placement glint-launch gives a scenario whose simulator drives the aircraft directly (no
// emulated autopilot or radio; swarm::busPlacement): odometry and commands on each aircraft's
// link, ranges on both ends' links.
inline constexpr const char* kDirectSimPlacement = "CMD_VEL=link,ODOM=link,UWB_RANGE=link";

// Every bus glint-launch --buses split gives a swarm of `aircraft` on kTestLcmUrl (docs/buses.md),
// for a test process that must reach them all from the aircraft's host: a probe, an attacker.
inline glint::runtime::BusUrls launchedBuses(int aircraft, const std::string& placement = kDirectSimPlacement) {
  glint::runtime::BusUrls urls{kTestLcmUrl, {}, glint::runtime::simBusUrl(kTestLcmUrl),
                               glint::runtime::BusPlacement::parse(placement)};
  urls.telemetry = glint::runtime::telemetryBusUrl(kTestLcmUrl);
  urls.command = glint::runtime::commandBusUrl(kTestLcmUrl);
  for (int id = 0; id < aircraft; ++id) {
    urls.onboard.push_back(glint::runtime::onboardBusUrl(kTestLcmUrl, id));
    urls.links[id] = glint::runtime::linkBusUrl(kTestLcmUrl, id);
  }
  return urls;
}
// The buses of a run glint-launch is starting in run_dir, from its buses.json (written before any
// child starts; waited for up to 5 s): every one of them, placed as the run places its channels.
// A run on one bus (or no buses.json in time): kTestLcmUrl alone.
inline glint::runtime::BusUrls busesOfRun(const std::string& run_dir) {
  nlohmann::json j;
  for (int k = 0; k < 250; ++k) {
    std::ifstream in(run_dir + "/buses.json");
    if (in) j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_object()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  glint::runtime::BusUrls urls{kTestLcmUrl, {}, "", {}};
  if (!j.is_object() || j.value("mode", "") != "split") return urls;
  urls.swarm = j.value("swarm", std::string(kTestLcmUrl));
  urls.sim = j.value("sim", std::string());
  urls.telemetry = j.value("telemetry", std::string());
  urls.command = j.value("command", std::string());
  if (j.contains("onboard") && j["onboard"].is_object())
    for (const auto& [id, url] : j["onboard"].items()) urls.onboard.push_back(url.get<std::string>());
  if (j.contains("link") && j["link"].is_object())
    for (const auto& [id, url] : j["link"].items()) urls.links[std::stoi(id)] = url.get<std::string>();
  urls.placement = glint::runtime::BusPlacement::parse(j.value("placement", std::string()));
  return urls;
}

// The same as a ground tool's command-line options (after --lcm-url kTestLcmUrl).
inline std::vector<std::string> launchedBusArgs(int aircraft, const std::string& placement = kDirectSimPlacement) {
  std::vector<std::string> args{"--sim-url", glint::runtime::simBusUrl(kTestLcmUrl), "--bus-placement", placement,
                                "--telemetry-url", glint::runtime::telemetryBusUrl(kTestLcmUrl),
                                "--command-url", glint::runtime::commandBusUrl(kTestLcmUrl)};
  for (int id = 0; id < aircraft; ++id)
    args.insert(args.end(), {"--onboard-url", glint::runtime::onboardBusUrl(kTestLcmUrl, id), "--link-url",
                             std::to_string(id) + "=" + glint::runtime::linkBusUrl(kTestLcmUrl, id)});
  return args;
}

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

// Spins the bus until pred() holds or the timeout passes; false on the timeout.
template <class Pred>
bool spinUntil(glint::runtime::Bus& bus, Pred pred, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    bus.spinOnce(20);
  }
  return true;
}

// The heartbeats (status_t) heard on a bus on the channels matching channel_regex, optionally
// only those of one process name: how many, and the last.
struct Heartbeats {
  glint::status_t last{};
  int beats = 0;
  Heartbeats(glint::runtime::Bus& bus, const std::string& channel_regex, std::string process = "")
      : bus_(bus), process_(std::move(process)) {
    bus.subscribe<glint::status_t>(channel_regex, [this](const glint::status_t& s, const std::string&) {
      if (!process_.empty() && s.process != process_) return;
      last = s;
      ++beats;
    }, 100);
  }
  // Waits until at least n heartbeats were heard in all.
  bool awaitCount(int n, std::chrono::milliseconds timeout) { return spinUntil(bus_, [&] { return beats >= n; }, timeout); }
  // Waits for one more heartbeat than heard so far.
  bool awaitNext(std::chrono::milliseconds timeout) { return awaitCount(beats + 1, timeout); }

 private:
  glint::runtime::Bus& bus_;
  std::string process_;
};

// A whole file (empty when it cannot be read).
inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A JSON file; null when it is missing, a discarded value when it does not parse.
inline nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

inline int countOccurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) ++n;
  return n;
}

}  // namespace glint::testing
