// The LinkTrack UWB driver's logic (glint-uwb), plain C++, no LCM: bytes from the module (with the
// bus clock at their receipt) in, ranges between aircraft out. Frames are read by LinkTrackParser
// (uwb/linktrack.hpp); each frame's module system time (u32 ms: wrapping, drifting) is unwrapped
// and mapped onto the bus clock (sanity/clock_mapper.hpp); each node block becomes a range to the
// aircraft the node map names. Refused (and counted): distances outside (0, 1000] m, unmapped
// nodes, frames whose time does not advance. Per node: ranges, refused, rate, mean levels and the
// share of ranges whose rx - fp gap exceeds 6 dB (a common NLOS indicator). uwb_range_t carries
// no signal levels, so they live in the driver's status.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sanity/clock_mapper.hpp"
#include "uwb/linktrack.hpp"

namespace glint::uwb {

// One node of the module's network as an aircraft (and the antenna on it, -1: none).
struct NodeTarget {
  int aircraft_id = 0;
  int tag = -1;
  bool operator==(const NodeTarget& o) const { return aircraft_id == o.aircraft_id && tag == o.tag; }
};
using NodeMap = std::map<int, NodeTarget>;  // node id (0..255) -> aircraft

// "NODE:AIRCRAFT[/TAG],..." (e.g. "1:3,2:4/0"); throws std::invalid_argument naming what is wrong
// (ids out of range: node 0..255, aircraft 0..1023, tag 0..1023; a node given twice).
NodeMap parseNodeMap(const std::string& text);

struct UwbDriverConfig {
  NodeMap node_map;                 // empty: node id = aircraft id, no tags
  int own_aircraft_id = -1;         // >= 0: a range to this aircraft (itself) is refused as unmapped
  sanity::ClockMapperParams clock;  // kHost (default) or kDevice (+ device_offset_us)
  double silent_after_s = 1.0;      // no good frame for this long: the radio is lost
  double nlos_gap_db = 6.0;         // rx - fp above this: the range counts as likely NLOS
};

// A range ready to publish.
struct UwbRange {
  int64_t utime = 0;         // bus clock, µs
  int responder_id = 0;      // aircraft
  int responder_tag = -1;
  double range_m = 0.0;
  double fp_rssi_dbm = 0.0;
  double rx_rssi_dbm = 0.0;
  int node_id = 0;           // the module's node id it came from
};

// Per node (all cumulative, but ranges_per_s: over the last report's interval).
struct NodeStats {
  int64_t ranges = 0;        // accepted
  int64_t refused = 0;       // out of bounds, unmapped or stale
  int64_t nlos = 0;          // accepted with rx - fp > nlos_gap_db
  double rx_sum_dbm = 0.0, gap_sum_db = 0.0;
  double ranges_per_s = 0.0;
  bool mapped = false;
  double meanRxDbm() const { return ranges > 0 ? rx_sum_dbm / static_cast<double>(ranges) : 0.0; }
  double meanGapDb() const { return ranges > 0 ? gap_sum_db / static_cast<double>(ranges) : 0.0; }  // rx - fp
  double nlosShare() const { return ranges > 0 ? static_cast<double>(nlos) / static_cast<double>(ranges) : 0.0; }
};

struct DriverCounts {
  int64_t frames = 0;            // good frames handled
  int64_t ranges = 0;            // accepted
  int64_t refused = 0;           // every refused node block (the three below)
  int64_t out_of_bounds = 0;     // distance <= 0, > 1000 m or not finite, or a mapped time out of bounds
  int64_t unmapped = 0;          // node not in the map (or this aircraft itself)
  int64_t stale = 0;             // node blocks of frames whose time did not advance
  int64_t stale_frames = 0;
  int64_t radio_lost = 0;        // times the radio fell silent
};

enum class RadioState { kWaiting, kOk, kLost };
const char* radioStateName(RadioState state);

class UwbDriver {
 public:
  explicit UwbDriver(UwbDriverConfig config);
  UwbDriver(const UwbDriver&) = delete;
  UwbDriver& operator=(const UwbDriver&) = delete;

  // Bytes from the module as they arrived; receive_us: the bus clock at receipt (host mode maps
  // onto it; both modes measure the radio's silence on it).
  void onBytes(const uint8_t* data, std::size_t length, int64_t receive_us);
  void onBytes(const std::vector<uint8_t>& bytes, int64_t receive_us) { onBytes(bytes.data(), bytes.size(), receive_us); }
  // The input has ended (a file's end): a frame still waiting for bytes is given up.
  void endOfInput(int64_t receive_us);
  // One decoded frame (a capture file paced by its frames' times is handed on this way).
  void onFrame(const linktrack::LinkTrackFrame& frame, int64_t receive_us);
  // The radio's state at now_us (same clock as receive_us); counts the fall into silence once.
  RadioState tick(int64_t now_us);

  // The ranges accepted since the last call.
  std::vector<UwbRange> takeRanges();
  // Per node, with ranges_per_s over [previous call, now_us].
  const std::map<int, NodeStats>& report(int64_t now_us);

  const std::map<int, NodeStats>& nodes() const { return nodes_; }
  const DriverCounts& counts() const { return counts_; }
  const linktrack::LinkTrackCounts& parserCounts() const { return parser_.counts(); }
  const sanity::ClockMapper& clock() const { return clock_; }
  RadioState radioState() const { return radio_; }
  const UwbDriverConfig& config() const { return config_; }

 private:
  bool target(int node_id, NodeTarget* out) const;

  UwbDriverConfig config_;
  linktrack::LinkTrackParser parser_;
  sanity::WrapUnwrapper unwrap_;
  sanity::ClockMapper clock_;
  int64_t receive_us_ = 0;  // of the bytes being parsed
  std::vector<UwbRange> ranges_;
  std::map<int, NodeStats> nodes_;
  std::map<int, int64_t> ranges_at_report_;
  DriverCounts counts_;
  RadioState radio_ = RadioState::kWaiting;
  bool heard_ = false, ticked_ = false;
  int64_t last_frame_us_ = 0, first_tick_us_ = 0, last_report_us_ = 0;
  bool reported_ = false;
};

}  // namespace glint::uwb
