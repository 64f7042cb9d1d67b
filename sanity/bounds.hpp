// The physical bounds of every field glint receives: one table, used by every process on receipt
// (sanity/message_checks.hpp) and by the estimator for what it publishes. They are what a small
// multirotor swarm can physically do, with a wide margin, so that no honest message comes near
// them and no absurd one (1e20 m/s, 1.7e308) gets past. The .lcm files repeat them per field.
#pragma once

#include <cmath>
#include <cstdint>

namespace glint::sanity {

struct Bound {
  double lo, hi;
  // Finite and within [lo, hi].
  bool holds(double v) const { return std::isfinite(v) && v >= lo && v <= hi; }
};

namespace bounds {
// Message time, µs: not before the epoch of its clock, not after 2100-01-01 (wall time), which
// also keeps every sum of a time and a period far from int64 overflow.
inline constexpr int64_t kUtimeMinUs = 0;
inline constexpr int64_t kUtimeMaxUs = 4'102'444'800'000'000;
inline constexpr Bound kSpeedMps{-50.0, 50.0};        // per velocity component, m/s
inline constexpr Bound kCommandSpeedMps{-50.0, 50.0}; // per commanded component (the aircraft clamps further)
inline constexpr Bound kYawRateRadps{-20.0, 20.0};    // rad/s
inline constexpr Bound kHeightM{-10.0, 1000.0};       // above ground (a range finder), m
inline constexpr Bound kTiltRad{-3.2, 3.2};           // roll, pitch, rad (|x| <= pi, rounding margin)
inline constexpr Bound kYawRad{-1000.0, 1000.0};      // heading, rad (wrapped or a few turns unwrapped)
inline constexpr Bound kRangeM{0.0, 1000.0};          // a UWB range, m (> 0 as well)
inline constexpr Bound kOffsetM{-1000.0, 1000.0};     // formation offsets and world positions, m
inline constexpr Bound kPositionM{-10000.0, 10000.0}; // simulator truth, world frame, m
inline constexpr double kEstimateMaxM = 1000.0;       // |p| of a relative pose worth publishing valid
inline constexpr int kAgentIdMax = 1023;              // aircraft ids 0..kAgentIdMax (-1: swarm-wide)
inline constexpr int kMaxRangesPerState = 4096;       // ranges in one agent-state broadcast
inline constexpr int kMaxTagsPerAgent = 16;           // UWB antennas on one aircraft
inline constexpr int kTagIdMax = 1023;                // tag ids 0..kTagIdMax (-1 in a range: no tag table)
inline constexpr Bound kTagOffsetM{-5.0, 5.0};        // an antenna's lever arm on the body, m
inline constexpr int kMaxAgents = 1024;               // aircraft in a formation or truth message
inline constexpr int kMaxPoses = 4096;                // poses in one relative_poses_t
inline constexpr int kMaxBlobs = 4096;                // blobs in one camera frame
inline constexpr int kMaxImageSidePx = 10000;         // image width/height, pixels
inline constexpr Bound kPixel{-1e5, 1e5};            // a blob's centroid or extent, pixels: it may lie
                                                      // off the image (a projection), never 10^5 away
// A range inside an agent state: measured at most this long before or after the state's time
// (a broadcast carries the ranges of its last period).
inline constexpr int64_t kRangeInStateSkewUs = 10'000'000;
// Its distance in whole mm (carried_range_t): one that rounds below 1 mm is carried as 1 mm.
inline constexpr int32_t kCarriedRangeMinMm = 1;
inline constexpr int32_t kCarriedRangeMaxMm = 1'000'000;
}  // namespace bounds

inline bool utimeHolds(int64_t t) { return t >= bounds::kUtimeMinUs && t <= bounds::kUtimeMaxUs; }
inline bool agentIdHolds(int id) { return id >= 0 && id <= bounds::kAgentIdMax; }
inline bool senderIdHolds(int id) { return id >= -1 && id <= bounds::kAgentIdMax; }

}  // namespace glint::sanity
