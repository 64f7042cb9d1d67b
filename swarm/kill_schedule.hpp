// Scheduled kills: a scenario's `kills:` list, which glint-launch executes on simulated time (the
// TRUTH utime it hears, from the first TRUTH on) to test supervision and warm restart:
//
//   kills:
//     - {at_s: 20, process: glint-estimator-2, signal: KILL}
//     - {at_s: 35, process: glint-agent-1}          # signal: KILL by default
//
// process: one of the aircraft's processes (glint-agent-N, glint-estimator-N, glint-controller-N,
// glint-mavlink-N in a scenario with an autopilot, glint-uwb-N with emulated radios; N one of the
// scenario's aircraft); the simulator is the swarm's clock and is not killed.
// signal: KILL, TERM, INT, SEGV, ABRT or STOP (a hang: the process stays, its loop stops; the
// launcher's watchdog finds it, swarm/supervised_set.hpp). at_s: seconds after the first TRUTH, in (0, duration_s].
// The file is hostile input like any other: unknown keys, wrong types, non-finite times, names
// of processes that do not exist and lists longer than kMaxKills are refused with file:line.
#pragma once

#include <string>
#include <vector>

namespace glint::swarm {

struct ScheduledKill {
  double at_s = 0.0;    // simulated seconds after the first TRUTH
  std::string process;  // "glint-estimator-2"
  int signal = 9;       // SIGKILL
  std::string signal_name = "KILL";
};

inline constexpr int kMaxKills = 256;

// The kills of a scenario (empty without a `kills:` key), sorted by time; aircraft_ids are the
// scenario's aircraft (for the names), duration_s its length, with_bridges whether each aircraft
// has a glint-mavlink, with_uwb a glint-uwb. Throws std::runtime_error naming the file, line and field.
std::vector<ScheduledKill> parseKills(const std::string& yaml_text, const std::string& source_name,
                                      const std::vector<int>& aircraft_ids, double duration_s,
                                      bool with_bridges = false, bool with_uwb = false);
std::vector<ScheduledKill> loadKills(const std::string& path, const std::vector<int>& aircraft_ids, double duration_s,
                                     bool with_bridges = false, bool with_uwb = false);

}  // namespace glint::swarm
