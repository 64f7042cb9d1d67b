#include "swarm/supervised_set.hpp"

#include <chrono>
#include <filesystem>

namespace glint::swarm {

namespace fs = std::filesystem;

SupervisedSet::SupervisedSet(RestartPolicy policy, std::string log_dir)
    : supervisor_(policy), log_dir_(std::move(log_dir)) {}

void SupervisedSet::launch(Entry& e, const std::string& log_name, double now_s) {
  e.child = std::make_unique<runtime::ChildProcess>(e.argv, (fs::path(log_dir_) / log_name).string());
  e.waiting = false;
  e.handled = false;
  supervisor_.onStarted(e.name, now_s);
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
    if (e.handled || e.child->alive()) continue;
    e.handled = true;
    const std::string why = e.child->describeExit();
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
  return {{"restarts", per_process},
          {"total", totalRestarts()},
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

int SupervisedSet::totalRestarts() const {
  int n = 0;
  for (const auto& [name, k] : supervisor_.restartCounts()) n += k;
  return n;
}

}  // namespace glint::swarm
