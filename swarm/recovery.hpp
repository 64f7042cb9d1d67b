// How a swarm recovers from a killed process (glint-launch's scheduled kills): per kill, how
// long until the process was restarted, until its output was back on the bus, and until its
// error was back within a tolerance of the rest of the swarm's. Plain C++ over the evaluation's
// structs (eval.hpp); glint-eval fills it from the log and restarts.json.
//
// "Its error" by the kind of process killed (frames and Eq. 33/34 as in eval.hpp), each against
// the same error of the rest of the swarm:
//  - glint-estimator-i: the relative error of observer i's estimates (its REL_POSE), against the
//    other observers';
//  - glint-agent-i, two figures, both must be back: "about it", the errors the other observers
//    make about aircraft i (its broadcasts feed them), and "its observer", observer i's own
//    estimates (its own broadcasts are its estimator's odometry); both against the estimates
//    involving neither i;
//  - glint-controller-i: follower i's formation error (Eq. 34), against the other followers'.
// Both sides are trailing means over window_s (1 s) of 0.1 s bins, their ratio the figure.
// Two readings of "back within 10 %":
//  - literal (error_back_after_s): the ratio ≤ 1 + tolerance, "within 10 % of the others'";
//  - own level (error_back_vs_before_after_s): the ratio ≤ (1 + tolerance) · ratio_before, the
//    mean ratio over the before_s (5 s) before the kill — fair to an aircraft whose error was
//    already above or below the others' (geometry: a corner aircraft's estimates are worse than
//    the centre's) and as strict for one that was better.
// "Back" is the first time after the kill from which the ratio stays within the bound for hold_s
// (1 s: one window) or to the end of the comparison (the next kill or the end of the run).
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
  double hold_s = 1.0;
  double before_s = 5.0;
  double max_wait_s = 30.0;
};

// One error comparison of a kill (see above).
struct ErrorRecovery {
  std::string what;  // "its estimates", "about it", "its observer", "its formation error"
  std::optional<double> back_after_s;             // literal: ratio ≤ 1 + tolerance
  std::optional<double> back_vs_before_after_s;   // own level: ratio ≤ (1 + tolerance) · ratio_before
  std::optional<double> ratio_before;             // over before_s before the kill
  std::optional<double> ratio_first_2s;           // over the first 2 s after the kill
  std::optional<double> ratio_5s_after_back;      // mean ratio over the 5 s from the own-level back
};

struct Recovery {
  std::string process, kind;  // kind: estimator | agent | controller
  int id = -1;
  double killed_at_s = 0.0;
  std::optional<double> restarted_after_s;     // the launcher started it again
  std::optional<double> output_back_after_s;   // its first message after the kill (REL_POSE_i, AGENT_STATE_i, CMD_VEL_i)
  std::optional<double> valid_back_after_s;    // estimator: its first valid estimate after the kill
  // The latest of the comparisons below (nullopt if any is never back); the ratios: the first one's.
  std::optional<double> error_back_after_s;            // literal
  std::optional<double> error_back_vs_before_after_s;  // own level
  std::optional<double> ratio_before, ratio_first_2s;
  std::vector<ErrorRecovery> errors;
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
