// glint (BSD-3-Clause): range-only trilateration, written from paper 001 Sec. III-A.
#include "estimator/trilateration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "estimator/range_qcqp.hpp"

namespace glint::estimator {

const char* toString(TrilaterationStatus status) {
  switch (status) {
    case TrilaterationStatus::kOk: return "ok";
    case TrilaterationStatus::kAmbiguous: return "ambiguous";
    case TrilaterationStatus::kDegenerate: return "degenerate";
    case TrilaterationStatus::kInvalid: return "invalid";
    case TrilaterationStatus::kInconsistent: return "inconsistent";
  }
  return "invalid";
}

const char* toString(TrilaterationMethod method) {
  switch (method) {
    case TrilaterationMethod::kAml: return "aml";
    case TrilaterationMethod::kDos: return "dos";
    case TrilaterationMethod::kMl: return "ml";
  }
  return "aml";
}

std::optional<TrilaterationMethod> parseTrilaterationMethod(const std::string& name) {
  if (name == "aml") return TrilaterationMethod::kAml;
  if (name == "dos") return TrilaterationMethod::kDos;
  if (name == "ml") return TrilaterationMethod::kMl;
  return std::nullopt;
}

double mlCost(const std::vector<Eigen::Vector3d>& anchors_m, const std::vector<double>& ranges_m,
              const Eigen::Vector3d& p_m) {
  double f = 0.0;
  for (size_t k = 0; k < anchors_m.size(); ++k) {
    const double w = (p_m - anchors_m[k]).norm() - ranges_m[k];
    f += w * w;
  }
  return f;
}

std::optional<Eigen::Vector3d> trilaterateAml(const std::vector<Eigen::Vector3d>& anchors_m,
                                              const std::vector<double>& ranges_m) {
  const size_t n = anchors_m.size();
  if (n < 3 || ranges_m.size() != n) return std::nullopt;
  // Reference anchor i: the paper allows any; the nearest keeps |w| ≪ d best for the others.
  const size_t i = static_cast<size_t>(std::min_element(ranges_m.begin(), ranges_m.end()) - ranges_m.begin());
  const double di = ranges_m[i];
  double dmax = 0.0;
  for (double d : ranges_m) dmax = std::max(dmax, d);
  const double dfloor = std::max(1e-9 * dmax, 1e-12);  // a zero range would divide by zero in Eq. 7
  // Eqs. 11–14: f(s) = Σ_j (a_jᵀs − β_j)², a_j = (Δp_j, d_i)/d_j, β_j = (|Δp_j|² + d_i² − d_j²)/(2d_j).
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Eigen::Vector4d c = Eigen::Vector4d::Zero();
  double e = 0.0;
  for (size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d dp = anchors_m[j] - anchors_m[i];
    const double dj = std::max(ranges_m[j], dfloor);
    Eigen::Vector4d a;
    a << dp / dj, di / dj;
    const double beta = (dp.squaredNorm() + di * di - ranges_m[j] * ranges_m[j]) / (2.0 * dj);
    Q.noalias() += a * a.transpose();
    c += beta * a;
    e += beta * beta;
  }
  const RangeQcqpSolution sol = solveRangeQcqp(Q, c, e, di);
  if (!sol.ok) return std::nullopt;
  return Eigen::Vector3d(anchors_m[i] + sol.p_m);
}

std::optional<Eigen::Vector3d> trilaterateDos(const std::vector<Eigen::Vector3d>& anchors_m,
                                              const std::vector<double>& ranges_m) {
  const size_t n = anchors_m.size();
  if (n < 3 || ranges_m.size() != n) return std::nullopt;
  // |p − a_k|² = d_k², minus its mean over k: 2(a_k − ā)ᵀp = |a_k|² − mean|a|² − d_k² + mean d².
  Eigen::Vector3d abar = Eigen::Vector3d::Zero();
  double mean_a2 = 0.0, mean_d2 = 0.0;
  for (size_t k = 0; k < n; ++k) {
    abar += anchors_m[k];
    mean_a2 += anchors_m[k].squaredNorm();
    mean_d2 += ranges_m[k] * ranges_m[k];
  }
  abar /= double(n);
  mean_a2 /= double(n);
  mean_d2 /= double(n);
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d row = 2.0 * (anchors_m[k] - abar);
    const double b = anchors_m[k].squaredNorm() - mean_a2 - ranges_m[k] * ranges_m[k] + mean_d2;
    AtA.noalias() += row * row.transpose();
    Atb += b * row;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(AtA);
  const Eigen::Vector3d ev = es.eigenvalues();
  const Eigen::Matrix3d V = es.eigenvectors();
  if (!(ev(2) > 0.0)) return std::nullopt;
  const double tol = 1e-10 * ev(2);
  if (ev(1) <= tol) return std::nullopt;  // collinear
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int k = (ev(0) > tol ? 0 : 1); k < 3; ++k) p += (V.col(k).dot(Atb) / ev(k)) * V.col(k);
  if (ev(0) <= tol) {
    // Coplanar anchors leave the normal component to the ranges: mean of d² − |p_plane − a|².
    const Eigen::Vector3d nrm = V.col(0);
    p += (abar - p).dot(nrm) * nrm;  // in-plane solution passes through the anchors' plane
    double h2 = 0.0;
    for (size_t k = 0; k < n; ++k) h2 += ranges_m[k] * ranges_m[k] - (p - anchors_m[k]).squaredNorm();
    h2 /= double(n);
    p += std::sqrt(std::max(h2, 0.0)) * nrm;
  }
  if (!p.allFinite()) return std::nullopt;
  return p;
}

