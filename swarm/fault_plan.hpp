// A scenario's faults and phases (the `faults:` and `phases:` sections, testing only): which of
// the swarm's processes get which injected faults (runtime/fault_spec.hpp), and the named time
// spans glint-eval reports figures for. Read from the scenario file with yaml-cpp, beside the
// scenario itself (sim/scenario.hpp ignores both sections). docs/faults.md has the format:
//
//   faults:
//     seed: 7                          # optional; every process draws from its own stream
//     rules:                           # applied in order; a later rule's values win, windows add up
//       - processes: all               # all, or a list of sim, agent, estimator, controller, mavlink
//         aircraft: all                # all, or a list of ids (the simulator has none: `all` only)
//         loss: 0.05                   # and any of: burst_loss, burst_length, delay_ms, jitter_ms,
//                                      # duplicate, reorder, partition_s, mute_s ([[from, to], ...],
//                                      # s of message time), clock_offset_ms, clock_drift_ppm
//   phases:
//     - {name: converge, from_s: 0, to_s: 30}
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "runtime/fault_spec.hpp"

namespace glint::swarm {

struct FaultRule {
  std::set<std::string> processes;     // empty: every kind
  std::optional<std::set<int>> aircraft;  // unset: every aircraft (and the simulator)
  // Each field the rule sets; unset ones leave the value from earlier rules.
  std::optional<double> loss, burst_loss, burst_length, delay_ms, jitter_ms, duplicate, reorder, clock_offset_ms,
      clock_drift_ppm;
  std::vector<runtime::TimeWindow> partition, mute;
};

struct Phase {
  std::string name;
  double from_s = 0.0, to_s = 0.0;  // s of message time
};

struct FaultPlan {
  uint64_t seed = 1;
  std::vector<FaultRule> rules;
  std::vector<Phase> phases;
  bool empty() const { return rules.empty() && phases.empty(); }
};

// The process kinds a rule may name (mavlink: the bridges of a scenario with an autopilot; uwb:
// the radio drivers of a scenario with a uwb device).
inline const std::set<std::string>& processKinds() {
  static const std::set<std::string> kinds{"sim", "agent", "estimator", "controller", "mavlink", "uwb"};
  return kinds;
}

// Throws sim::ScenarioError("<source>:<line>: faults.rules[2].loss: ...") on anything malformed or
// out of range. A file without the sections gives an empty plan.
FaultPlan parseFaultPlan(const std::string& yaml_text, const std::string& source_name = "<string>");
FaultPlan loadFaultPlan(const std::string& scenario_path);

// The faults of one process: kind (sim, agent, estimator, controller) of aircraft id (-1: the
// simulator), every rule that matches applied over base (e.g. the launcher's own --fault-*
// options); its seed is drawn from the plan's (or base's) seed and the process, so processes do
// not share their draws. Checked with checkFaultSpec (throws sim::ScenarioError).
runtime::FaultSpec faultsFor(const FaultPlan& plan, const std::string& kind, int id,
                             const runtime::FaultSpec& base = runtime::FaultSpec{});

// The same for a process named as glint-launch names them: "glint-sim", "glint-agent-3",
// "glint-estimator-3", "glint-controller-3", "glint-mavlink-3". Throws sim::ScenarioError for any
// other name.
runtime::FaultSpec faultsForProcess(const FaultPlan& plan, const std::string& label,
                                    const runtime::FaultSpec& base = runtime::FaultSpec{});

}  // namespace glint::swarm
