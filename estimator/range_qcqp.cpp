// glint (BSD-3-Clause): exact solver of the range-constrained quadratic problem (paper 001, Eqs. 9–19).
//
// Derivation (written from the paper; the paper's own route is a degree-8 polynomial from Cramer's rule):
// with r = d − w (the range itself) and s' = (p, r) the objective stays quadratic,
//   f = s'ᵀQ's' − 2c'ᵀs' + e',  Q' = MQM,  c' = M(c − dQe₄),  M = diag(1, 1, 1, −1),
// and the constraint becomes homogeneous: s'ᵀJs' = 0 with J = diag(1, 1, 1, −1). KKT: (Q' − λJ)s' = c'.
// Rotating p by the eigenvectors U of the p-block P = UΣUᵀ (a rotation keeps J) and eliminating y = Uᵀp:
//   S(λ) = ρ + λ − Σ h_k²/(σ_k − λ)          (Schur complement, concave on λ < σ₁)
//   N(λ) = γ − Σ h_k g_k/(σ_k − λ),  r = N/S,  y_k = (g_k − h_k r)/(σ_k − λ)
// with h = Uᵀq' (q' the p–r block), g = Uᵀc'_p, γ = c'_r, ρ = Q'_rr. Q' − λJ ≻ 0 ⇔ λ < σ₁ and S(λ) > 0:
// one interval (λ_a, λ_b). There φ(λ) = |y|² − r² is strictly increasing (dφ/dλ = 2(Js')ᵀ(Q'−λJ)⁻¹(Js'))
// from −∞ to +∞, so its root is unique and, by the S-lemma, the global minimiser. We root-find
// F(λ) = log|ỹ|² − log N², ỹ = S·y, which has the sign of φ on the interval and no pole at the roots of S,
// with Newton steps safeguarded by a bracket. If the root sits on the boundary (the "hard case": coplanar
// anchors, motion without any vertical component) the minimiser is a particular solution plus a multiple of
// the null vector of Q' − λJ, and the two multiples are the two mirror solutions.
#include "estimator/range_qcqp.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {
namespace {

struct SecularEval {
  bool pd = false;
  double S = 0, Sp = 0, N = 0, F = 0, Fp = 0;
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  double r = 0;
};

// The (p, r) form of the problem, p rotated into the eigenbasis of its block P = UΣUᵀ.
struct SecularProblem {
  Eigen::Matrix3d P;
  Eigen::Vector3d q;  // the p–r block
  double rho = 0;     // Q'_rr
  Eigen::Vector3d cp;
  double gam = 0;     // c'_r
  Eigen::Vector3d sig, h, g;  // Σ (ascending), Uᵀq, Uᵀc'_p
  Eigen::Matrix3d U;
  double scale = 0;

  SecularProblem(const Eigen::Matrix4d& Q, const Eigen::Vector4d& c, double d_m) {
    P = Q.topLeftCorner<3, 3>();
    q = -Q.block<3, 1>(0, 3);
    rho = Q(3, 3);
    const Eigen::Vector4d cm = c - d_m * Q.col(3);
    cp = cm.head<3>();
    gam = -cm(3);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(P);
    sig = es.eigenvalues();  // ascending
    U = es.eigenvectors();
    h = U.transpose() * q;
    g = U.transpose() * cp;
    scale = std::max({std::abs(sig(2)), std::abs(rho), h.norm(), 1e-300});
  }

  // S, N, F and their derivatives at λ (pd: λ inside the interval where Q' − λJ ≻ 0).
  SecularEval eval(double lam) const {
    SecularEval ev;
    if (!(lam < sig(0))) return ev;
    Eigen::Vector3d a;
    for (int k = 0; k < 3; ++k) a(k) = 1.0 / (sig(k) - lam);
    ev.S = rho + lam;
    ev.Sp = 1.0;
    double Np = 0.0;
    ev.N = gam;
    for (int k = 0; k < 3; ++k) {
      ev.S -= h(k) * h(k) * a(k);
      ev.Sp -= h(k) * h(k) * a(k) * a(k);
      ev.N -= h(k) * g(k) * a(k);
      Np -= h(k) * g(k) * a(k) * a(k);
    }
    if (!(ev.S > 0.0)) return ev;
    ev.pd = true;
    // ỹ = S·y has no pole where S vanishes; F = log|ỹ|² − log N² has the sign of |y|² − r².
    double Y = 0.0, Yp = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double yt = (g(k) * ev.S - h(k) * ev.N) * a(k);
      const double ytp = (g(k) * ev.Sp - h(k) * Np) * a(k) + (g(k) * ev.S - h(k) * ev.N) * a(k) * a(k);
      Y += yt * yt;
      Yp += 2.0 * yt * ytp;
    }
    const double R = ev.N * ev.N;
    ev.F = std::log(Y) - std::log(R);
    ev.Fp = Yp / Y - 2.0 * Np / ev.N;
    ev.r = ev.N / ev.S;
    for (int k = 0; k < 3; ++k) ev.y(k) = (g(k) - h(k) * ev.r) * a(k);
    return ev;
  }
};

struct RootSearch {
  double lam = 0, lo = 0, hi = 0;
  bool converged = false, any_pd = false;
  double last_pd_F = 0.0;
  SecularEval best;
};

