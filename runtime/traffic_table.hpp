// The per-channel traffic a heartbeat carries (status_t.channel*): bytes each channel sent since
// the previous table, on which bus. Every fifth heartbeat carries one, so the table costs the
// swarm bus a fifth of its size per second. More channels than a table holds (the simulator's
// per-aircraft channels at 40 aircraft) are summed by base name ("ODOM_*"), and past that the
// smallest into "*".
#pragma once

#include <glint/status_t.hpp>

#include <cstdint>
#include <map>
#include <string>

#include "runtime/bus.hpp"

namespace glint::runtime {

class TrafficTable {
 public:
  static constexpr int kEveryBeats = 5;

  explicit TrafficTable(int64_t start_wall_us) : last_table_us_(start_wall_us) {}

  // Called at every heartbeat; on every kEveryBeats-th, or when final (the last one a process
  // sends), fills the table of what `sent` gained since the last, else leaves it empty.
  void fill(const std::map<std::string, ChannelTraffic>& sent, int64_t now_us, bool final, status_t* msg);

 private:
  int beats_ = 0;
  int64_t last_table_us_;
  std::map<std::string, int64_t> bytes_at_last_table_;
};

}  // namespace glint::runtime
