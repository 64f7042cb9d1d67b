#include "swarm/consistency.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace glint::eval {

std::optional<double> positionNees(const Eigen::Vector3d& err_local_m, const Eigen::Matrix3d& cov_m2) {
  if (!err_local_m.allFinite() || !cov_m2.allFinite()) return std::nullopt;
  const Eigen::Matrix3d P = 0.5 * (cov_m2 + cov_m2.transpose());
  // A covariance that is not a covariance (asymmetric beyond rounding, not positive definite) has no NEES.
  if ((cov_m2 - cov_m2.transpose()).cwiseAbs().maxCoeff() > 1e-6 * (1.0 + P.cwiseAbs().maxCoeff()))
    return std::nullopt;
  const Eigen::LLT<Eigen::Matrix3d> llt(P);
  if (llt.info() != Eigen::Success || !(llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0.0))
    return std::nullopt;
  const double eps = err_local_m.dot(llt.solve(err_local_m));
  if (!std::isfinite(eps)) return std::nullopt;
  return eps;
}

void NeesAccumulator::add(const Eigen::Vector3d& err_local_m, const Eigen::Matrix3d& cov_m2) {
  if (const auto eps = positionNees(err_local_m, cov_m2)) {
    eps_.push_back(*eps);
  } else {
    ++skipped_;
  }
}

NeesStats NeesAccumulator::stats() const {
  NeesStats s;
  s.n = static_cast<int>(eps_.size());
  s.skipped = skipped_;
  if (eps_.empty()) return s;
  double sum = 0.0;
  int inside = 0, above = 0;
  for (const double e : eps_) {
    sum += e;
    if (e >= kChi2Dof3Lo95 && e <= kChi2Dof3Hi95) ++inside;
    if (e > kChi2Dof3Hi95) ++above;
  }
  s.mean = sum / s.n;
  s.inside_95 = static_cast<double>(inside) / s.n;
  s.above_95 = static_cast<double>(above) / s.n;
  std::vector<double> sorted = eps_;
  std::nth_element(sorted.begin(), sorted.begin() + s.n / 2, sorted.end());
  s.median = sorted[static_cast<std::size_t>(s.n / 2)];
  return s;
}

}  // namespace glint::eval
