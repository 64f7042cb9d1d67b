// glint (BSD-3-Clause): reflection-based relative localisation (paper 000, Eqs. 1, 4-21).
// Written from the paper's text; see reflection.hpp for the choices where the text is garbled.
//
// Why alpha_r^max is not a floor by default: in the vertical plane the two cone axes meet at the
// range R = 2 z_o / (tan beta_r - tan beta_d) (the direct line z = R tan beta_d and the reflection
// line z = -2 z_o + R tan beta_r), so the cones' angular gap is Delta ~ 2 z_o / R. With a combined
// vertical half-width w = alpha_d + alpha_r the intersection runs from R/(1 + w/Delta) to
// R/(1 - w/Delta), and samples uniform along the reflection axis (Eq. 18) average to about
// R / (1 - (w/Delta)^2): a range bias that grows with w^2. Table I's 3 deg floor on alpha_r
// roughly doubles w at long range, where the measured spread is a pixel or less.
// The same picture gives the remedy used by the filter (ObservationSpace::kInverseDepth): a point
// at range rho, at angle a off the reflection axis, is inside the direct cone iff
// |a + 2 z_o (1/R - 1/rho)| <= alpha_d (small angles): linear, hence symmetric, in 1/rho about
// 1/R. Eq. 18 samples uniformly in l ~ rho, i.e. with density rho^2 in 1/rho (d(1/rho) =
// drho/rho^2); weighting each inlier by 1/rho^2 makes it uniform in 1/rho, and averaging 1/rho
// then removes the bias. The bearing is averaged as angles.
#include "estimator/reflection.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry/rotation.hpp"

namespace glint::estimator {

namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

// A unit vector perpendicular to `axis` and horizontal (z = 0), pointing to the left of it
// (z_hat x axis); for a vertical axis, y.
Eigen::Vector3d horizontalNormal(const Eigen::Vector3d& axis) {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ().cross(axis);
  const double len = n.norm();
  if (len < 1e-9) return Eigen::Vector3d::UnitY();
  return n / len;
}

// Elevation of a direction above the horizontal plane (negative below).
double elevation(const Eigen::Vector3d& v) { return std::atan2(v.z(), std::hypot(v.x(), v.y())); }

}  // namespace

ReflectionParams ReflectionParams::indoor() { return ReflectionParams{}; }

ReflectionParams ReflectionParams::outdoor() {
  ReflectionParams p;
  p.alpha_r_max_rad = 4.0 * kDegToRad;
  p.alpha_d_max_rad = 3.0 * kDegToRad;
  p.v_d_max_rad = 3.0 * kDegToRad;
  p.x_max_m = 40.0;
  p.z_max_m = 10.0;
  return p;
}

Eigen::Vector3d ReflectionCones::reflectionPoint(double gamma_rad, double l_m, double alpha_rad,
                                                 double v_rad) const {
  return apex_m + l_m * axis_r + l_m * std::tan(alpha_rad) * std::cos(gamma_rad) * n1 +
         l_m * std::tan(v_rad) * std::sin(gamma_rad) * n2;
}

bool ReflectionCones::insideDirectCone(const Eigen::Vector3d& p) const {
  // Eq. 19-20: projection on the axis within [0, l_d].
  const double s = p.dot(axis_d);
  if (!(s > 0.0) || s > l_d_m) return false;
  // Eq. 21, with the cross-section measured along the cone's own normals n4 (horizontal, v_d)
  // and n3 (vertical-ish, alpha_d); the paper's y and z components are the same for a
  // horizontal axis.
  const Eigen::Vector3d q = p - s * axis_d;
  const double eh = q.dot(n4) / (s * std::tan(v_d_rad));
  const double ev = q.dot(n3) / (s * std::tan(alpha_d_rad));
  return eh * eh + ev * ev <= 1.0;
}

bool ReflectionCones::insideReflectionCone(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d rel = p - apex_m;
  const double s = rel.dot(axis_r);
  if (s < l_r_min_m || s > l_r_max_m || !(s > 0.0)) return false;
  const Eigen::Vector3d q = rel - s * axis_r;
  const double ev = q.dot(n1) / (s * std::tan(alpha_r_rad));
  const double eh = q.dot(n2) / (s * std::tan(v_r_rad));
  return eh * eh + ev * ev <= 1.0;
}

