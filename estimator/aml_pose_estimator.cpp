// glint (BSD-3-Clause): the recursive relative pose estimator of paper 001 (Sec. III-B/C), written from
// the paper; the heading dependence in closed form (see pose_estimator.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "estimator/ekf_pose_estimator.hpp"
#include "estimator/pose_estimator.hpp"
#include "geometry/rotation.hpp"

namespace glint::estimator {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

// [0, 2pi), also when a tiny negative angle plus 2pi rounds to 2pi.
double wrapTwoPi(double a) {
  a = geometry::wrapTwoPi(a);
  if (a >= kTwoPi) a = 0.0;
  return a;
}

double sampleYaw(int m) { return kTwoPi * m / AmlPoseEstimator::kSamples; }

}  // namespace

std::string checkRangeStep(const RangeStep& s, std::optional<double> t_last_s) {
  if (!std::isfinite(s.t_s)) return "non-finite time";
  if (!std::isfinite(s.range_m)) return "non-finite range";
  if (!(s.range_m > 0.0)) return "range not positive (" + std::to_string(s.range_m) + " m)";
  if (!s.v_i_mps.allFinite() || !s.v_j_mps.allFinite()) return "non-finite velocity";
  if (t_last_s && !(s.t_s > *t_last_s))
    return "time not increasing (" + std::to_string(s.t_s) + " s after " + std::to_string(*t_last_s) + " s)";
  return {};
}

AmlPoseEstimator::AmlPoseEstimator(const PairwiseParams& params) : params_(params) {
  for (auto& s : samples_) resetObjective(s);
}

bool AmlPoseEstimator::update(const RangeStep& s, std::string* reject_reason) {
  const std::string why = checkRangeStep(s, started_ ? std::optional<double>(t_last_s_) : std::nullopt);
  if (reject_reason) *reject_reason = why;
  if (!why.empty()) return false;
  const bool have_dz = params_.height_sigma_m > 0.0 && s.z_i_m && s.z_j_m && std::isfinite(*s.z_i_m) &&
                       std::isfinite(*s.z_j_m);
  const double wz = have_dz ? std::pow(params_.range_sigma_m / params_.height_sigma_m, 2) : 0.0;
  const double dz = have_dz ? *s.z_j_m - *s.z_i_m : 0.0;
  fourier_valid_ = false;
  if (!started_) {
    started_ = true;
    t_last_s_ = t_step_s_ = s.t_s;
    d_prev_m_ = s.range_m;
    for (auto& o : samples_) {
      resetObjective(o);
      if (have_dz) addHeightTerm(o, dz, wz);
    }
    weight_sum_ = 1.0;
    num_ranges_ = 1;
    return true;
  }
  const double dt = s.t_s - t_last_s_;
  t_last_s_ = s.t_s;
  disp_i_m_ += s.v_i_mps * dt;
  disp_j_m_ += s.v_j_mps * dt;
  disp_bound_m_ += (s.v_i_mps.norm() + s.v_j_mps.norm()) * dt;

  // Heading-free outlier gate: |p| changes by at most the summed path lengths (triangle inequality).
  if (params_.outlier_gate_sigma > 0.0 && consecutive_gated_ < params_.outlier_max_consecutive) {
    const double slack = params_.outlier_gate_sigma *
                         std::sqrt(2.0 * params_.range_sigma_m * params_.range_sigma_m +
                                   2.0 * std::pow(params_.velocity_sigma_mps * (s.t_s - t_step_s_), 2));
    if (std::abs(s.range_m - d_prev_m_) > disp_bound_m_ + slack) {
      ++num_gated_;
      ++consecutive_gated_;
      if (reject_reason)
        *reject_reason = "range " + std::to_string(s.range_m) + " m gated as outlier (last " +
                         std::to_string(d_prev_m_) + " m)";
      return true;  // odometry kept; the range is a missed one
    }
  }
  const double alpha = std::exp(-(s.t_s - t_step_s_) / params_.tau_s);
  for (int m = 0; m < kSamples; ++m) {
    const Eigen::Vector3d u = disp_i_m_ - geometry::yawRotation(sampleYaw(m)) * disp_j_m_;
    propagateObjective(samples_[m], u, d_prev_m_, s.range_m, alpha);
    if (have_dz) addHeightTerm(samples_[m], dz, wz);
  }
  weight_sum_ = 1.0 + alpha * weight_sum_;
  t_step_s_ = s.t_s;
  d_prev_m_ = s.range_m;
  disp_i_m_.setZero();
  disp_j_m_.setZero();
  disp_bound_m_ = 0.0;
  consecutive_gated_ = 0;
  ++num_ranges_;
  return true;
}

