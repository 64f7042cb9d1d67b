#include "swarm/supervised_set.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

namespace glint::swarm {

namespace fs = std::filesystem;

SupervisedSet::SupervisedSet(RestartPolicy policy, std::string log_dir)
    : supervisor_(policy), log_dir_(std::move(log_dir)) {}

void SupervisedSet::setHangTimeout(double hang_timeout_s, double start_grace_s) {
  hang_timeout_s_ = hang_timeout_s;
  start_grace_s_ = start_grace_s;
}

void SupervisedSet::launch(Entry& e, const std::string& log_name, double now_s) {
  // Not the launcher's own supervisor's socket: a child pings only the watchdog given to it.
  runtime::ChildProcess::Environment env{{"NOTIFY_SOCKET", ""}, {"WATCHDOG_USEC", ""}, {"WATCHDOG_PID", ""}};
  e.notify.reset();
  if (hang_timeout_s_ > 0 && e.supervised) {
    // Abstract names: no file to clean up, no path-length limit; unique per launcher and start.
    const std::string name = "@glint-launch-" + std::to_string(::getpid()) + "-" + e.name + "-" +
                             std::to_string(supervisor_.restarts(e.name));
    e.notify = std::make_unique<runtime::NotifyListener>(name);
    env = {{"NOTIFY_SOCKET", name},
           {"WATCHDOG_USEC", std::to_string(static_cast<long long>(hang_timeout_s_ * 1e6))},
           {"WATCHDOG_PID", ""}};
  }
  e.child = std::make_unique<runtime::ChildProcess>(e.argv, (fs::path(log_dir_) / log_name).string(), env);
  e.waiting = false;
  e.handled = false;
  e.hung = false;
  e.ready = false;
  e.alive_at_s = now_s;
  supervisor_.onStarted(e.name, now_s);
}

void SupervisedSet::watch(Entry& e, double now_s, double sim_s) {
  if (!e.notify || e.hung) return;
  for (const auto& line : e.notify->receive()) {
    if (line == "WATCHDOG=1" || line == "READY=1") e.alive_at_s = now_s;
    if (line == "READY=1") e.ready = true;
  }
  const double limit = e.ready ? hang_timeout_s_ : std::max(hang_timeout_s_, start_grace_s_);
  e.silent_s = now_s - e.alive_at_s;
  if (e.silent_s <= limit) return;
  // Hung (or stopped): SIGKILL reaches a stopped process too; its death is handled as any other.
  e.child->signal(SIGKILL);
  e.hung = true;
  ++hangs_[e.name];
  events_.push_back({{"process", e.name}, {"event", "hung"}, {"silent_s", e.silent_s}, {"sim_s", sim_s},
                     {"ready", e.ready}});
}

void SupervisedSet::start(const std::string& name, std::vector<std::string> argv, bool supervised, bool ends_run) {
  Entry e;
  e.name = name;
  e.argv = std::move(argv);
  e.supervised = supervised;
  e.ends_run = ends_run;
  const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  launch(e, name + ".log", now_s);
  entries_.push_back(std::move(e));
}

std::string SupervisedSet::poll(double now_s, double sim_s, bool* finished) {
  for (auto& e : entries_) {
    if (e.waiting) {
      if (now_s < e.restart_at_s) continue;
      const int n = supervisor_.restarts(e.name);
      launch(e, e.name + ".restart" + std::to_string(n) + ".log", now_s);
      events_.push_back({{"process", e.name}, {"event", "restarted"}, {"restart", n}, {"sim_s", sim_s}});
      continue;
    }
    if (e.handled) continue;
    if (e.child->alive()) {
      watch(e, now_s, sim_s);
      continue;
    }
    e.handled = true;
    char silent[32];
    std::snprintf(silent, sizeof(silent), "%.1f", e.silent_s);
    const std::string why = e.hung ? "hung: no watchdog ping for " + std::string(silent) + " s, killed"
                                   : e.child->describeExit();
    if (e.ends_run && e.child->exitCode() == 0) {
      *finished = true;
      return {};
    }
    if (!e.supervised) {
      e.fatal = true;
      return e.name + " (" + why + ")";
    }
    const RestartDecision d = supervisor_.onDeath(e.name, now_s);
    events_.push_back({{"process", e.name}, {"event", "died"}, {"exit", why}, {"sim_s", sim_s},
                       {"restart", d.restart ? d.restart_number : 0}, {"backoff_s", d.backoff_s}});
    e.fatal = !d.restart;
    if (!d.restart)
      return e.name + " (" + why + "; restart budget of " + std::to_string(supervisor_.policy().budget) + " spent)";
    e.waiting = true;
    e.restart_at_s = d.at_s;
  }
  return {};
}

bool SupervisedSet::signal(const std::string& name, int sig) {
  for (auto& e : entries_) {
    if (e.name != name || e.waiting || !e.child->alive()) continue;
    e.child->signal(sig);
    return true;
  }
  return false;
}

void SupervisedSet::noteKill(const std::string& name, const std::string& signal_name, double at_s, double sim_s,
                             bool sent) {
  kills_.push_back({{"process", name}, {"signal", signal_name}, {"at_s", at_s}, {"sim_s", sim_s}, {"sent", sent}});
}

std::vector<std::string> SupervisedSet::stopAll() {
  std::vector<std::string> crashed;
  for (auto& e : entries_) {
    if (e.waiting) continue;  // died and was to be restarted: counted as a restart, not a crash
    const bool was_alive = e.child->alive();
    const int code = e.child->stop(std::chrono::milliseconds(2000));
    // A death already handled was restarted or reported as the fatal one.
    if (!was_alive && e.handled && e.supervised && !e.fatal) continue;
    if ((!was_alive && !(e.ends_run && code == 0)) || (was_alive && code != 0))
      crashed.push_back(e.name + " (" + e.child->describeExit() + ")");
  }
  return crashed;
}

nlohmann::json SupervisedSet::record() const {
  nlohmann::json per_process = nlohmann::json::object();
  for (const auto& e : entries_)
    if (e.supervised) per_process[e.name] = supervisor_.restarts(e.name);
  const RestartPolicy& p = supervisor_.policy();
  nlohmann::json hangs = nlohmann::json::object();
  for (const auto& e : entries_)
    if (e.supervised) hangs[e.name] = hangs_.count(e.name) ? hangs_.at(e.name) : 0;
  return {{"restarts", per_process},
          {"total", totalRestarts()},
          {"hangs", hangs},
          {"total_hangs", totalHangs()},
          {"hang_timeout_s", hang_timeout_s_},
          {"policy",
           {{"budget", p.budget}, {"backoff_initial_s", p.backoff_initial_s}, {"backoff_factor", p.backoff_factor},
            {"backoff_max_s", p.backoff_max_s}, {"stable_after_s", p.stable_after_s}}},
          {"events", events_},
          {"kills", kills_}};
}

std::vector<std::string> SupervisedSet::names() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.name);
  return out;
}

nlohmann::json SupervisedSet::argvByName() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& e : entries_) out[e.name] = e.argv;
  return out;
}

int SupervisedSet::totalHangs() const {
  int n = 0;
  for (const auto& [name, count] : hangs_) n += count;
  return n;
}

int SupervisedSet::totalRestarts() const {
  int n = 0;
  for (const auto& [name, k] : supervisor_.restartCounts()) n += k;
  return n;
}

}  // namespace glint::swarm
