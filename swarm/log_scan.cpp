#include "swarm/log_scan.hpp"

#include <glint/formation_t.hpp>

#include "lcmtypes/check.hpp"

#include "runtime/log_file.hpp"

namespace glint::swarm {

std::optional<int> channelId(const std::string& channel, const std::string& prefix) {
  if (channel.size() <= prefix.size() || channel.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  if (channel.size() - prefix.size() > 6) return std::nullopt;
  int id = 0;
  for (size_t k = prefix.size(); k < channel.size(); ++k) {
    if (channel[k] < '0' || channel[k] > '9') return std::nullopt;
    id = 10 * id + (channel[k] - '0');
  }
  return id;
}

bool scanLog(const std::string& path, LogScan* scan) {
  runtime::LogReader reader(path);
  if (!reader.good()) return false;
  runtime::LogRecord r;
  while (reader.next(&r)) {
    ++scan->events;
    if (const auto id = channelId(r.channel, "AGENT_STATE_")) scan->agent_ids.insert(*id);
    if (channelId(r.channel, "BLOBS_")) ++scan->blob_events;
    if (!scan->formation_leader_id && r.channel == "FORMATION") {
      glint::formation_t f;
      if (lcmtypes::decodeChecked(r.data.data(), r.data.size(), &f)) scan->formation_leader_id = f.leader_id;
    }
  }
  return true;
}

}  // namespace glint::swarm