std::optional<ReflectionCones> buildCones(const ReflectionMeasurement& m, const ReflectionParams& p,
                                          std::string* reason) {
  auto fail = [&](const char* why) -> std::optional<ReflectionCones> {
    if (reason) *reason = why;
    return std::nullopt;
  };
  if (!std::isfinite(m.z_o_m)) return fail("observer height is not finite");
  if (!(m.z_o_m > 0.0)) return fail("observer height z_o must be > 0");
  if (!finite3(m.direct)) return fail("direct bearing is not finite");
  if (!m.has_reflection) return fail("no reflection in this frame");
  if (!finite3(m.reflection)) return fail("reflection bearing is not finite");
  if (m.has_extents && (!finite3(m.reflection_v) || !finite3(m.reflection_h)))
    return fail("reflection extent bearing is not finite");
  const double nd = m.direct.norm(), nr = m.reflection.norm();
  if (!(nd > 1e-12) || !(nr > 1e-12)) return fail("zero-length bearing");
  const Eigen::Vector3d bd = m.direct / nd;
  const Eigen::Vector3d br = m.reflection / nr;
  if (!(bd.x() > 1e-6)) return fail("direct bearing not in front of the camera (x <= 0)");
  if (!(br.z() < -1e-9)) return fail("reflection bearing not below the horizon");
  if (!(br.z() < bd.z())) return fail("reflection not below the direct blob");

  ReflectionCones c;
  const double zo = m.z_o_m;
  const double k = zo / std::abs(br.z());
  c.r_m = Eigen::Vector3d(k * br.x(), k * br.y(), -zo);  // Eq. 6
  c.apex_m = Eigen::Vector3d(0.0, 0.0, -2.0 * zo);       // Eq. 9
  // d_r = (r - a)/|r - a| = the reflection bearing mirrored in the surface.
  c.axis_r = Eigen::Vector3d(br.x(), br.y(), -br.z());
  c.l_r_min_m = (c.r_m - c.apex_m).norm();  // Eq. 18: start on the surface
  // Eq. 12 with its z term corrected: r moved z_m up along the axis, i.e. height z_m above the
  // surface, so |p_r - a| = (z_o + z_m) / |z_r|.
  c.l_r_max_m = (zo + p.z_max_m) / std::abs(br.z());
  c.n2 = horizontalNormal(c.axis_r);
  c.n1 = c.axis_r.cross(c.n2);  // in the vertical plane of the axis, pointing up

  // Eqs. 10-11 as angles at the apex a. The mirror keeps angles, so the angle at a between the
  // rays to r and r_v equals the one at the camera between b_r and b_v: alpha_r is the elevation
  // difference beta_v - beta_r (Eq. 10), v_r the horizontal offset of b_h across the axis
  // (Eq. 11 without its small-angle x-y distances). Vertical spread -> alpha_r (n1), horizontal
  // -> v_r (n2): the geometry, not the text's major/minor (reflection.hpp).
  double alpha = p.alpha_r_max_rad, v = p.alpha_r_max_rad;
  if (m.has_extents) {
    const Eigen::Vector3d bv = m.reflection_v.normalized();
    const Eigen::Vector3d bh = m.reflection_h.normalized();
    alpha = std::abs(elevation(bv) - elevation(br));
    v = std::asin(std::min(1.0, std::abs(bh.dot(c.n2))));
    alpha = std::max(alpha, p.min_half_width_rad);
    v = std::max(v, p.min_half_width_rad);
    if (p.alpha_r_mode == AlphaRMode::kFloor) alpha = std::max(alpha, p.alpha_r_max_rad);
  }
  // A half-angle >= 90 deg is not a cone; cap well below.
  const double cap = 60.0 * kDegToRad;
  c.alpha_r_rad = std::min(alpha, cap);
  c.v_r_rad = std::min(v, cap);

  c.axis_d = bd;
  c.n4 = horizontalNormal(bd);
  c.n3 = bd.cross(c.n4);
  c.alpha_d_rad = p.alphaD();
  c.v_d_rad = p.vD();
  c.l_d_m = p.x_max_m / bd.x();  // |p_d| of Eq. 17
  return c;
}

