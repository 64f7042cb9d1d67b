// Supervision of the swarm's processes in glint-launch: when one dies it is restarted after a
// back-off, within a budget per process. Pure logic (no processes, no clock of its own): the
// launcher tells it when a process started and when it died, on the launcher's steady clock in
// seconds, and asks what to do. Supervision is about the life of processes, so its timers run on
// the wall clock (like the heartbeat watchdogs), never on message time.
//
// Back-off: the n-th consecutive restart of a process waits initial·factor^(n−1), at most max.
// A process that stayed up for stable_after_s before it died starts the series again (a kill at
// 20 s and another at 60 s both restart after the initial back-off), but each restart counts
// against the budget for the whole run: a process that keeps dying is given up when it is spent,
// and the run fails naming it.
#pragma once

#include <map>
#include <string>

namespace glint::swarm {

struct RestartPolicy {
  int budget = 3;                 // restarts per process over the run; 0: a death fails the run
  double backoff_initial_s = 0.1;  // as systemd's RestartSec: a killed process is back quickly
  double backoff_factor = 2.0;
  double backoff_max_s = 5.0;
  double stable_after_s = 10.0;   // up this long: the next death starts the back-off series again
};

// Why a policy is unusable ("" when it is fine): non-finite or negative numbers, factor < 1, ...
std::string checkPolicy(const RestartPolicy& policy);

struct RestartDecision {
  bool restart = false;  // false: the budget is spent, the run fails
  double at_s = 0.0;     // when to start it again (steady clock, s)
  double backoff_s = 0.0;
  int restart_number = 0;  // 1 for the first restart of this process
};

class Supervisor {
 public:
  explicit Supervisor(RestartPolicy policy) : policy_(policy) {}

  void onStarted(const std::string& name, double now_s);
  // A supervised process died at now_s: restart it (when) or give up.
  RestartDecision onDeath(const std::string& name, double now_s);

  int restarts(const std::string& name) const;
  std::map<std::string, int> restartCounts() const;
  const RestartPolicy& policy() const { return policy_; }

 private:
  struct State {
    double started_s = 0.0;
    int restarts = 0;     // over the run
    int consecutive = 0;  // of the current back-off series
  };
  RestartPolicy policy_;
  std::map<std::string, State> states_;
};

}  // namespace glint::swarm