Eigen::Vector3d refineMl(const std::vector<Eigen::Vector3d>& anchors_m,
                         const std::vector<double>& ranges_m, const Eigen::Vector3d& p0_m,
                         int max_iterations) {
  Eigen::Vector3d p = p0_m;
  double f = mlCost(anchors_m, ranges_m, p);
  double mu = 1e-6;  // LM damping, relative to the diagonal of JᵀJ
  double scale = 0.0;
  for (double d : ranges_m) scale = std::max(scale, d);
  scale = std::max(scale, 1.0);
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < anchors_m.size(); ++k) {
      const Eigen::Vector3d diff = p - anchors_m[k];
      const double rng = diff.norm();
      if (rng < 1e-12 * scale) continue;  // gradient undefined at an anchor
      const Eigen::Vector3d u = diff / rng;
      JtJ.noalias() += u * u.transpose();
      Jtr += (rng - ranges_m[k]) * u;
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix3d A = JtJ;
      A.diagonal() += mu * (JtJ.diagonal().array() + 1e-12).matrix();
      const Eigen::Vector3d step = -A.ldlt().solve(Jtr);
      if (!step.allFinite()) { mu *= 10.0; continue; }
      const Eigen::Vector3d pn = p + step;
      const double fn = mlCost(anchors_m, ranges_m, pn);
      if (fn <= f) {
        const bool tiny = step.norm() < 1e-13 * scale;
        p = pn;
        f = fn;
        mu = std::max(mu * 0.1, 1e-12);
        improved = true;
        if (tiny) return p;
      } else {
        mu *= 10.0;
      }
    }
    if (!improved) break;
  }
  return p;
}

double crbTraceSqrt(const std::vector<Eigen::Vector3d>& anchors_m, const Eigen::Vector3d& p_m,
                    double sigma_m) {
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  for (const auto& a : anchors_m) {
    const Eigen::Vector3d u = (p_m - a).normalized();
    F.noalias() += u * u.transpose();
  }
  return sigma_m * std::sqrt(F.inverse().trace());
}