LengthBand reachableLength(const ReflectionCones& c) {
  // A point of the reflection cone at length l lies within rho = l tan(max(alpha_r, v_r)) of the
  // axis point q = a + l d_r; it can be inside the direct cone only if q's distance to the direct
  // axis is <= (s + rho) tan(max(alpha_d, v_d)) + rho and s - rho <= l_d, s = q . d_d. Scanned on
  // a grid and widened by one step each way; no reachable grid point: the whole length.
  constexpr int kSteps = 512;
  const LengthBand whole{c.l_r_min_m, c.l_r_max_m};
  if (!(c.l_r_max_m > c.l_r_min_m)) return whole;
  const double tan_r = std::tan(std::max(c.alpha_r_rad, c.v_r_rad));
  const double tan_d = std::tan(std::max(c.alpha_d_rad, c.v_d_rad));
  const double step = (c.l_r_max_m - c.l_r_min_m) / kSteps;
  int first = -1, last = -1;
  for (int k = 0; k <= kSteps; ++k) {
    const double l = c.l_r_min_m + k * step;
    const Eigen::Vector3d q = c.apex_m + l * c.axis_r;
    const double rho = l * tan_r, s = q.dot(c.axis_d);
    if (s + rho <= 0.0 || s - rho > c.l_d_m) continue;
    if ((q - s * c.axis_d).norm() <= (s + rho) * tan_d + rho) {
      if (first < 0) first = k;
      last = k;
    }
  }
  if (first < 0) return whole;
  return {std::max(c.l_r_min_m, c.l_r_min_m + (first - 1) * step), std::min(c.l_r_max_m, c.l_r_min_m + (last + 1) * step)};
}

int sampleInliers(const ReflectionCones& c, int n, std::mt19937_64& rng,
                  std::vector<Eigen::Vector3d>* inliers) {
  inliers->clear();
  if (n <= 0 || !(c.l_r_max_m > c.l_r_min_m)) return 0;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double tan_vd = std::tan(c.v_d_rad), tan_ad = std::tan(c.alpha_d_rad);
  const double inv_vd2 = 1.0 / (tan_vd * tan_vd), inv_ad2 = 1.0 / (tan_ad * tan_ad);
  const LengthBand band = reachableLength(c);
  const double dl = band.hi_m - band.lo_m;
  for (int i = 0; i < n; ++i) {
    // Eq. 18: gamma, alpha, v, l uniform.
    const double g = kTwoPi * u01(rng);
    const double ta = std::tan(c.alpha_r_rad * u01(rng));
    const double tv = std::tan(c.v_r_rad * u01(rng));
    const double l = band.lo_m + dl * u01(rng);
    const Eigen::Vector3d pt =
        c.apex_m + l * (c.axis_r + (ta * std::cos(g)) * c.n1 + (tv * std::sin(g)) * c.n2);
    // Eqs. 19-21 inlined (the same test as insideDirectCone).
    const double s = pt.dot(c.axis_d);
    if (!(s > 0.0) || s > c.l_d_m) continue;
    const Eigen::Vector3d q = pt - s * c.axis_d;
    const double eh = q.dot(c.n4), ev = q.dot(c.n3);
    if ((eh * eh * inv_vd2 + ev * ev * inv_ad2) <= s * s) inliers->push_back(pt);
  }
  return static_cast<int>(inliers->size());
}

// --- particle filter ----------------------------------------------------------------------------

ReflectionEstimator::ReflectionEstimator(const ReflectionParams& params,
                                         const ParticleFilterParams& pf, std::uint64_t seed)
    : params_(params), pf_(pf), seed_(seed), rng_(seed), depth_(pf.depth) {
  pf_.particles = std::max(1, pf_.particles);
}

void ReflectionEstimator::reset() {
  rng_.seed(seed_);
  initialized_ = false;
  have_t_ = false;
  pos_.clear();
  vel_.clear();
  w_.clear();
  inliers_.clear();
  depth_.reset();
  last_ = PositionEstimate{};
}

