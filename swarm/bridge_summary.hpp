// What the autopilot bridges said over a run (STATUS_MAVLINK_<i>: key=value pairs in `detail`,
// autopilot/bridge_process.hpp): per bridge the lowest and median setpoint rate once streaming,
// its last counters and states, for summary.json's "mavlink_bridges".
#pragma once

#include <glint/status_t.hpp>

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace glint::swarm {

// "a=1 b=x | note" -> {a: "1", b: "x"} (the text after " | " is the bridge's notice).
std::map<std::string, std::string> detailPairs(const std::string& detail);

class BridgeSummary {
 public:
  void add(const std::string& channel, const glint::status_t& status);
  // {"bridges": {channel: {...}}, "crc_errors": total, "setpoint_hz_min": lowest of any bridge, ...}
  nlohmann::json json() const;
  bool empty() const { return bridges_.empty(); }

 private:
  struct Bridge {
    std::vector<double> setpoint_hz;  // heartbeats while streaming (the first 2 s left out)
    std::map<std::string, std::string> last;
    std::string last_notice;
    std::map<std::string, int> states;  // heartbeats per state
    int heartbeats = 0;
  };
  std::map<std::string, Bridge> bridges_;
};

}  // namespace glint::swarm
