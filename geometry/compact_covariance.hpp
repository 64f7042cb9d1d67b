// A standard deviation and a correlation in one byte each: how the swarm bus's pose summaries
// (lcmtypes/pose_summary_t.lcm) carry a covariance. sigma = 1e-3 * 2^(code / 16): steps of 4.4 %
// from 1 mm (code 0, also "less") to 65 m (code 255, also "more"); enough to draw an ellipse,
// not to fuse.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace glint::geometry {

inline constexpr double kSigmaCodeFloor = 1e-3;
inline constexpr double kSigmaCodeSteps = 16.0;  // codes per doubling

inline uint8_t sigmaCode(double sigma) {
  if (!(sigma > kSigmaCodeFloor)) return 0;  // NaN and tiny alike
  const double code = std::round(kSigmaCodeSteps * std::log2(sigma / kSigmaCodeFloor));
  return static_cast<uint8_t>(std::clamp(code, 0.0, 255.0));
}

inline double sigmaFromCode(uint8_t code) { return kSigmaCodeFloor * std::exp2(code / kSigmaCodeSteps); }

// cov_xy / (sigma_x sigma_y) in percent, -100..100; 0 when either sigma is not positive.
inline int8_t correlationPercent(double cov_xy, double sigma_x, double sigma_y) {
  if (!(sigma_x > 0 && sigma_y > 0) || !std::isfinite(cov_xy)) return 0;
  return static_cast<int8_t>(std::clamp(std::round(100.0 * cov_xy / (sigma_x * sigma_y)), -100.0, 100.0));
}

}  // namespace glint::geometry
