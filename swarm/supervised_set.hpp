// The processes glint-launch runs, with supervision (swarm/supervisor.hpp): a supervised process
// that dies is started again with the same arguments after the policy's back-off, its output in
// logs/<name>.restart<N>.log; one whose budget is spent, or an unsupervised one that dies (the
// simulator), is the run's fatal death. Nothing here blocks: poll() reaps, decides and restarts
// what is due, so a process that dies at once on every start only spends its budget — the
// launcher's loop, Ctrl-C and the end of the scenario are never held up.
//
// The record of what happened (restarts.json in the run folder, merged into summary.json by
// glint-eval): restarts per process, every death and restart with the simulated time it was seen
// at (seconds after the first TRUTH), and every scheduled kill sent.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/child_process.hpp"
#include "runtime/service_notify.hpp"
#include "swarm/supervisor.hpp"

namespace glint::swarm {

class SupervisedSet {
 public:
  SupervisedSet(RestartPolicy policy, std::string log_dir);
  // Hang detection (0: off): every supervised process gets its own notify socket
  // (runtime/service_notify.hpp) and a watchdog of this period; one silent longer (a loop that
  // hangs, SIGSTOP) is killed with SIGKILL and restarted like a death, counted as a hang. Before its
  // READY=1 a process has max(start_grace_s, hang_timeout_s) to start.
  void setHangTimeout(double hang_timeout_s, double start_grace_s = 10.0);

  // Starts a process now. supervised: restarted when it dies; ends_run: its exit with code 0 ends
  // the run normally (the simulator at the end of the scenario).
  void start(const std::string& name, std::vector<std::string> argv, bool supervised, bool ends_run = false);

  // Reaps deaths and starts what is due. now_s: the launcher's steady clock; sim_s: simulated
  // seconds after the first TRUTH (negative before it). Returns the fatal death, naming the process
  // and why ("" if none); *finished when an ends_run process exited with 0.
  std::string poll(double now_s, double sim_s, bool* finished);

  // Sends sig to the running instance of name; false (and nothing sent) if it is not running.
  bool signal(const std::string& name, int sig);
  void noteKill(const std::string& name, const std::string& signal_name, double at_s, double sim_s, bool sent);

  // Stops every running process (a restart still waiting is cancelled); the ones that did not
  // stop cleanly, named with why.
  std::vector<std::string> stopAll();

  nlohmann::json record() const;  // restarts.json (with "hangs" per process and "total_hangs")
  int totalHangs() const;
  std::vector<std::string> names() const;
  nlohmann::json argvByName() const;  // every process's command line as started (processes.json)
  size_t size() const { return entries_.size(); }
  int totalRestarts() const;

 private:
  struct Entry {
    std::string name;
    std::vector<std::string> argv;
    bool supervised = false, ends_run = false;
    std::unique_ptr<runtime::ChildProcess> child;
    bool waiting = false;      // died, restart scheduled
    double restart_at_s = 0.0;
    bool handled = false;      // its death was seen (and restarted, or reported)
    bool fatal = false;        // its death ended the run
    std::unique_ptr<runtime::NotifyListener> notify;  // with hang detection
    double alive_at_s = 0.0;   // its last READY or WATCHDOG ping (or its start)
    bool ready = false;
    bool hung = false;         // killed for silence: its death is a hang
    double silent_s = 0.0;
  };
  void watch(Entry& e, double now_s, double sim_s);
  void launch(Entry& e, const std::string& log_name, double now_s);

  Supervisor supervisor_;
  std::string log_dir_;
  std::vector<Entry> entries_;
  double hang_timeout_s_ = 0.0, start_grace_s_ = 10.0;
  std::map<std::string, int> hangs_;
  nlohmann::json events_ = nlohmann::json::array();
  nlohmann::json kills_ = nlohmann::json::array();
};

}  // namespace glint::swarm
