#include "estimator/sources/source_status.hpp"

namespace glint::estimator {

const char* sourceReasonName(SourceReason reason) {
  switch (reason) {
    case SourceReason::kOk: return "ok";
    case SourceReason::kNoData: return "no-data";
    case SourceReason::kNoEstimate: return "no-estimate";
    case SourceReason::kStale: return "stale";
    case SourceReason::kRejected: return "rejected";
    case SourceReason::kBearingOnly: return "bearing-only";
    case SourceReason::kFusionGated: return "fusion-gated";
  }
  return "?";
}

}  // namespace glint::estimator
