// The estimator's checkpoint: the state a restarted glint-estimator resumes from (WarmState,
// swarm_estimator.hpp, which says what is kept and why), as one file per aircraft,
// <dir>/estimator-<id>.ckpt. No LCM.
//
// Format: a header line "GLINTCKPT <version> <payload bytes> <FNV-1a 64 of the payload, hex>"
// then the payload, JSON (doubles round-trip exactly). Written atomically: a temporary file in
// the same folder, flushed and fsync'ed, then renamed over the old one, so a reader (or a process
// killed mid-write) sees the old checkpoint or the new one, never a mix.
//
// Read like any hostile input: size capped before reading, header, version, length and checksum,
// then every field — types, counts (the kMaxCheckpoint* below), ids, finite numbers within
// physical bounds (|p| ≤ 1 km, ranges in (0, 1000] m, |bias| ≤ 1 m/s, speeds ≤ 50 m/s, |height|
// ≤ 1 km, times in [0, 2100-01-01]), the aircraft id, segments in time order, and times no later
// than the checkpoint's own. Age is judged against the message
// time the restarted estimator first hears (checkAge): older than max_age_s, or from the future
// (another run, a clock that went back), it is refused and the estimator bootstraps cold. Every
// refusal says why.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "estimator/swarm_estimator.hpp"

namespace glint::estimator {

inline constexpr int kCheckpointVersion = 2;  // 2: each range names its two antennas
inline constexpr int kMaxCheckpointEntries = 1024;       // neighbours, tracks
inline constexpr std::size_t kMaxCheckpointSegments = 20000;  // per track
inline constexpr std::size_t kMaxCheckpointRanges = 500000;
inline constexpr std::size_t kMaxCheckpointBytes = 32u << 20;

std::string checkpointPath(const std::string& dir, int self_id);

std::string encodeCheckpoint(const WarmState& state);
// nullopt and *why when refused.
std::optional<WarmState> decodeCheckpoint(const std::string& bytes, int expected_self_id, std::string* why);

// Temporary file + rename: a process killed at any moment leaves the old checkpoint or the new
// one. Not fsync'ed: it serves a restarted process (the page cache survives it), and after a
// machine's crash any checkpoint is older than the few seconds a resume accepts. false and *why
// on failure (the old checkpoint stays); *bytes_written: its size.
bool writeCheckpoint(const std::string& path, const WarmState& state, std::string* why,
                     std::size_t* bytes_written = nullptr);
std::optional<WarmState> readCheckpoint(const std::string& path, int expected_self_id, std::string* why);

// "" when a checkpoint of time state.utime may be resumed by an estimator whose first message
// time is first_utime: not after it (beyond a 0.5 s tolerance for reordering) and at most
// max_age_s before it.
std::string checkAge(const WarmState& state, int64_t first_utime, double max_age_s);

}  // namespace glint::estimator
