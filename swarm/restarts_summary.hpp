// glint-eval's "restarts" section of summary.json: glint-launch's restarts.json (restarts per
// process, every death, restart and scheduled kill), checked like any input, with the recovery
// figures of each kill (swarm/recovery.hpp) computed from the log.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "swarm/eval.hpp"

namespace glint::eval {

// path: restarts.json ("" or missing: {"total": 0}); output_utimes: per channel (REL_POSE_i,
// AGENT_STATE_i, CMD_VEL_i) every message's utime; t0_utime: the first TRUTH's.
nlohmann::json restartsSummary(const std::string& path, const std::map<std::string, std::vector<int64_t>>& output_utimes,
                               int64_t t0_utime, const RunReport& report);

}  // namespace glint::eval