TrilaterationResult trilaterate(const std::vector<Eigen::Vector3d>& anchors_m,
                                const std::vector<double>& ranges_m,
                                const TrilaterationOptions& options) {
  TrilaterationResult res;
  const size_t n = anchors_m.size();
  if (ranges_m.size() != n) {
    res.reason = "anchor and range counts differ";
    return res;
  }
  for (size_t k = 0; k < n; ++k) {
    if (!anchors_m[k].allFinite() || !std::isfinite(ranges_m[k])) {
      res.reason = "non-finite anchor or range at row " + std::to_string(k);
      return res;
    }
    if (ranges_m[k] < 0.0) {
      res.reason = "negative range at row " + std::to_string(k);
      return res;
    }
  }
  res.status = TrilaterationStatus::kDegenerate;
  if (n < 3) {
    res.reason = "fewer than 3 anchors";
    return res;
  }
  // Anchor geometry: principal extents of the anchor cloud.
  Eigen::Vector3d abar = Eigen::Vector3d::Zero();
  for (const auto& a : anchors_m) abar += a;
  abar /= double(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& a : anchors_m) scatter.noalias() += (a - abar) * (a - abar).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  const Eigen::Vector3d ext = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();  // ascending
  if (!(ext(2) > 0.0) || ext(1) < options.collinear_tolerance * ext(2)) {
    res.reason = "collinear (or coincident) anchors: a circle of solutions";
    return res;
  }
  const Eigen::Vector3d normal = es.eigenvectors().col(0);

  std::optional<Eigen::Vector3d> p;
  std::optional<Eigen::Vector3d> aml = trilaterateAml(anchors_m, ranges_m);
  if (options.method == TrilaterationMethod::kDos) p = trilaterateDos(anchors_m, ranges_m);
  else p = aml;
  if (!aml) aml = trilaterateDos(anchors_m, ranges_m);
  if (!p && aml) p = aml;
  if (!p) {
    res.reason = "no solution (indefinite problem)";
    return res;
  }
  // Exact ML from the AML start, and from its mirror through the anchors' best-fit plane: the
  // second one finds the competing minimum when the anchors are (near-)coplanar.
  const Eigen::Vector3d ml = refineMl(anchors_m, ranges_m, *aml, options.ml_max_iterations);
  const Eigen::Vector3d mirror0 = ml - 2.0 * (ml - abar).dot(normal) * normal;
  const Eigen::Vector3d ml_mirror = refineMl(anchors_m, ranges_m, mirror0, options.ml_max_iterations);
  const double f_ml = mlCost(anchors_m, ranges_m, ml);
  const double f_mirror = mlCost(anchors_m, ranges_m, ml_mirror);
  const double sigma2 = options.range_sigma_m * options.range_sigma_m;
  const bool distinct = (ml_mirror - ml).norm() > 2.0 * options.range_sigma_m;
  Eigen::Vector3d best_ml = ml, other = ml_mirror;
  if (f_mirror < f_ml && distinct) std::swap(best_ml, other);
  if (options.method == TrilaterationMethod::kMl) p = best_ml;
  res.p_m = *p;
  res.cost_m2 = mlCost(anchors_m, ranges_m, res.p_m);
  res.status = TrilaterationStatus::kOk;
  if (distinct && std::abs(f_mirror - f_ml) < options.ambiguity_chi2 * sigma2) {
    res.status = TrilaterationStatus::kAmbiguous;
    res.mirror_p_m = ((res.p_m - ml).norm() < (res.p_m - ml_mirror).norm()) ? ml_mirror : ml;
    res.reason = "mirror solution through the anchors' plane fits as well";
  }
  if (!res.p_m.allFinite()) {
    res.status = TrilaterationStatus::kDegenerate;
    res.p_m.setZero();
    res.reason = "no finite solution";
    return res;
  }
  if (n >= 4) {
    const double rms_m = std::sqrt(std::max(0.0, mlCost(anchors_m, ranges_m, best_ml)) / double(n));
    if (!(rms_m <= options.consistency_k * options.range_sigma_m)) {
      res.status = TrilaterationStatus::kInconsistent;
      res.reason = "ranges inconsistent: RMS residual " + std::to_string(rms_m) + " m of the best fit exceeds " +
                   std::to_string(options.consistency_k) + " sigma (" + std::to_string(options.range_sigma_m) + " m)";
    }
  }
  return res;
}

}  // namespace glint::estimator
