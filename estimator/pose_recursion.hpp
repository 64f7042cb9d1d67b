// glint (BSD-3-Clause): the recursive objective of the range-only relative pose estimator
// (paper 001, Sec. III-C, Eqs. 24–31), for one fixed relative heading ψ.
//
// Frames: p is j relative to i in i's gravity-aligned odometry frame; T(ψ) = R_z(ψ) maps j's frame into
// i's. The objective after step k is f_k(s) = sᵀQs − 2cᵀs + e with s = (p_k, w_k): p_k the relative
// position at t_k and w_k the residual of the range d_k (|p_k| = d_k − w_k).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <utility>
#include <vector>

#include "geometry/rotation.hpp"

namespace glint::estimator {

struct HeadingObjective {
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Eigen::Vector4d c = Eigen::Vector4d::Zero();
  double e = 0.0;
};

// f_1 = w_1²: Q = diag(0, 0, 0, 1), c = 0, e = 0.
inline void resetObjective(HeadingObjective& o) {
  o.Q.setZero();
  o.Q(3, 3) = 1.0;
  o.c.setZero();
  o.e = 0.0;
}

// One step of Eqs. 27–31. u_m = (displacement of i) − T(ψ)(displacement of j) over (t_k, t_{k+1}], so
// p_k = p_{k+1} + u. The old residual, linearised as in Eq. 7 (w² terms dropped), is
//   w_k = −uᵀp_{k+1}/d_k + (d_{k+1}/d_k) w_{k+1} − (|u|² + d_{k+1}² − d_k²)/(2 d_k),
// i.e. s_k = A s_{k+1} + b. (The paper prints +uᵀ/d_k in Eqs. 26/30, +bᵀQA in Eq. 28 and e ← α(e + bᵀb)
// in Eq. 29; the sign of u follows from p_k = p_{k+1} + u, and substituting s_k into f_k gives the c and e
// below; all agree with the authors' implementation's objective, docs/math.md.) Then
//   Q ← e₄e₄ᵀ + α AᵀQA,  c ← α(Aᵀc − AᵀQb),  e ← α(e + bᵀQb − 2cᵀb).
inline void propagateObjective(HeadingObjective& o, const Eigen::Vector3d& u_m, double d_prev_m,
                               double d_new_m, double alpha) {
  const Eigen::Matrix3d P = o.Q.topLeftCorner<3, 3>();
  const Eigen::Vector3d q = o.Q.block<3, 1>(0, 3);
  const double r = o.Q(3, 3);
  const Eigen::Vector3d cp = o.c.head<3>();
  const double cw = o.c(3);
  const Eigen::Vector3d ap = -u_m / d_prev_m;  // ∂w_k/∂p_{k+1}
  const double aw = d_new_m / d_prev_m;        // ∂w_k/∂w_{k+1}
  const double beta = -(u_m.squaredNorm() + d_new_m * d_new_m - d_prev_m * d_prev_m) / (2.0 * d_prev_m);
  const Eigen::Vector3d Pu = P * u_m;
  const double qu = q.dot(u_m);
  // e uses the old Q and c.
  const double e_new = alpha * (o.e + u_m.dot(Pu) + 2.0 * beta * qu + r * beta * beta -
                                2.0 * (cp.dot(u_m) + cw * beta));
  const Eigen::Vector3d cp_new = alpha * (cp + cw * ap - Pu - ap * qu - beta * q - beta * r * ap);
  const double cw_new = alpha * aw * (cw - qu - beta * r);
  const Eigen::Matrix3d P_new =
      alpha * (P + q * ap.transpose() + ap * q.transpose() + r * ap * ap.transpose());
  const Eigen::Vector3d q_new = alpha * aw * (q + r * ap);
  o.Q.topLeftCorner<3, 3>() = P_new;
  o.Q.block<3, 1>(0, 3) = q_new;
  o.Q.block<1, 3>(3, 0) = q_new.transpose();
  o.Q(3, 3) = 1.0 + alpha * aw * aw * r;
  o.c << cp_new, cw_new;
  o.e = e_new;
}

// Height pseudo-measurement at the newest step: weight·(p_z − Δz)² with Δz = z_j − z_i. Both heights are
// in the same gravity-aligned sense, so this pins the vertical offset whose sign the ranges alone cannot
// give without vertical relative motion (docs/math.md). It is ψ-independent.
inline void addHeightTerm(HeadingObjective& o, double dz_m, double weight) {
  o.Q(2, 2) += weight;
  o.c(2) += weight * dz_m;
  o.e += weight * dz_m * dz_m;
}

// The oracle the closed form is tested against: one copy of (Q, c, e) per heading on a list.
class BruteForceHeadingRecursion {
 public:
  BruteForceHeadingRecursion(std::vector<double> yaws_rad, double tau_s)
      : yaws_rad_(std::move(yaws_rad)), tau_s_(tau_s), objectives_(yaws_rad_.size()) {}
  void start(double t_s, double range_m) {
    for (auto& o : objectives_) resetObjective(o);
    t_s_ = t_s;
    d_m_ = range_m;
  }
  // disp_*_m: each agent's displacement over (t_prev, t_s] in its own frame.
  void step(double t_s, const Eigen::Vector3d& disp_i_m, const Eigen::Vector3d& disp_j_m, double range_m) {
    const double alpha = std::exp(-(t_s - t_s_) / tau_s_);
    for (size_t k = 0; k < yaws_rad_.size(); ++k) {
      const Eigen::Vector3d u = disp_i_m - geometry::yawRotation(yaws_rad_[k]) * disp_j_m;
      propagateObjective(objectives_[k], u, d_m_, range_m, alpha);
    }
    t_s_ = t_s;
    d_m_ = range_m;
  }
  const HeadingObjective& objective(size_t k) const { return objectives_[k]; }
  double yaw(size_t k) const { return yaws_rad_[k]; }
  size_t size() const { return yaws_rad_.size(); }
  double latestRange() const { return d_m_; }

 private:
  std::vector<double> yaws_rad_;
  double tau_s_;
  std::vector<HeadingObjective> objectives_;
  double t_s_ = 0.0, d_m_ = 1.0;
};

}  // namespace glint::estimator