void ReflectionEstimator::initFrom(const std::vector<Eigen::Vector3d>& pts) {
  const int n = pf_.particles;
  pos_.resize(n);
  vel_.resize(n);
  w_.assign(n, 1.0 / n);
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    pos_[i] = pts[pick(rng_)] + pf_.init_jitter_m * Eigen::Vector3d(g(rng_), g(rng_), g(rng_));
    vel_[i] = pf_.init_velocity_sigma_mps * Eigen::Vector3d(g(rng_), g(rng_), g(rng_));
  }
  initialized_ = true;
}

void ReflectionEstimator::predict(double dt) {
  if (!(dt > 0.0)) return;
  std::normal_distribution<double> g(0.0, pf_.accel_sigma_mps2);
  const double h = 0.5 * dt * dt;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const Eigen::Vector3d a(g(rng_), g(rng_), g(rng_));
    pos_[i] += vel_[i] * dt + a * h;  // constant velocity + white acceleration
    vel_[i] += a * dt;
  }
}

namespace {
// (azimuth, elevation, 1/range) of a point seen from the camera.
Eigen::Vector3d toInverseDepth(const Eigen::Vector3d& p) {
  const double rho = std::max(p.norm(), 1e-6);
  return Eigen::Vector3d(std::atan2(p.y(), p.x()), std::asin(std::clamp(p.z() / rho, -1.0, 1.0)),
                         1.0 / rho);
}
}  // namespace

void ReflectionEstimator::resetFromInliers(const std::vector<Eigen::Vector3d>& pts) {
  const int n = static_cast<int>(pos_.size());
  const int k = std::min(n, static_cast<int>(std::lround(pf_.reset_fraction * n)));
  if (k <= 0 || pts.empty()) return;
  // Inliers drawn as the observation sees them: by 1/range^2 in the inverse-depth space (uniform
  // in 1/range), uniformly otherwise.
  const bool inv = pf_.observation == ObservationSpace::kInverseDepth;
  std::vector<double> cum(pts.size());
  double acc = 0.0;
  for (std::size_t j = 0; j < pts.size(); ++j) cum[j] = (acc += inv ? 1.0 / pts[j].squaredNorm() : 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::normal_distribution<double> g(0.0, 1.0);
  const double w_mean = 1.0 / n;  // the weights sum to 1 between frames
  for (int r = 0; r < k; ++r) {
    const int i = pick(rng_);
    const auto j = static_cast<std::size_t>(std::lower_bound(cum.begin(), cum.end(), u01(rng_) * acc) - cum.begin());
    pos_[i] = pts[std::min(j, pts.size() - 1)] + pf_.init_jitter_m * Eigen::Vector3d(g(rng_), g(rng_), g(rng_));
    vel_[i] = vel_[pick(rng_)];
    w_[i] = w_mean;
  }
}

void ReflectionEstimator::updateInliers(const std::vector<Eigen::Vector3d>& pts) {
  resetFromInliers(pts);
  // The inliers are this frame's observation; we summarise them by their (weighted) mean and
  // scatter and weight each particle with a Cauchy kernel of its Mahalanobis distance to that
  // cloud, w *= 1 / (1 + d^2 / c^2): O(particles + inliers) rather than a kernel sum over every
  // (particle, inlier) pair, and heavy-tailed, so a frame whose cones are off does not wipe the
  // cloud out.
  const bool inv = pf_.observation == ObservationSpace::kInverseDepth;
  auto coord = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return inv ? toInverseDepth(p) : p; };
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  for (const auto& p : pts) {
    const double w = inv ? 1.0 / p.squaredNorm() : 1.0;  // uniform in l -> uniform in 1/range
    mean += w * coord(p);
    wsum += w;
  }
  mean /= wsum;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const double w = inv ? 1.0 / p.squaredNorm() : 1.0;
    const Eigen::Vector3d d = coord(p) - mean;
    cov += w * d * d.transpose();
  }
  cov /= wsum;
  if (inv) {
    // Floors: min_obs_sigma_m across the line of sight and along it, at the cloud's range.
    const double range = 1.0 / std::max(mean.z(), 1e-6);
    const double s_ang = pf_.min_obs_sigma_m / range, s_u = pf_.min_obs_sigma_m * mean.z() * mean.z();
    cov.diagonal() += Eigen::Vector3d(s_ang * s_ang, s_ang * s_ang, s_u * s_u);
  } else {
    cov.diagonal().array() += pf_.min_obs_sigma_m * pf_.min_obs_sigma_m;
  }
  cov *= pf_.kernel_scale * pf_.kernel_scale;
  const Eigen::LLT<Eigen::Matrix3d> llt(cov);
  if (llt.info() != Eigen::Success) return;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const Eigen::Vector3d e = llt.matrixL().solve(coord(pos_[i]) - mean);
    w_[i] *= 1.0 / (1.0 + e.squaredNorm());
  }
  normalizeAndResample();
}

