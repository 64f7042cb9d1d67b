// glint (BSD-3-Clause): range-only trilateration (paper 001, Sec. III-A).
//
// Three methods: the paper's approximate maximum likelihood (AML, Eqs. 1–19, solved exactly), the linear
// difference of squares (DoS) baseline, and exact ML (Levenberg–Marquardt on Eq. 1, started from AML).
// All positions share one frame, the anchors' (m).
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

namespace glint::estimator {

enum class TrilaterationMethod { kAml, kDos, kMl };
enum class TrilaterationStatus {
  kOk,
  kAmbiguous,   // a mirror solution fits (near-)equally well: near-coplanar anchors
  kDegenerate,  // fewer than 3 anchors, or collinear ones: a circle of solutions
  kInvalid,     // NaN / infinite coordinates or ranges, or negative ranges
  kInconsistent,  // the best fit leaves an RMS range residual above consistency_k · σ: the ranges
                  // disagree (an outlier, a wrong anchor); p_m is that fit, not to be trusted
};

const char* toString(TrilaterationStatus status);
const char* toString(TrilaterationMethod method);
std::optional<TrilaterationMethod> parseTrilaterationMethod(const std::string& name);

struct TrilaterationOptions {
  TrilaterationMethod method = TrilaterationMethod::kAml;
  // Range noise the ambiguity test assumes: the mirror is "as good" if its ML cost exceeds the best
  // by less than ambiguity_chi2 · σ², and it is a different point if farther than 2σ.
  double range_sigma_m = 0.10;
  double ambiguity_chi2 = 9.0;
  // glint-trilaterate's residual test: a solution whose largest range residual
  // | |p - a_k| - d_k | exceeds this many range_sigma_m is reported "inconsistent" (ranges that no
  // single point explains: an outlier, a wrong anchor), not ok.
  double residual_gate_sigmas = 5.0;
  // Collinear if the second principal extent of the anchors is below this fraction of the first.
  double collinear_tolerance = 1e-3;
  int ml_max_iterations = 50;
  // With more anchors than unknowns (4+), the fit's RMS residual sqrt(Σ (|p − a_k| − d_k)² / n)
  // above consistency_k · range_sigma_m is kInconsistent. Honest noise leaves it below σ.
  double consistency_k = 5.0;
};

struct TrilaterationResult {
  TrilaterationStatus status = TrilaterationStatus::kInvalid;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();         // valid for kOk and kAmbiguous
  Eigen::Vector3d mirror_p_m = Eigen::Vector3d::Zero();  // the competing solution when kAmbiguous
  double cost_m2 = 0.0;  // Σ (|p − a_k| − d_k)² at p_m
  std::string reason;    // why, when not kOk
};

TrilaterationResult trilaterate(const std::vector<Eigen::Vector3d>& anchors_m,
                                const std::vector<double>& ranges_m,
                                const TrilaterationOptions& options = {});

// Building blocks (no classification, no input checks beyond what they need).
std::optional<Eigen::Vector3d> trilaterateAml(const std::vector<Eigen::Vector3d>& anchors_m,
                                              const std::vector<double>& ranges_m);
std::optional<Eigen::Vector3d> trilaterateDos(const std::vector<Eigen::Vector3d>& anchors_m,
                                              const std::vector<double>& ranges_m);
// Levenberg–Marquardt on Eq. 1 from p0_m; returns the refined point.
Eigen::Vector3d refineMl(const std::vector<Eigen::Vector3d>& anchors_m,
                         const std::vector<double>& ranges_m, const Eigen::Vector3d& p0_m,
                         int max_iterations = 50);
double mlCost(const std::vector<Eigen::Vector3d>& anchors_m, const std::vector<double>& ranges_m,
              const Eigen::Vector3d& p_m);
// √tr of the Cramér–Rao bound for range noise σ at p (Fisher information UᵀU/σ²).
double crbTraceSqrt(const std::vector<Eigen::Vector3d>& anchors_m, const Eigen::Vector3d& p_m,
                    double sigma_m);

}  // namespace glint::estimator
