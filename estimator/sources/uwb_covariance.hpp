// A UWB pose covariance consistent with the pose's actual error. The solvers' covariances (the
// joint refinement's (J^T W J)^-1, the pairwise AML's Hessian) count every range as an independent
// measurement with the ranging noise; at 40-250 ranges per second per pair that is hundreds of
// times too confident, because the errors that matter are not white at the range rate: the
// per-pair range bias, multipath that lasts as long as the geometry does, and the odometry's
// velocity bias over the window all stay correlated over about a second or more. Measured in the
// scenario runs (glint-eval's NEES) the solver covariance of the horizontal position and heading
// was 100-300 times too small, about the number of ranges per correlation time.
//
// The model: the ranges of one correlation time carry the information of one, so the horizontal
// and heading block (x, y, yaw, with its couplings) is scaled by kappa = max(1, rate * tau_c),
// rate the observer's ranges per second with that neighbour; the vertical one rests on the
// heights (range finder, 10 Hz, white) and is scaled by kappa_z = max(1, height_rate * tau_z).
// S = diag(sqrt k, sqrt k, sqrt k_z, sqrt k); cov' = S cov S keeps it positive semi-definite and
// every correlation as the solver had it. Floors under the variances (the ranging's own bias on
// the position, the smallest heading variance the odometry allows) close it.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <map>

namespace glint::estimator {

struct UwbCovarianceParams {
  double correlation_time_s = 2.0;         // tau_c: ranges of one pair within it count as one
  double height_rate_hz = 10.0;            // heights per second (the broadcast rate)
  double height_correlation_time_s = 0.1;  // tau_z: heights are white at the broadcast rate
  double min_position_var_m2 = 0.05 * 0.05;  // the ranging bias (0.03 m) and the pair bias
  double min_yaw_var_rad2 = 0.02 * 0.02;
  double rate_window_s = 5.0;              // the range rate is counted over this window
};

// The consistent covariance from the solver's (x, y, z, yaw), given the pair's range rate.
Eigen::Matrix4d consistentUwbCovariance(const Eigen::Matrix4d& solver_cov, double range_rate_hz,
                                        const UwbCovarianceParams& params = {});

// Counts the observer's own ranges per neighbour over a sliding window of message time.
class RangeRateCounter {
 public:
  explicit RangeRateCounter(double window_s = 5.0) : window_us_(static_cast<int64_t>(window_s * 1e6)) {}
  void add(int neighbour, int64_t utime);
  // Ranges per second with the neighbour over the window ending at now (0 if none).
  double rateHz(int neighbour, int64_t now_utime) const;

 private:
  int64_t window_us_;
  std::map<int, std::deque<int64_t>> utimes_;
};

}  // namespace glint::estimator
