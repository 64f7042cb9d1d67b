// Per-host launch: what glint-launch needs to run only part of a swarm on this host, so that a
// swarm spans several hosts on one LAN (README, "A swarm across hosts"):
//  - which aircraft this host runs (--aircraft 0,1), checked like any hostile input;
//  - the udpm URL with the multicast TTL this host sends with (--ttl: 0 stays on the host, 1
//    crosses the LAN, never routed beyond it), and where multicast is routed;
//  - on a host without the simulator (--no-sim), when the run starts and ends: it waits for the
//    simulator's TRUTH (or its own aircraft's ODOM) and stops at the scenario's end, on message
//    time, or when the simulator falls silent.
// No LCM here: the launcher feeds the watch with the message times it receives.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sanity/time_gate.hpp"
#include "runtime/lcm_url.hpp"
#include "runtime/multicast_route.hpp"

namespace glint::swarm {

// "0,1,3" -> {0, 1, 3}: decimal ids of this scenario (0 .. num_agents-1), comma-separated, no
// blanks or empty items, no repeats. Throws std::invalid_argument naming the bad item.
std::set<int> parseAircraftList(const std::string& text, int num_agents);

// The URL's multicast TTL, and the URL with another: the runtime's (runtime/lcm_url.hpp).
using runtime::udpmTtl;
using runtime::withTtl;

// The interface the route covering LCM's group goes out of: runtime::multicastRouteInterface.
using runtime::multicastRouteInterface;

// A host without the simulator: waits for the simulator's time (TRUTH, or its own aircraft's
// ODOM_<i>, both on the simulator's message time) and follows it to the scenario's end. Message
// times go through a per-source time gate (a single far-off message can neither start the run at
// an absurd time nor end it early); wall-clock timeouts only for a simulator never heard or gone
// silent.
class SimulatorWatch {
 public:
  using Clock = std::chrono::steady_clock;
  enum class State { kWaiting, kRunning, kFinished, kNeverHeard, kSilent };

  // duration_s: the scenario's; wait_s: how long to wait for the first message; silence_s: how
  // long the simulator may be silent once heard before the run is given up.
  SimulatorWatch(double duration_s, double wait_s, double silence_s, Clock::time_point start);

  // A message time from `source` (a channel name), received at wall time `now`.
  void onTime(const std::string& source, int64_t utime_us, Clock::time_point now);
  State poll(Clock::time_point now);
  int64_t utime() const { return utime_us_; }  // the latest accepted message time
  int64_t refused() const { return refused_; }   // message times the gate refused
  std::string describe() const;                // why it stopped (kNeverHeard, kSilent)

 private:
  int64_t end_us_, utime_us_ = 0;
  Clock::duration wait_, silence_;
  Clock::time_point start_, last_heard_;
  State state_ = State::kWaiting;
  sanity::TimeGateParams gate_;
  std::map<std::string, sanity::SourceClock> clocks_;
  std::map<std::string, int> accepted_;
  static constexpr int kEndAfterMessages = 25;
  int64_t refused_ = 0;
};

}  // namespace glint::swarm
