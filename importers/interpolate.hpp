// Time-series helpers of the importers: linear interpolation with a gap limit, angles the short way.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace glint::importers {

// A scalar or vector series sampled at ascending utimes.
template <typename T>
struct Series {
  std::vector<int64_t> utime;
  std::vector<T> value;

  // Linear interpolation at t between the bracketing samples, nullopt outside the series or when
  // they are more than max_gap_us apart.
  std::optional<T> at(int64_t t, int64_t max_gap_us) const {
    if (utime.empty() || t < utime.front() || t > utime.back()) return std::nullopt;
    const auto it = std::lower_bound(utime.begin(), utime.end(), t);
    const size_t k = static_cast<size_t>(it - utime.begin());
    if (utime[k] == t) return value[k];
    const int64_t t0 = utime[k - 1], t1 = utime[k];
    if (t1 - t0 > max_gap_us) return std::nullopt;
    const double u = static_cast<double>(t - t0) / static_cast<double>(t1 - t0);
    return T(value[k - 1] + u * (value[k] - value[k - 1]));
  }
};

inline double wrapPi(double a_rad) { return std::remainder(a_rad, 2.0 * M_PI); }

// Angles made continuous along the series (no ±π jumps), so that they interpolate the short way.
inline void unwrapInPlace(std::vector<double>* angles_rad) {
  for (size_t k = 1; k < angles_rad->size(); ++k)
    (*angles_rad)[k] = (*angles_rad)[k - 1] + wrapPi((*angles_rad)[k] - (*angles_rad)[k - 1]);
}

inline int64_t secondsToUtime(double t_s) { return static_cast<int64_t>(std::llround(t_s * 1e6)); }

}  // namespace glint::importers
