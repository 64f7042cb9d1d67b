// glint (BSD-3-Clause): the quadratic problem shared by AML trilateration and the pose estimator.
//
// Paper 001, Eqs. 9–19: minimise f(s) = sᵀQs − 2cᵀs + e over s = (p, w) subject to
// |p|² = (d − w)², with p a position (m) and w the residual (m) of the reference range d.
#pragma once

#include <Eigen/Dense>

namespace glint::estimator {

struct RangeQcqpSolution {
  bool ok = false;           // false only for an indefinite pencil (degenerate data) or bad input
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  double w_m = 0.0;          // residual of the reference range
  double cost = 0.0;         // f at the solution (m²)
  double lambda = 0.0;       // Lagrange multiplier of the (p, r) form, see range_qcqp.cpp
  bool hard_case = false;    // the minimiser is not unique: p_m and mirror_p_m are both minimisers
  Eigen::Vector3d mirror_p_m = Eigen::Vector3d::Zero();
};

// Exact global minimiser of the problem above. Instead of the paper's degree-8 polynomial (whose two
// leading coefficients cancel) it substitutes r = d − w, which makes the constraint the
// homogeneous |p|² − r² = 0, and solves the resulting one-constraint QCQP through its secular equation:
// by the S-lemma (Moré 1993) the global minimiser is the unique KKT point whose multiplier keeps
// Q' − λJ positive semidefinite, and on that interval the constraint is monotone in λ.
// Cost: one 3x3 eigen-decomposition plus a scalar root search (~0.3 µs).
RangeQcqpSolution solveRangeQcqp(const Eigen::Matrix4d& Q, const Eigen::Vector4d& c, double e,
                                 double d_m);

// f(s) for s = (p, w).
inline double rangeQuadraticCost(const Eigen::Matrix4d& Q, const Eigen::Vector4d& c, double e,
                                 const Eigen::Vector3d& p_m, double w_m) {
  Eigen::Vector4d s;
  s << p_m, w_m;
  return s.dot(Q * s) - 2.0 * c.dot(s) + e;
}

}  // namespace glint::estimator
