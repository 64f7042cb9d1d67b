// How a swarm recovers from a killed process (glint-launch's scheduled kills): per kill, how
// long until the process was restarted, until its output was back on the bus, and until its
// error was back within a tolerance of the rest of the swarm's. Plain C++ over the evaluation's
// structs (eval.hpp); glint-eval fills it from the log and restarts.json.
//
// "Its error" by the kind of process killed (frames and Eq. 33/34 as in eval.hpp):
//  - glint-estimator-i: the relative error of observer i's estimates, against the other observers';
//  - glint-agent-i: the relative error of every estimate involving aircraft i (as observer or
//    target: its broadcasts feed both), against the estimates not involving it;
//  - glint-controller-i: follower i's formation error (Eq. 34), against the other followers'.
// Both sides are trailing moving averages (window_s) of 0.1 s bins; "back" is the first time
// after the kill from which the killed side stays within (1 + tolerance) of the others' for
// hold_s (or to the end of the run). ratio_before is the same ratio over the before_s before the
// kill: what "within 10 %" should be read against, as observers differ by geometry (a corner
// aircraft's estimates are worse than the centre's); error_back_vs_before_after_s is the time
// until the killed side is back within 10 % of where it stood relative to the others.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "swarm/eval.hpp"

namespace glint::eval {

struct KillRecord {
  std::string process;  // "glint-estimator-2"
  double at_s = 0.0;    // simulated s after the first TRUTH, when it was sent
};

struct RecoveryParams {
  double window_s = 1.0;
  double tolerance = 0.10;
  double hold_s = 5.0;
  double before_s = 10.0;
  double max_wait_s = 30.0;
};

struct Recovery {
  std::string process, kind;  // kind: estimator | agent | controller
  int id = -1;
  double killed_at_s = 0.0;
  std::optional<double> restarted_after_s;     // the launcher started it again
  std::optional<double> output_back_after_s;   // its first message after the kill (REL_POSE_i, AGENT_STATE_i, CMD_VEL_i)
  std::optional<double> valid_back_after_s;    // estimator: its first valid estimate after the kill
  std::optional<double> error_back_after_s;    // within (1 + tolerance) of the others' from here on
  std::optional<double> error_back_vs_before_after_s;  // the same, against max(1, ratio_before)·(1 + tolerance)·others
  std::optional<double> ratio_before;          // killed side / others, over before_s before the kill
  std::optional<double> ratio_after;           // the same over hold_s from error_back
  std::optional<double> ratio_first_2s;        // the same over the first 2 s after the kill
};

// restart_times_s: per process, the simulated times it was restarted at; output_times_s: per
// channel, the message times (s after t0) of REL_POSE_i, AGENT_STATE_i and CMD_VEL_i; errors:
// the primary source's (RunReport::errors filtered by the caller).
std::vector<Recovery> recoveries(const std::vector<KillRecord>& kills,
                                 const std::map<std::string, std::vector<double>>& restart_times_s,
                                 const std::map<std::string, std::vector<double>>& output_times_s,
                                 const std::vector<EstimateError>& errors, const FormationSeries& formation,
                                 const RecoveryParams& params = RecoveryParams{});

}  // namespace glint::eval