void ReflectionEstimator::updateDirect(const Eigen::Vector3d& b) {
  // Weak likelihood from the direct bearing alone: a Cauchy kernel on the particle direction's
  // angular offset from b, scaled by the direct cone's half-widths. It holds the bearing while
  // the range only follows the motion model.
  const Eigen::Vector3d bd = b.normalized();
  const Eigen::Vector3d n4 = horizontalNormal(bd);
  const Eigen::Vector3d n3 = bd.cross(n4);
  const double ta = std::tan(params_.alphaD()), tv = std::tan(params_.vD());
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const double s = pos_[i].dot(bd);
    if (!(s > 1e-6)) {
      w_[i] *= 1e-6;
      continue;
    }
    const double ev = pos_[i].dot(n3) / (s * ta), eh = pos_[i].dot(n4) / (s * tv);
    w_[i] *= 1.0 / (1.0 + ev * ev + eh * eh);
  }
  normalizeAndResample();
}

void ReflectionEstimator::normalizeAndResample() {
  const std::size_t n = w_.size();
  double sum = std::accumulate(w_.begin(), w_.end(), 0.0);
  if (!(sum > 0.0) || !std::isfinite(sum)) {
    std::fill(w_.begin(), w_.end(), 1.0 / n);  // every weight underflowed: keep the cloud
    return;
  }
  double sum2 = 0.0;
  for (auto& w : w_) {
    w /= sum;
    sum2 += w * w;
  }
  const double ess = 1.0 / sum2;
  if (ess >= pf_.resample_ess_fraction * static_cast<double>(n)) return;

  // Per-axis spread before resampling, for the roughening below.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += w_[i] * pos_[i];
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) var += w_[i] * (pos_[i] - mean).cwiseAbs2();

  // Systematic resampling.
  scratch_pos_.resize(n);
  scratch_vel_.resize(n);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double step = 1.0 / static_cast<double>(n);
  double u = u01(rng_) * step, c = w_[0];
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (u > c && j + 1 < n) c += w_[++j];
    scratch_pos_[i] = pos_[j];
    scratch_vel_[i] = vel_[j];
    u += step;
  }
  pos_.swap(scratch_pos_);
  vel_.swap(scratch_vel_);
  std::fill(w_.begin(), w_.end(), step);

  const Eigen::Vector3d sd =
      pf_.roughening * var.cwiseSqrt() * std::pow(static_cast<double>(n), -1.0 / 3.0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& p : pos_) p += Eigen::Vector3d(g(rng_), g(rng_), g(rng_)).cwiseProduct(sd);
}

PositionEstimate ReflectionEstimator::estimate() const {
  if (!initialized_) {
    PositionEstimate e;
    e.t_s = t_last_s_;
    return e;
  }
  return last_;
}

void ReflectionEstimator::smoothDepth(FrameStatus status, double z_o_m, PositionEstimate* e) {
  const double range_m = e->position_m.norm();
  if (!e->valid || !(range_m > 1e-6)) return;
  const Eigen::Vector3d b = e->position_m / range_m;
  double filtered_m = range_m;
  if (status == FrameStatus::kUpdated) {
    filtered_m = depth_.update(e->t_s, range_m, e->velocity_mps.dot(b), z_o_m);
  } else if (depth_.initialized()) {
    filtered_m = depth_.predict(e->t_s);  // no depth measured this frame: the filter's prediction
  }
  e->position_m = b * filtered_m;
}

