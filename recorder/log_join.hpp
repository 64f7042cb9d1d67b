// Joins recordings of one run into one log, in the order their records were received (each
// record's timestamp: the receiving host's clock, so the hosts' clocks must agree, e.g. NTP or
// one machine): what a ground station recorded of the swarm bus with what each aircraft recorded
// of its onboard bus (docs/buses.md). Inputs are read with the checked reader: corrupt records
// are skipped and counted, never copied. A record the same in two inputs (same timestamp,
// channel and bytes, e.g. both recorded the swarm bus) is written once.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace glint::recorder {

struct JoinCounts {
  int64_t written = 0;
  int64_t duplicates = 0;             // left out: already written from another input
  std::vector<int64_t> read;          // per input
  std::vector<int64_t> corrupt;       // per input: skipped regions
  std::vector<int64_t> truncated_tail_bytes;
};

// Throws std::runtime_error when an input cannot be opened or the output cannot be written.
JoinCounts joinLogs(const std::vector<std::string>& inputs, const std::string& output);

}  // namespace glint::recorder