// Newton on F, safeguarded by the bracket (lo, hi).
RootSearch findRoot(const SecularProblem& sp) {
  const double scale = sp.scale;
  RootSearch rs;
  double& lo = rs.lo;
  double& hi = rs.hi;
  double& lam = rs.lam;
  lo = -sp.rho;
  hi = sp.sig(0);
  if (!(lo < hi)) lo = hi - scale;  // an empty interval is caught below (no PD point)
  lam = (lo < 0.0 && 0.0 < hi) ? 0.0 : 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const SecularEval ev = sp.eval(lam);
    double next;
    if (!ev.pd) {
      if (lam >= sp.sig(0) || ev.Sp < 0.0) hi = lam; else lo = lam;
      next = 0.5 * (lo + hi);
    } else {
      rs.any_pd = true;
      rs.best = ev;
      rs.last_pd_F = ev.F;
      if (std::isnan(ev.F)) {  // ỹ = 0 and N = 0: s' = 0 satisfies the constraint
        rs.converged = true;
        break;
      }
      if (ev.F < 0.0) lo = lam; else hi = lam;
      if (std::abs(ev.F) < 1e-14) { rs.converged = true; break; }
      next = lam - ev.F / ev.Fp;
      if (!std::isfinite(next) || !(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (std::abs(next - lam) <= 1e-15 * std::max(scale, std::abs(lam)) && std::isfinite(ev.F) &&
          std::abs(ev.F) < 1e-8) {
        rs.converged = true;
        break;
      }
    }
    if (hi - lo <= 4e-16 * std::max(scale, std::abs(lam))) break;
    lam = next;
  }
  return rs;
}

// Hard case: the root is on the boundary of the PSD interval. Minimiser = particular solution of
// the singular KKT system + τ·(null vector), τ from the constraint; the two roots are mirror
// images. false: an indefinite pencil (no PSD multiplier at all).
bool solveHardCase(const Eigen::Matrix4d& Q, const Eigen::Vector4d& c, double e, double d_m, const SecularProblem& sp,
                   const RootSearch& rs, Eigen::Vector4d* s, RangeQcqpSolution* out) {
  const double scale = sp.scale;
  const double lam_end = (!rs.any_pd || rs.last_pd_F < 0.0) ? rs.hi : rs.lo;
  Eigen::Matrix4d Qp;
  Qp << sp.P, sp.q, sp.q.transpose(), sp.rho;
  Eigen::Vector4d cpv;
  cpv << sp.cp, sp.gam;
  const Eigen::Vector4d Jd(1, 1, 1, -1);
  const Eigen::Matrix4d M = Qp - lam_end * Jd.asDiagonal().toDenseMatrix();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es4(M);
  const Eigen::Vector4d ev = es4.eigenvalues();
  const Eigen::Matrix4d V = es4.eigenvectors();
  if (ev(0) < -1e-9 * scale && !rs.any_pd) return false;
  int k0 = 0;
  for (int k = 1; k < 4; ++k)
    if (std::abs(ev(k)) < std::abs(ev(k0))) k0 = k;
  Eigen::Vector4d s0 = Eigen::Vector4d::Zero();
  const double tol = 1e-10 * std::max(scale, std::abs(ev(3)));
  for (int k = 0; k < 4; ++k)
    if (k != k0 && std::abs(ev(k)) > tol) s0 += (V.col(k).dot(cpv) / ev(k)) * V.col(k);
  const Eigen::Vector4d v = V.col(k0);
  const double A = v.head<3>().squaredNorm() - v(3) * v(3);
  const double B = v.head<3>().dot(s0.head<3>()) - v(3) * s0(3);
  const double C = s0.head<3>().squaredNorm() - s0(3) * s0(3);
  double t1, t2;
  if (std::abs(A) < 1e-12) {
    t1 = t2 = (std::abs(B) > 0.0) ? -C / (2.0 * B) : 0.0;
  } else {
    const double disc = B * B - A * C;
    const double sq = disc > 0.0 ? std::sqrt(disc) : 0.0;
    t1 = (-B + sq) / A;
    t2 = (-B - sq) / A;
  }
  const Eigen::Vector4d s1 = s0 + t1 * v, s2 = s0 + t2 * v;
  auto costOf = [&](const Eigen::Vector4d& sp4) {
    return rangeQuadraticCost(Q, c, e, sp4.head<3>(), d_m - sp4(3));
  };
  const bool first = costOf(s1) <= costOf(s2);
  *s = first ? s1 : s2;
  out->mirror_p_m = (first ? s2 : s1).head<3>();
  out->hard_case = true;
  out->lambda = lam_end;
  return true;
}

}  // namespace

RangeQcqpSolution solveRangeQcqp(const Eigen::Matrix4d& Q, const Eigen::Vector4d& c, double e,
                                 double d_m) {
  RangeQcqpSolution out;
  if (!Q.allFinite() || !c.allFinite() || !std::isfinite(e) || !std::isfinite(d_m)) return out;
  const SecularProblem sp(Q, c, d_m);
  const RootSearch rs = findRoot(sp);
  Eigen::Vector4d s;  // (p, r) in the original (unrotated) p coordinates
  if (rs.converged) {
    s << sp.U * rs.best.y, rs.best.r;
    out.lambda = rs.lam;
  } else if (!solveHardCase(Q, c, e, d_m, sp, rs, &s, &out)) {
    return out;
  }
  if (!s.allFinite()) return out;
  out.p_m = s.head<3>();
  out.w_m = d_m - s(3);
  out.cost = rangeQuadraticCost(Q, c, e, out.p_m, out.w_m);
  if (!out.hard_case) out.mirror_p_m = out.p_m;
  out.ok = std::isfinite(out.cost);
  return out;
}

}  // namespace glint::estimator