void AmlPoseEstimator::buildFourier() const {
  if (fourier_valid_) return;
  // Discrete Fourier transform of the 5 samples: exact for harmonics 0..2.
  for (auto& h : fourier_.h) {
    h.Q.setZero();
    h.c.setZero();
    h.e = 0.0;
  }
  for (int m = 0; m < kSamples; ++m) {
    const double a = sampleYaw(m);
    const double wts[kSamples] = {1.0 / kSamples, 2.0 / kSamples * std::cos(a),
                                  2.0 / kSamples * std::sin(a), 2.0 / kSamples * std::cos(2 * a),
                                  2.0 / kSamples * std::sin(2 * a)};
    for (int b = 0; b < kSamples; ++b) {
      fourier_.h[b].Q += wts[b] * samples_[m].Q;
      fourier_.h[b].c += wts[b] * samples_[m].c;
      fourier_.h[b].e += wts[b] * samples_[m].e;
    }
  }
  fourier_valid_ = true;
}

HeadingObjective AmlPoseEstimator::evalFourier(double yaw_rad) const {
  const double basis[kSamples] = {1.0, std::cos(yaw_rad), std::sin(yaw_rad), std::cos(2 * yaw_rad),
                                  std::sin(2 * yaw_rad)};
  HeadingObjective o;
  o.Q = basis[0] * fourier_.h[0].Q;
  o.c = basis[0] * fourier_.h[0].c;
  o.e = basis[0] * fourier_.h[0].e;
  for (int b = 1; b < kSamples; ++b) {
    o.Q += basis[b] * fourier_.h[b].Q;
    o.c += basis[b] * fourier_.h[b].c;
    o.e += basis[b] * fourier_.h[b].e;
  }
  return o;
}

HeadingObjective AmlPoseEstimator::objectiveAt(double yaw_rad) const {
  buildFourier();
  return evalFourier(yaw_rad);
}

RangeQcqpSolution AmlPoseEstimator::solveAt(double yaw_rad) const {
  const HeadingObjective o = objectiveAt(yaw_rad);
  return solveRangeQcqp(o.Q, o.c, o.e, d_prev_m_);
}

std::vector<double> AmlPoseEstimator::costProfile(int n) const {
  std::vector<double> out(static_cast<size_t>(std::max(n, 0)));
  for (int g = 0; g < n; ++g) {
    const RangeQcqpSolution sol = solveAt(kTwoPi * g / n);
    out[g] = sol.ok ? sol.cost : std::numeric_limits<double>::infinity();
  }
  return out;
}

double AmlPoseEstimator::costAt(double yaw_rad) const {
  const RangeQcqpSolution s = solveAt(yaw_rad);
  return s.ok ? s.cost : std::numeric_limits<double>::infinity();
}

bool AmlPoseEstimator::fullSearch(double* yaw_rad, double* margin_m2) {
  const int G = std::max(params_.heading_grid, 3);
  const std::vector<double> cost = costProfile(G);
  int best = 0;
  for (int g = 1; g < G; ++g)
    if (cost[g] < cost[best]) best = g;
  if (!std::isfinite(cost[best])) return false;
  // Margin: the best local minimum of the grid profile outside the best one's basin.
  double second = std::numeric_limits<double>::infinity(), fmax = cost[best];
  for (int g = 0; g < G; ++g) {
    if (std::isfinite(cost[g])) fmax = std::max(fmax, cost[g]);
    if (g == best) continue;
    const double l = cost[(g + G - 1) % G], r = cost[(g + 1) % G];
    if (cost[g] <= l && cost[g] <= r) second = std::min(second, cost[g]);
  }
  *margin_m2 = (std::isfinite(second) ? second : fmax) - cost[best];

  // Refine below the grid: golden section on the bracket of the best grid point.
  const double step = kTwoPi / G;
  double yaw = step * best;
  if (params_.refine_heading) {
    const auto f = [&](double a) { return costAt(a); };
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double a = yaw - step, b = yaw + step;
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    double f1 = f(x1), f2 = f(x2);
    for (int it = 0; it < 60 && (b - a) > 1e-11; ++it) {
      if (f1 < f2) {
        b = x2; x2 = x1; f2 = f1; x1 = b - gr * (b - a); f1 = f(x1);
      } else {
        a = x1; x1 = x2; f1 = f2; x2 = a + gr * (b - a); f2 = f(x2);
      }
    }
    // Accept the refined heading only if it is lower by more than the rounding of f: f = sᵀQs − 2cᵀs + e
    // cancels terms that grow with the forgetting window (1e5 m² is common), so at a grid heading that
    // is already exact (noise-free data) the golden section would otherwise wander inside that noise.
    const double cand = 0.5 * (a + b);
    const RangeQcqpSolution sb = solveAt(yaw);
    const HeadingObjective ob = objectiveAt(yaw);
    Eigen::Vector4d sv;
    sv << sb.p_m, sb.w_m;
    const double round_m2 =
        1e-13 * (std::abs(ob.e) + std::abs(sv.dot(ob.Q * sv)) + 2.0 * std::abs(ob.c.dot(sv)));
    if (f(cand) < cost[best] - round_m2) yaw = cand;
  }
  *yaw_rad = yaw;
  ++full_solves_;
  t_full_s_ = t_last_s_;
  const double w = std::max(weight_sum_, 1.0);
  full_cost_per_w_ = costAt(yaw) / w;
  full_margin_per_w_ = *margin_m2 / w;
  return true;
}

