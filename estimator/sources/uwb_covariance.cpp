#include "estimator/sources/uwb_covariance.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

Eigen::Matrix4d consistentUwbCovariance(const Eigen::Matrix4d& solver_cov, double range_rate_hz,
                                        const UwbCovarianceParams& params) {
  const double rate = std::isfinite(range_rate_hz) ? std::max(range_rate_hz, 0.0) : 0.0;
  const double k = std::max(1.0, rate * params.correlation_time_s);
  const double k_z = std::max(1.0, params.height_rate_hz * params.height_correlation_time_s);
  const Eigen::Vector4d s(std::sqrt(k), std::sqrt(k), std::sqrt(k_z), std::sqrt(k));
  Eigen::Matrix4d c = 0.5 * (solver_cov + solver_cov.transpose());
  c = s.asDiagonal() * c * s.asDiagonal();
  for (int a = 0; a < 3; ++a) c(a, a) = std::max(c(a, a), params.min_position_var_m2);
  c(3, 3) = std::max(c(3, 3), params.min_yaw_var_rad2);
  return c;
}

void RangeRateCounter::add(int neighbour, int64_t utime) {
  auto& q = utimes_[neighbour];
  if (!q.empty() && utime < q.back()) return;  // out of order: the window is by message time
  q.push_back(utime);
  while (!q.empty() && utime - q.front() > window_us_) q.pop_front();
}

double RangeRateCounter::rateHz(int neighbour, int64_t now_utime) const {
  const auto it = utimes_.find(neighbour);
  if (it == utimes_.end() || it->second.empty() || window_us_ <= 0) return 0.0;
  const auto& q = it->second;
  const auto n = std::count_if(q.begin(), q.end(), [&](int64_t u) { return now_utime - u <= window_us_; });
  return static_cast<double>(n) / (static_cast<double>(window_us_) * 1e-6);
}

}  // namespace glint::estimator
