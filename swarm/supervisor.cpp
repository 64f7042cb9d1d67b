#include "swarm/supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace glint::swarm {

std::string checkPolicy(const RestartPolicy& p) {
  if (p.budget < 0 || p.budget > 1000) return "the restart budget must be in [0, 1000]";
  for (const double v : {p.backoff_initial_s, p.backoff_factor, p.backoff_max_s, p.stable_after_s})
    if (!std::isfinite(v) || v < 0) return "the back-off times and factor must be finite and >= 0";
  if (p.backoff_factor < 1.0) return "the back-off factor must be >= 1";
  if (p.backoff_max_s < p.backoff_initial_s) return "the longest back-off must be >= the first";
  if (p.backoff_max_s > 600.0) return "the longest back-off must be <= 600 s";
  return {};
}

void Supervisor::onStarted(const std::string& name, double now_s) { states_[name].started_s = now_s; }

RestartDecision Supervisor::onDeath(const std::string& name, double now_s) {
  State& s = states_[name];
  RestartDecision d;
  if (s.restarts >= policy_.budget) return d;
  if (now_s - s.started_s >= policy_.stable_after_s) s.consecutive = 0;
  // initial·factor^consecutive, capped; computed by steps so a long series cannot overflow.
  double backoff_s = policy_.backoff_initial_s;
  for (int k = 0; k < s.consecutive && backoff_s < policy_.backoff_max_s; ++k) backoff_s *= policy_.backoff_factor;
  backoff_s = std::min(backoff_s, policy_.backoff_max_s);
  ++s.consecutive;
  ++s.restarts;
  d.restart = true;
  d.backoff_s = backoff_s;
  d.at_s = now_s + backoff_s;
  d.restart_number = s.restarts;
  return d;
}

int Supervisor::restarts(const std::string& name) const {
  const auto it = states_.find(name);
  return it == states_.end() ? 0 : it->second.restarts;
}

std::map<std::string, int> Supervisor::restartCounts() const {
  std::map<std::string, int> out;
  for (const auto& [name, s] : states_) out[name] = s.restarts;
  return out;
}

}  // namespace glint::swarm