bool AmlPoseEstimator::trackHeading(double* yaw_rad) {
  // Bracket the local minimum next to the last heading (walking downhill), then successive
  // parabolic interpolation through the best three points.
  const double h = params_.heading_track_step_rad;
  double xa = track_yaw_rad_ - h, xb = track_yaw_rad_, xc = track_yaw_rad_ + h;
  double fa = costAt(xa), fb = costAt(xb), fc = costAt(xc);
  while (fa < fb || fc < fb) {
    if (fa < fc) {
      xc = xb; fc = fb; xb = xa; fb = fa; xa = xb - h; fa = costAt(xa);
    } else {
      xa = xb; fa = fb; xb = xc; fb = fc; xc = xb + h; fc = costAt(xc);
    }
    if (std::abs(xb - track_yaw_rad_) > params_.heading_track_max_rad) return false;
  }
  if (!std::isfinite(fb)) return false;
  for (int it = 0; it < 3; ++it) {
    const double d1 = (xb - xa) * (fb - fc), d2 = (xb - xc) * (fb - fa);
    const double den = 2.0 * (d1 - d2);
    if (!(std::abs(den) > 0)) break;
    const double x = xb - ((xb - xa) * d1 - (xb - xc) * d2) / den;
    if (!(x > xa && x < xc) || std::abs(x - xb) < 1e-5) break;
    const double fx = costAt(x);
    if (!(fx < fb)) {  // the vertex narrows the bracket from its side
      if (x < xb) { xa = x; fa = fx; } else { xc = x; fc = fx; }
      continue;
    }
    if (x < xb) { xc = xb; fc = fb; } else { xa = xb; fa = fb; }
    xb = x;
    fb = fx;
  }
  // Lost: the cost per range grew by a good part of the margin the last full search had.
  const double w = std::max(weight_sum_, 1.0);
  if (fb / w - full_cost_per_w_ > params_.heading_lost_margin_fraction * std::max(full_margin_per_w_, 0.0))
    return false;
  *yaw_rad = xb;
  return true;
}

PoseEstimate AmlPoseEstimator::estimate() {
  PoseEstimate est;
  est.num_ranges = num_ranges_;
  if (num_ranges_ < 2) return est;
  buildFourier();
  const bool ambiguous = full_margin_per_w_ < params_.heading_ambiguous_margin_m2;
  const double period_s = ambiguous ? params_.heading_ambiguous_period_s : params_.heading_full_period_s;
  double yaw = 0.0;
  bool have = params_.heading_track && track_valid_ && t_last_s_ - t_full_s_ < period_s && trackHeading(&yaw);
  double margin_m2 = full_margin_per_w_ * std::max(weight_sum_, 1.0);
  if (!have) have = fullSearch(&yaw, &margin_m2);
  if (!have) {
    track_valid_ = false;
    return est;
  }
  track_valid_ = true;
  track_yaw_rad_ = yaw;
  return finishEstimate(yaw, margin_m2);
}

