// A first pass over a recorded log: which aircraft it holds and what it says about the run.
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>

namespace glint::swarm {

struct LogScan {
  std::set<int> agent_ids;                 // every AGENT_STATE_<i> channel
  std::optional<int> formation_leader_id;  // the first FORMATION that decodes
  int64_t events = 0, blob_events = 0;
};

// "AGENT_STATE_12" with prefix "AGENT_STATE_" -> 12; nullopt unless prefix + at most 6 digits.
std::optional<int> channelId(const std::string& channel, const std::string& prefix);

// False when the log cannot be opened.
bool scanLog(const std::string& path, LogScan* scan);

}  // namespace glint::swarm
