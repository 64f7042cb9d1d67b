// Covariance consistency of the published estimates against truth: the normalized estimation
// error squared (NEES) of the position, eps = e^T P^-1 e, with e the error in the observer's
// frame L_i (EstimateError::err_local_m) and P the published 3x3 position covariance (frame L_i).
// For a consistent source eps is chi-square with 3 degrees of freedom: mean 3, and 95 % of the
// samples inside the two-sided band [chi2_3(0.025), chi2_3(0.975)] = [0.216, 9.348].
// An over-confident source shows a mean far above 3 (and few samples inside the band from the
// top); an over-cautious one a mean far below 3.
// Plain C++ over Eigen; no LCM.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace glint::eval {

inline constexpr double kNeesDof = 3.0;
inline constexpr double kChi2Dof3Lo95 = 0.2158;  // chi2_3 quantile 0.025
inline constexpr double kChi2Dof3Hi95 = 9.3484;  // chi2_3 quantile 0.975

// eps of one estimate; nullopt when P is not finite, not symmetric positive definite, or e is not finite.
std::optional<double> positionNees(const Eigen::Vector3d& err_local_m, const Eigen::Matrix3d& cov_m2);

// The run's figures of one source.
struct NeesStats {
  int n = 0;                  // estimates with a usable covariance
  int skipped = 0;            // estimates whose covariance was not usable
  double mean = 0.0;          // mean eps (3 if consistent)
  double median = 0.0;        // median eps (2.37 if consistent)
  double inside_95 = 0.0;     // fraction inside [kChi2Dof3Lo95, kChi2Dof3Hi95] (0.95 if consistent)
  double above_95 = 0.0;      // fraction above kChi2Dof3Hi95 (0.025 if consistent): over-confidence
  // The mean inside the single-sample 95 % band: the criterion the scenario runs report.
  bool mean_inside_95() const { return n > 0 && mean >= kChi2Dof3Lo95 && mean <= kChi2Dof3Hi95; }
};

// Accumulates eps one estimate at a time.
class NeesAccumulator {
 public:
  void add(const Eigen::Vector3d& err_local_m, const Eigen::Matrix3d& cov_m2);
  NeesStats stats() const;

 private:
  std::vector<double> eps_;
  int skipped_ = 0;
};

}  // namespace glint::eval
