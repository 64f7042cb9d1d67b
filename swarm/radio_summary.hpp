// What the UWB radios said over a run behind emulated LinkTrack modules (or real ones): per
// aircraft, the frames the simulator's module wrote (STATUS_SIM_ALL: uwb<i>=frames:F,written:W,
// dropped:D), what its glint-uwb driver parsed (STATUS_UWB_<i>: frames, checksum failures, ...) and
// the UWB_RANGE messages the log holds from that aircraft's driver (sender_id = i), for
// summary.json's "uwb_radios". Every exchange is two frames, one to each end's radio, and each
// end's driver reports it: no range is lost when every driver published as many UWB_RANGE as its
// module wrote frames. What the log holds is counted apart: a recorder that drops (lcm-logger's
// subscription queue) is not a driver that lost ranges.
#pragma once

#include <glint/status_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace glint::swarm {

class RadioSummary {
 public:
  // STATUS_UWB_<i> and STATUS_SIM_ALL; other channels are ignored.
  void addStatus(const std::string& channel, const glint::status_t& status);
  // A range on UWB_RANGE: counted for its sender (a driver's aircraft; < 0: the simulator's own).
  void addRange(const glint::uwb_range_t& range);
  bool empty() const { return drivers_.empty(); }
  // {"radios": {"<i>": {...}}, "count", "checksum_failures", "module_frames", "exchanges",
  //  "ranges_published" (the drivers' own counts), "lost": module frames no driver published,
  //  "every_range_reached", "ranges_in_log", "not_recorded": published but not in the log}
  nlohmann::json json() const;

 private:
  struct Module {
    int64_t frames = 0, written = 0, dropped = 0;
    bool heard = false;
  };
  std::map<int, std::map<std::string, std::string>> drivers_;  // last STATUS_UWB_<i> pairs
  std::map<int, Module> modules_;
  std::map<int, int64_t> ranges_;  // UWB_RANGE per sender_id
};

}  // namespace glint::swarm
