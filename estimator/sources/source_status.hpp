// What every measurement source of the localizer reports about one neighbour, in one shape: is
// its estimate usable now, how old is it, did its gate (or the fusion's) refuse it, and why.
// The bits name the sources in a fused pose (relative_pose_t::sources carries the same values).
#pragma once

#include <cstdint>

namespace glint::estimator {

// Bit per source; the fusion's FusionSources use the same values for UWB, reflection and range.
inline constexpr unsigned kSourceBitUwb = 1u;
inline constexpr unsigned kSourceBitReflection = 2u;
inline constexpr unsigned kSourceBitRange = 4u;
inline constexpr unsigned kSourceBitMarkerBaseline = 8u;

enum class SourceReason {
  kOk,             // valid and fresh
  kNoData,         // nothing from this neighbour yet
  kNoEstimate,     // data, but no estimate (yet): filter not initialised, pairwise not converged
  kStale,          // older than the source's max age (timeout)
  kRejected,       // the source's own gate refused the latest measurement
  kBearingOnly,    // marker baseline: the markers give a bearing, no distance
  kFusionGated,    // valid, but the fusion dropped it: it disagreed with the other source
};

// "ok", "no-data", "no-estimate", "stale", "rejected", "bearing-only", "fusion-gated".
const char* sourceReasonName(SourceReason reason);

struct SourceStatus {
  bool valid = false;    // an estimate the fusion (or the message) may use now
  double age_s = 0.0;    // message time since the measurement the estimate rests on
  bool gated = false;    // a gate (the source's own or the fusion's) refused it
  SourceReason reason = SourceReason::kNoData;
};

}  // namespace glint::estimator
