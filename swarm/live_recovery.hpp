// glint-launch's view of its scheduled kills, on what it hears: a line when each killed
// process's output (REL_POSE_i, AGENT_STATE_i, CMD_VEL_i) is back on the bus, and at the end of
// the run the recovery figures of every kill, computed as glint-eval computes summary.json's
// `restarts.recovery` (swarm/recovery.hpp, restarts_summary.hpp) from the TRUTH, FORMATION and
// REL_POSE the launcher heard. Heard live over UDP on a loaded machine a message may be missing
// that the log has, so the figures may differ from glint-eval's by a sample; summary.json is the
// reference. Message time throughout (seconds after the first TRUTH).
#pragma once

#include <glint/formation_t.hpp>
#include <glint/relative_poses_t.hpp>
#include <glint/truth_t.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "swarm/eval.hpp"

namespace glint::swarm {

class LiveRecovery {
 public:
  void onTruth(const glint::truth_t& msg);
  void onFormation(const glint::formation_t& msg);
  void onRelPoses(int observer, const glint::relative_poses_t& msg, const std::string& channel);
  // AGENT_STATE_i and CMD_VEL_i (only their times are kept).
  void onOutput(const std::string& channel, int64_t utime);
  // The launcher sent a scheduled kill at at_s (s after the first TRUTH) to process.
  void noteKill(const std::string& process, double at_s);

  // Per kill, one line of figures; restarts_json: the run's restarts.json (written before).
  std::vector<std::string> summaryLines(const std::string& restarts_json) const;

 private:
  void outputSeen(const std::string& channel, int64_t utime);

  std::vector<eval::TruthSample> truth_;
  std::vector<eval::FormationShape> shapes_;
  std::vector<eval::Estimate> estimates_;
  std::map<std::string, std::vector<int64_t>> output_utimes_;
  std::map<std::string, double> waiting_;  // channel -> kill time (s) whose output is not back yet
  int64_t t0_utime_ = -1;
};

}  // namespace glint::swarm
