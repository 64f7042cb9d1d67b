// A run's buses.json, as glint-launch writes it beside the log: every bus URL of that swarm. A
// process or ground tool started by hand reads it (--buses-file FILE) to join a launched swarm's buses
// without restating each URL (docs/buses.md).
#pragma once

#include <map>
#include <optional>
#include <string>

namespace glint::runtime {

struct BusesFile {
  std::string swarm, sim, telemetry, command;  // empty when the file has none
  std::string placement;                       // --bus-placement overrides ("" none)
  std::map<int, std::string> onboard, link;    // per aircraft id
};

// The largest buses.json read: a 1024-aircraft swarm's file is about 150 kB.
inline constexpr long long kMaxBusesFileBytes = 1 << 20;

// An aircraft id written as text (a buses file's keys, --link-url's ID=): 0..max_id in at most four
// decimal digits, else nullopt.
std::optional<int> parseAircraftId(const std::string& text, int max_id);

// Reads and checks the file: an object whose URLs are udpm:// with a port and ttl LCM accepts,
// aircraft ids 0..max_id. Throws std::runtime_error naming the file and what is wrong in it.
BusesFile readBusesFile(const std::string& path, int max_id);

}  // namespace glint::runtime
