// glint-eval's reading of a log (swarm/eval_main.cpp): every message through the bus's log
// backend, as every process's input takes it, into LogContents (the estimates checked and
// counted, the truth, the shapes, the heartbeats, the devices' summaries).
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glint/dataset_info_t.hpp>
#include <glint/status_t.hpp>

#include "swarm/bridge_summary.hpp"
#include "swarm/eval.hpp"
#include "swarm/phase_eval.hpp"
#include "swarm/radio_summary.hpp"

namespace glint::eval {


// Everything read from the log.
struct LogContents {
  std::vector<TruthSample> truth;
  std::vector<Estimate> estimates;  // valid, not stale, finite
  std::vector<FormationShape> shapes;
  std::map<std::string, glint::status_t> last_status;  // per STATUS_* channel
  glint::swarm::BridgeSummary bridges;                  // STATUS_MAVLINK_*: the autopilot bridges
  glint::swarm::RadioSummary radios;                    // STATUS_UWB_*, the simulator's modules, UWB_RANGE
  std::map<std::string, int64_t> messages;             // per channel
  std::map<std::string, int64_t> bytes;                // per channel: the messages' bytes as recorded
  int64_t first_record_us = -1, last_record_us = -1;   // the recorder's clock (the wire's time)
  std::map<std::string, int64_t> decode_errors;        // per channel
  int64_t events = 0, corrupt_records = 0;
  int64_t truncated_tail_bytes = 0;  // a last record cut off (not corruption)
  std::map<std::string, int64_t> fused_sources;  // valid fused poses per set of sources used
  int64_t poses_total = 0, poses_invalid = 0, poses_stale = 0, poses_non_finite = 0, poses_self = 0;
  std::set<int> observers;
  std::optional<glint::dataset_info_t> dataset;  // an imported log (glint-import): what from
  std::vector<CommandSample> commands;  // CMD_VEL_*, t_s = utime / 1e6 (not yet from t0)
  std::map<std::string, std::vector<int64_t>> output_utimes;  // REL_POSE_i, AGENT_STATE_i, CMD_VEL_i
};

// "REL_POSE_3" -> 3; nullopt for anything else.
std::optional<int> relPoseObserver(const std::string& channel);
// Reads the log into log (false with error set when it cannot be read). With a swarm key or a
// permissions file only what verifies counts; output_times: keep when each process's outputs
// were on the bus (a supervised run's recovery figures).
bool readLog(const std::string& path, LogContents& log, std::string& error, const std::string& swarm_key_path,
             const std::string& permissions_path, bool output_times);

}  // namespace glint::eval
