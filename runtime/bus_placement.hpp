// Which bus a channel lives on (docs/buses.md). An aircraft's processes talk on up to three LCM
// buses:
//  - swarm: what crosses between aircraft and to the ground (agent states, the formation,
//    heartbeats, the compact pose summaries); the only one on a LAN's radio;
//  - onboard: one per aircraft, never leaves it (ttl=0): odometry, commands, blobs, images, the
//    full relative poses, the radio's ranges;
//  - sim: the simulator's world (truth; the ranges when the simulator is the radios);
//  - link: one per aircraft, the simulator standing in for that aircraft's autopilot and radio
//    (its odometry and commands when it drives the aircraft directly instead of through an
//    emulated autopilot, its ranges when it is the radios): each aircraft's processes hear only
//    their own aircraft's;
//  - telemetry: what the aircraft tell the ground (heartbeats, pose summaries), which no
//    aircraft's process listens to;
//  - command: what the ground tells the aircraft (the formation), apart from the agent states so
//    that a controller wakes for its 1 Hz formation only.
// Telemetry and command cross hosts like the swarm bus (they are the same radio) but are groups
// of their own, so that each process is woken only by the datagrams it wants.
// One table (the swarm configuration's, `--bus-placement`) says which base name lives where; a
// channel whose place a process has no bus for goes on the swarm bus, so a process given one URL
// runs on one bus as before.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace glint::runtime {

enum class BusPlace { kSwarm, kOnboard, kSim, kLink, kTelemetry, kCommand };

const char* toString(BusPlace place);
// "swarm" | "onboard" | "sim" | "link" | "telemetry" | "command"; throws std::invalid_argument otherwise.
BusPlace parseBusPlace(const std::string& text);

class BusPlacement {
 public:
  // A real aircraft's: odometry, commands, blobs, images, relative poses and ranges onboard (its
  // drivers publish them there), truth on the simulator's bus, heartbeats (every STATUS_*) and
  // pose summaries on telemetry, the formation on command, everything else on the swarm bus.
  BusPlacement();

  // The base's place: "ODOM" -> kOnboard; a base not in the table takes the place of the longest
  // entry it extends by "_..." ("STATUS_ESTIMATOR" -> STATUS's), else kSwarm.
  BusPlace placeOfBase(const std::string& base) const;
  // A concrete channel's: "ODOM_3" -> placeOfBase("ODOM").
  BusPlace placeOf(const std::string& channel) const;
  // The places a subscription's (anchored) regex can hear: its literal head names the base
  // ("CMD_VEL_[0-9]+" -> CMD_VEL's place); a head that could start several bases (".*", "") ->
  // every place.
  std::vector<BusPlace> placesFor(const std::string& channel_regex) const;

  void set(const std::string& base, BusPlace place) { table_[base] = place; }
  const std::map<std::string, BusPlace>& table() const { return table_; }

  // "ODOM=sim,CMD_VEL=sim": entries over the default table. Base names are upper-case letters,
  // digits and '_'; throws std::invalid_argument naming the bad item.
  static BusPlacement parse(const std::string& overrides);
  // The entries that differ from the default table, as parse() reads them ("" for none).
  std::string overrides() const;

  bool operator==(const BusPlacement& other) const { return table_ == other.table_; }

 private:
  // The table's entry a base falls under (itself, or the longest entry it extends); nullptr: none.
  const std::string* entryFor(const std::string& base) const;
  std::map<std::string, BusPlace> table_;
};

// "ODOM_3" -> "ODOM", "STATUS_ESTIMATOR_3" -> "STATUS_ESTIMATOR", "TRUTH" -> "TRUTH": the name
// without a trailing _<digits> (an aircraft or process id).
std::string channelBase(const std::string& channel);
// "ODOM_3" -> 3; -1 without a trailing _<digits>.
int channelId(const std::string& channel);
// The literal head of a channel regex: up to its first character with a meaning in a regex
// ("CMD_VEL_[0-9]+" -> "CMD_VEL_"; a plain channel name -> itself).
std::string literalHead(const std::string& channel_regex);

}  // namespace glint::runtime