PoseEstimate AmlPoseEstimator::finishEstimate(double yaw, double margin_m2) {
  PoseEstimate est;
  est.num_ranges = num_ranges_;
  est.heading_margin = margin_m2;
  const RangeQcqpSolution sol = solveAt(yaw);
  if (!sol.ok) return est;
  const Eigen::Matrix3d T = geometry::yawRotation(yaw);
  // Odometry after the latest range used (gated ranges) moves p on to now.
  est.p_m = sol.p_m - disp_i_m_ + T * disp_j_m_;
  est.yaw_rad = wrapTwoPi(yaw);
  est.cost = sol.cost;
  est.valid = est.p_m.allFinite();

  // Covariance: 2σ²(∇²F)⁻¹ with F(p, ψ) = f(p, d − |p|; ψ) the cost on the constraint, at the optimum;
  // σ² the larger of the nominal range variance and the fitted residual variance.
  // The covariance's Hessian (33 objective evaluations) is refreshed after a full search and
  // every heading_cov_period_s of tracking; in between the last one is mapped to now.
  const bool fresh_cov = !cov_valid_ || t_full_s_ == t_last_s_ || t_last_s_ - t_cov_s_ >= params_.heading_cov_period_s;
  if (fresh_cov) {
    cov_core_ = headingCovariance(sol, yaw);
    cov_valid_ = true;
    t_cov_s_ = t_last_s_;
  }
  // Map the position part to now: p_now = p + T(ψ) D_j − D_i, ∂p_now/∂ψ = T'(ψ) D_j.
  Eigen::Matrix4d Jm = Eigen::Matrix4d::Identity();
  Jm.block<3, 1>(0, 3) << -std::sin(yaw) * disp_j_m_.x() - std::cos(yaw) * disp_j_m_.y(),
      std::cos(yaw) * disp_j_m_.x() - std::sin(yaw) * disp_j_m_.y(), 0.0;
  est.cov = Jm * cov_core_ * Jm.transpose();
  return est;
}

Eigen::Matrix4d AmlPoseEstimator::headingCovariance(const RangeQcqpSolution& sol, double yaw) const {
  auto F = [&](const Eigen::Vector4d& x) {
    const HeadingObjective o = evalFourier(x(3));
    const Eigen::Vector3d p = x.head<3>();
    return rangeQuadraticCost(o.Q, o.c, o.e, p, d_prev_m_ - p.norm());
  };
  Eigen::Vector4d x0;
  x0 << sol.p_m, yaw;
  const Eigen::Vector4d hstep(1e-4, 1e-4, 1e-4, 1e-4);
  Eigen::Matrix4d H;
  const double f0 = F(x0);
  for (int a = 0; a < 4; ++a) {
    Eigen::Vector4d xp = x0, xm = x0;
    xp(a) += hstep(a);
    xm(a) -= hstep(a);
    H(a, a) = (F(xp) - 2.0 * f0 + F(xm)) / (hstep(a) * hstep(a));
    for (int b = a + 1; b < 4; ++b) {
      Eigen::Vector4d xpp = x0, xpm = x0, xmp = x0, xmm = x0;
      xpp(a) += hstep(a); xpp(b) += hstep(b);
      xpm(a) += hstep(a); xpm(b) -= hstep(b);
      xmp(a) -= hstep(a); xmp(b) += hstep(b);
      xmm(a) -= hstep(a); xmm(b) -= hstep(b);
      H(a, b) = H(b, a) = (F(xpp) - F(xpm) - F(xmp) + F(xmm)) / (4.0 * hstep(a) * hstep(b));
    }
  }
  const double sigma2 = std::max(params_.range_sigma_m * params_.range_sigma_m,
                                 sol.cost / std::max(weight_sum_ - 4.0, 1.0));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(H);
  Eigen::Vector4d inv = Eigen::Vector4d::Zero();
  const double hmax = std::max(es.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
  for (int k = 0; k < 4; ++k) {
    const double ev = es.eigenvalues()(k);
    inv(k) = ev > 1e-12 * hmax ? 2.0 * sigma2 / ev : 1e6;  // unobservable direction: huge variance
  }
  return es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
}

const char* toString(EstimatorKind kind) {
  switch (kind) {
    case EstimatorKind::kAml: return "aml";
    case EstimatorKind::kEkf: return "ekf";
  }
  return "?";
}

std::optional<EstimatorKind> parseEstimatorKind(const std::string& name) {
  for (const EstimatorKind k : {EstimatorKind::kAml, EstimatorKind::kEkf})
    if (name == toString(k)) return k;
  return std::nullopt;
}

std::unique_ptr<PairwiseEstimator> makePairwiseEstimator(EstimatorKind kind, const PairwiseParams& params) {
  switch (kind) {
    case EstimatorKind::kAml: return std::make_unique<AmlPoseEstimator>(params);
    case EstimatorKind::kEkf: return std::make_unique<EkfPoseEstimator>(params);
  }
  return nullptr;
}

}  // namespace glint::estimator