PositionEstimate ReflectionEstimator::cloudEstimate() const {
  PositionEstimate e;
  e.t_s = t_last_s_;
  if (!initialized_) return e;
  e.valid = true;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    e.position_m += w_[i] * pos_[i];
    e.velocity_mps += w_[i] * vel_[i];
  }
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const Eigen::Vector3d d = pos_[i] - e.position_m;
    e.covariance_m2 += w_[i] * d * d.transpose();
  }
  return e;
}

FrameResult ReflectionEstimator::update(double t_s, const ReflectionMeasurement& m) {
  FrameResult res;
  auto reject = [&](const std::string& why) {
    res.status = FrameStatus::kRejected;
    res.reason = why;
    res.estimate = estimate();
    return res;
  };
  if (!std::isfinite(t_s)) return reject("time is not finite");
  if (have_t_ && t_s < t_last_s_) return reject("time went backwards");
  if (!std::isfinite(m.z_o_m)) return reject("observer height is not finite");
  if (!(m.z_o_m > 0.0)) return reject("observer height z_o must be > 0");
  if (!finite3(m.direct)) return reject("direct bearing is not finite");
  if (!(m.direct.norm() > 1e-12)) return reject("direct bearing has zero length");
  if (m.has_reflection) {
    if (!finite3(m.reflection)) return reject("reflection bearing is not finite");
    if (m.has_extents && (!finite3(m.reflection_v) || !finite3(m.reflection_h)))
      return reject("reflection extent bearing is not finite");
  }

  const double dt = have_t_ ? t_s - t_last_s_ : 0.0;
  have_t_ = true;
  t_last_s_ = t_s;
  if (initialized_ && dt > pf_.max_dt_s) initialized_ = false;  // too long a gap: start over

  int n_in = 0;
  if (m.has_reflection) {
    std::string why;
    if (auto cones = buildCones(m, params_, &why)) {
      n_in = sampleInliers(*cones, params_.samples, rng_, &inliers_);
      if (n_in == 0) res.reason = "cones do not intersect";
    } else {
      inliers_.clear();
      res.reason = why;
    }
  } else {
    inliers_.clear();
  }
  res.inliers = n_in;

  if (n_in > 0) {
    if (!initialized_) {
      initFrom(inliers_);
      depth_.reset();
    } else {
      predict(dt);
      updateInliers(inliers_);
    }
    res.status = FrameStatus::kUpdated;
  } else if (initialized_) {
    predict(dt);
    if (pf_.direct_only_likelihood) {
      updateDirect(m.direct);
      res.status = FrameStatus::kDirectOnly;
    } else {
      res.status = FrameStatus::kPredicted;
    }
  } else {
    res.status = FrameStatus::kNotInitialized;
  }
  res.estimate = cloudEstimate();
  if (initialized_) smoothDepth(res.status, m.z_o_m, &res.estimate);
  last_ = res.estimate;
  return res;
}

FrameResult ReflectionTracker::update(int id, double t_s, const ReflectionMeasurement& m) {
  auto it = filters_.find(id);
  if (it == filters_.end()) {
    const std::uint64_t s = geometry::splitmix64(seed_ ^ geometry::splitmix64(static_cast<std::uint64_t>(id)));
    it = filters_.emplace(id, ReflectionEstimator(params_, pf_, s)).first;
  }
  return it->second.update(t_s, m);
}

const ReflectionEstimator* ReflectionTracker::find(int id) const {
  auto it = filters_.find(id);
  return it == filters_.end() ? nullptr : &it->second;
}

const char* toString(FrameStatus s) {
  switch (s) {
    case FrameStatus::kUpdated: return "updated";
    case FrameStatus::kDirectOnly: return "direct-only";
    case FrameStatus::kPredicted: return "predicted";
    case FrameStatus::kNotInitialized: return "not-initialized";
    case FrameStatus::kRejected: return "rejected";
  }
  return "?";
}

}  // namespace glint::estimator
