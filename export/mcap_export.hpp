// A glint LCM log as an MCAP file (glint-export mcap): every channel a topic of the same name,
// each message as JSON (the generated codecs, export/gen_json.py) with a JSON Schema per message
// type. The type of a record is found from its LCM fingerprint, so a channel's name does not
// matter; a signature trailer is stripped (not verified: the log is trusted, as glint-replay
// does without a key). A record of no known type, or one the checked decoder refuses, is counted
// and skipped; a corrupt log record is skipped by the log reader and counted.
//
// Time: log_time is message time (the message's utime, in ns). A heartbeat (status_t) carries
// the wall clock instead, so it is placed at the newest message time seen before it; publish_time
// is when the recorder received the record. Beside the channels, the 3D scene Foxglove draws
// (export/foxglove_scene.hpp): frame transforms from TRUTH and each observer's estimates.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace glint::exporter {

struct ExportCounts {
  int64_t records = 0;       // log records read
  int64_t messages = 0;      // written to the MCAP file, each on its channel's topic
  int64_t scene_messages = 0;  // besides: Foxglove's 3D scene (/tf, /scene/...; export/foxglove_scene.hpp)
  int64_t unknown_type = 0;  // no message type of glint's has the record's fingerprint
  int64_t decode_errors = 0;
  int64_t corrupt_records = 0, truncated_tail_bytes = 0;  // the log reader's
  std::map<std::string, int64_t> per_channel;             // messages written per channel
  uint64_t lcm_bytes = 0, mcap_bytes = 0;
  uint32_t chunks = 0;
};

// Throws std::runtime_error when the log cannot be read or the file written.
// Chunks zstd-compressed unless compress is false.
ExportCounts exportMcap(const std::string& log_path, const std::string& mcap_path, bool compress = true);

}  // namespace glint::exporter
