// A recorded MAVLink telemetry stream as a glint log: the ODOM_<i> messages the live bridge
// (glint-mavlink) would have published from it, made by the bridge's own code (one
// AutopilotBridge per autopilot heard), so an imported flight equals a live one. Input: a
// telemetry log (.tlog: each packet after a big-endian 64-bit µs Unix timestamp of its receipt;
// mapped onto that clock as the bridge maps onto its host's) or a raw byte capture (the
// autopilot's own clock is the log's). Plain C++ around the codec and the log writer.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "autopilot/mavlink_codec.hpp"
#include "autopilot/telemetry.hpp"

namespace glint::importers {

enum class MavlinkCapture { kTlog, kRaw };

struct MavlinkImportOptions {
  MavlinkCapture format = MavlinkCapture::kTlog;
  std::map<int, int> aircraft;  // system id -> glint aircraft id (absent: system id - 1)
};

struct MavlinkImportReport {
  std::map<std::string, int64_t> messages;   // per message name, good frames
  mavlink::ParserCounts parser;
  int64_t records = 0;                        // tlog records read
  int64_t records_corrupt = 0;                // tlog bytes that were no record (skipped, resynchronised)
  std::map<int, int64_t> odometry;            // per aircraft id, ODOM messages written
  std::map<int, autopilot::TelemetryCounts> telemetry;  // per aircraft id: what the bridge refused
  std::map<int, int64_t> autopilot_lost;      // per aircraft id: HEARTBEAT silences
  std::vector<std::string> notes;             // systems without an autopilot, id clashes
};

// Reads `path` and writes `out_log` (overwritten). Throws std::runtime_error when the input
// cannot be read or the output written; bad bytes inside are counted, never fatal.
MavlinkImportReport importMavlinkLog(const std::string& path, const MavlinkImportOptions& options,
                                     const std::string& out_log);

// "1:0,2:5" -> {1: 0, 2: 5}; throws std::invalid_argument naming the bad entry.
std::map<int, int> parseAircraftMap(const std::string& text);

}  // namespace glint::importers
