#include "estimator/sources/uwb_height.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

void UwbHeightCheck::addHeight(int id, int64_t utime, double height_m, double vz_mps) {
  if (!std::isfinite(height_m) || !std::isfinite(vz_mps)) return;
  auto& q = heights_[id];
  if (!q.empty() && utime <= q.back().utime) return;  // by message time: out of order is skipped
  if (!q.empty() && utime - q.back().utime <= static_cast<int64_t>(params_.max_height_age_s * 1e6)) {
    // The range finder's own noise: consecutive heights less the motion between them (vz is the
    // mean vertical velocity over the period since the last broadcast), 2 sigma_h^2 in mean square.
    const double step_m = height_m - q.back().h_m - vz_mps * (utime - q.back().utime) * 1e-6;
    if (std::abs(step_m) <= params_.max_residual_m) {
      Noise& n = noise_[id];
      const double w = n.n < params_.min_samples ? 1.0 / (n.n + 1) : 1.0 / std::min(n.n + 1, params_.noise_window);
      n.mean_step2_m2 += w * (step_m * step_m - n.mean_step2_m2);
      ++n.n;
    }
  }
  q.push_back(Height{utime, height_m, vz_mps});
  const int64_t keep_us = static_cast<int64_t>(std::max(2.0, 4.0 * params_.max_height_age_s) * 1e6);
  while (q.size() > 1 && utime - q.front().utime > keep_us) q.pop_front();
}

bool UwbHeightCheck::heightAt(int id, int64_t utime, double* h_m) const {
  const auto it = heights_.find(id);
  if (it == heights_.end() || it->second.empty()) return false;
  const auto& q = it->second;
  // The latest broadcast at or before utime.
  auto s = std::upper_bound(q.begin(), q.end(), utime, [](int64_t u, const Height& h) { return u < h.utime; });
  if (s == q.begin()) return false;
  --s;
  const double dt_s = (utime - s->utime) * 1e-6;
  if (dt_s > params_.max_height_age_s) return false;
  const double vz = std::abs(s->vz_mps) <= params_.max_extrapolation_mps ? s->vz_mps : 0.0;
  *h_m = s->h_m + vz * dt_s;
  return true;
}

Eigen::Matrix4d UwbHeightCheck::check(int self, int id, int64_t utime, double z_m, const Eigen::Matrix4d& cov_in) {
  Eigen::Matrix4d cov = 0.5 * (cov_in + cov_in.transpose());
  if (!params_.enabled || !cov.allFinite() || !std::isfinite(z_m)) return cov;
  double h_i = 0, h_j = 0;
  Residuals& r = residuals_[id];
  if (utime > r.utime && heightAt(self, utime, &h_i) && heightAt(id, utime, &h_j)) {
    const double res_m = z_m - (h_j - h_i);
    if (std::abs(res_m) <= params_.max_residual_m) {
      const double dt_s = r.n > 0 ? (utime - r.utime) * 1e-6 : 0.0;
      // A plain mean over the first samples, then an exponential window in message time.
      const double w = r.n < params_.min_samples ? 1.0 / (r.n + 1)
                                                 : 1.0 - std::exp(-dt_s / std::max(params_.window_s, 1e-3));
      r.mean_r2_m2 += w * (res_m * res_m - r.mean_r2_m2);
      ++r.n;
      r.utime = utime;
    }
  }
  // The solver's own z variance stays when it is the larger (before convergence).
  const double var_m2 = std::max(zVariance(self, id), cov(2, 2));
  if (cov(2, 2) > 0.0) {
    // Scale the z row and column: the correlations kept, positive semi-definite kept.
    const double s = std::sqrt(var_m2 / cov(2, 2));
    cov.row(2) *= s;
    cov.col(2) *= s;
  } else {
    cov(2, 2) = var_m2;
  }
  return cov;
}

double UwbHeightCheck::noiseVariance(int id) const {
  const auto it = noise_.find(id);
  if (it == noise_.end() || it->second.n < params_.min_samples) return 0.0;
  return 0.5 * it->second.mean_step2_m2;
}

double UwbHeightCheck::zVariance(int self, int id) const {
  const auto it = residuals_.find(id);
  if (it == residuals_.end() || it->second.n < params_.min_samples) return params_.fallback_var_m2;
  // E[r^2] less the direct difference's own noise (both range finders'): the pose's z error.
  const double noise_m2 = params_.subtract_height_noise ? noiseVariance(self) + noiseVariance(id) : 0.0;
  return std::max(it->second.mean_r2_m2 - noise_m2, params_.min_var_m2);
}

void UwbHeightCheck::forget(int id) {
  heights_.erase(id);
  residuals_.erase(id);
  noise_.erase(id);
}

}  // namespace glint::estimator
