#include "estimator/joint_refiner.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <limits>

#include "estimator/block_cholesky.hpp"
#include "geometry/rotation.hpp"

namespace glint::estimator {
namespace {

struct Frames {  // per agent: position at t_N, R_z(ψ), dR_z/dψ, bias (observer: 0, I, 0, 0)
  std::vector<Eigen::Vector3d> p, b;
  std::vector<Eigen::Matrix3d> R, dR;
};

constexpr int kBlock = 6;  // (x, y, z, ψ, b_x, b_y) per neighbour

Frames frames(const std::vector<JointAgentState>& states) {
  Frames f;
  const size_t n = states.size() + 1;
  f.p.assign(n, Eigen::Vector3d::Zero());
  f.b.assign(n, Eigen::Vector3d::Zero());
  f.R.assign(n, Eigen::Matrix3d::Identity());
  f.dR.assign(n, Eigen::Matrix3d::Zero());
  for (size_t a = 1; a < n; ++a) {
    f.p[a] = states[a - 1].p_m;
    f.b[a] << states[a - 1].bias_mps, 0.0;
    f.R[a] = geometry::yawRotation(states[a - 1].yaw_rad);
    f.dR[a] = geometry::yawRotationDerivative(states[a - 1].yaw_rad);
  }
  return f;
}

// p_a(t_k) − p_b(t_k), L_0.
Eigen::Vector3d delta(const Frames& f, const JointRange& r) {
  return f.p[r.a] - f.R[r.a] * (r.disp_a_m - f.b[r.a] * r.dt_s) - f.p[r.b] + f.R[r.b] * (r.disp_b_m - f.b[r.b] * r.dt_s);
}

// Cauchy: ρ(s) = c²/2·log(1 + s/c²) of the squared normalised residual s; IRLS weight ρ'(s).
double cauchy(double s, double c2) { return 0.5 * c2 * std::log1p(s / c2); }
double cauchyWeight(double s, double c2) { return 1.0 / (1.0 + s / c2); }

}  // namespace

double JointRefiner::observerPairCost(const std::vector<JointRange>& ranges,
                                      const std::vector<JointAgentState>& states, int with) const {
  const Frames f = frames(states);
  const double c2 = params_.robust_k_sigma * params_.robust_k_sigma;
  double total = 0.0;
  for (const auto& r : ranges) {
    if (!((r.a == 0 && r.b == with) || (r.b == 0 && r.a == with))) continue;
    const double e = (delta(f, r).norm() - r.range_m) / params_.range_sigma_m;
    total += r.weight * cauchy(e * e, c2);
  }
  return total;
}

bool anchoredStart(const std::vector<JointRange>& ranges, const std::vector<JointAgentState>& states,
                   const std::vector<bool>& known, int agent, double z_m, const AnchoredStartParams& params,
                   JointAgentState* start, double* cost) {
  // Per range with a known agent: that agent's position at the range's time (L_0), the
  // neighbour's displacement to t_N (its frame), the range, the weight.
  struct Row {
    Eigen::Vector3d q, d;
    double range, weight;
  };
  const Frames f = frames(states);
  std::vector<Row> rows;
  std::vector<int> anchors;
  for (const auto& r : ranges) {
    const bool a_is = r.a == agent, b_is = r.b == agent;
    if (a_is == b_is) continue;
    const int other = a_is ? r.b : r.a;
    if (other < 0 || other >= static_cast<int>(known.size()) || !known[other]) continue;
    const Eigen::Vector3d& disp_other = a_is ? r.disp_b_m : r.disp_a_m;
    const Eigen::Vector3d q = f.p[other] - f.R[other] * (disp_other - f.b[other] * r.dt_s);
    rows.push_back(Row{q, a_is ? r.disp_a_m : r.disp_b_m, r.range_m, r.weight});
    if (std::find(anchors.begin(), anchors.end(), other) == anchors.end()) anchors.push_back(other);
  }
  if (static_cast<int>(rows.size()) < params.min_ranges || anchors.size() < 2) return false;
  // At most max_rows of them (every k-th): a start needs no more, and the search costs per row.
  if (params.max_rows > 0 && static_cast<int>(rows.size()) > params.max_rows) {
    const size_t k = (rows.size() + params.max_rows - 1) / params.max_rows;
    size_t out = 0;
    for (size_t i = 0; i < rows.size(); i += k) rows[out++] = rows[i];
    rows.resize(out);
  }
  const double inv_s = 1.0 / params.range_sigma_m, c2 = params.robust_k_sigma * params.robust_k_sigma;
  std::vector<Eigen::Vector3d> c(rows.size());
  // The robust cost at the best position for one heading (Gauss–Newton in x, y; the log only at
  // the end).
  const auto at_heading = [&](double yaw, Eigen::Vector2d* p_out) {
    const Eigen::Matrix3d R = geometry::yawRotation(yaw);
    // p(t_k) = p − R·d_k must lie at range_k from q_k: p at range_k from c_k = q_k + R·d_k.
    for (size_t k = 0; k < rows.size(); ++k) c[k] = rows[k].q + R * rows[k].d;
    // Linear start (differences of the squared range equations, x and y; z given).
    Eigen::Vector2d mean_c = Eigen::Vector2d::Zero();
    double mean_rhs = 0.0, wsum = 0.0;
    for (size_t k = 0; k < rows.size(); ++k) {
      const double dz = z_m - c[k].z();
      mean_c += rows[k].weight * c[k].head<2>();
      mean_rhs += rows[k].weight * (rows[k].range * rows[k].range - dz * dz - c[k].head<2>().squaredNorm());
      wsum += rows[k].weight;
    }
    mean_c /= wsum;
    mean_rhs /= wsum;
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (size_t k = 0; k < rows.size(); ++k) {
      const double dz = z_m - c[k].z();
      const Eigen::Vector2d row = -2.0 * (c[k].head<2>() - mean_c);
      const double rhs = rows[k].range * rows[k].range - dz * dz - c[k].head<2>().squaredNorm() - mean_rhs;
      A += rows[k].weight * row * row.transpose();
      b += rows[k].weight * row * rhs;
    }
    Eigen::Vector2d p = mean_c;
    if (A.determinant() > 1e-9 * (1.0 + A.squaredNorm())) p = A.ldlt().solve(b);
    if (!p.allFinite()) p = mean_c;
    for (int it = 0; it < params.iterations; ++it) {
      Eigen::Matrix2d H = Eigen::Matrix2d::Identity() * 1e-6;
      Eigen::Vector2d grad = Eigen::Vector2d::Zero();
      for (size_t k = 0; k < rows.size(); ++k) {
        const Eigen::Vector3d v(p.x() - c[k].x(), p.y() - c[k].y(), z_m - c[k].z());
        const double n = v.norm();
        if (n < 1e-6) continue;
        const double e = (n - rows[k].range) * inv_s;
        const Eigen::Vector2d j = v.head<2>() * (inv_s / n);
        const double w = rows[k].weight / (1.0 + e * e / c2);
        H += w * j * j.transpose();
        grad += w * e * j;
      }
      p -= H.ldlt().solve(grad);
    }
    double total = 0.0;
    for (size_t k = 0; k < rows.size(); ++k) {
      const double e = (Eigen::Vector3d(p.x() - c[k].x(), p.y() - c[k].y(), z_m - c[k].z()).norm() - rows[k].range) * inv_s;
      total += rows[k].weight * 0.5 * c2 * std::log1p(e * e / c2);
    }
    *p_out = p;
    return std::isfinite(total) ? total : std::numeric_limits<double>::infinity();
  };
  // The grid, then halved steps around its best (the solve refines the rest).
  double best = std::numeric_limits<double>::infinity(), best_yaw = 0.0;
  Eigen::Vector2d best_p = Eigen::Vector2d::Zero(), p;
  const int grid = std::max(4, params.heading_grid);
  for (int g = 0; g < grid; ++g) {
    const double yaw = 2 * geometry::kPi * g / grid;
    const double cost_g = at_heading(yaw, &p);
    if (cost_g < best) best = cost_g, best_yaw = yaw, best_p = p;
  }
  for (double step = geometry::kPi / grid; step > 0.3 * geometry::kPi / 180.0; step *= 0.5) {
    const double centre = best_yaw;
    for (const double yaw : {centre - step, centre + step}) {
      const double cost_y = at_heading(yaw, &p);
      if (cost_y < best) best = cost_y, best_yaw = yaw, best_p = p;
    }
  }
  start->p_m = Eigen::Vector3d(best_p.x(), best_p.y(), z_m);
  start->yaw_rad = std::remainder(best_yaw, 2 * geometry::kPi);
  start->bias_mps.setZero();
  if (cost != nullptr) *cost = best;
  return std::isfinite(best);
}

namespace {

using SpMat = Eigen::SparseMatrix<double>;

// The normal equations' block pattern (lower triangle, compressed columns): the diagonal block of
// every neighbour and one block per pair of neighbours ranged together (the observer's ranges
// fall on a diagonal block). A swarm whose neighbour–neighbour ranges follow a ranging schedule
// (formation neighbours) gives a sparse system: the solve scales with the pairs used, not with
// the square of the swarm. Each block's place in the value array is found once, so every
// linearisation writes its values in place.
class BlockPattern {
 public:
  BlockPattern(int m, const std::vector<JointRange>& ranges) : m_(m), n_(kBlock * m), offdiag_slot_((m + 1) * (m + 1), -1) {
    std::vector<Eigen::Triplet<double>> t;
    for (int a = 0; a < m; ++a)
      for (int k = 0; k < kBlock; ++k)
        for (int i = k; i < kBlock; ++i) t.emplace_back(kBlock * a + i, kBlock * a + k, 0.0);
    for (const auto& r : ranges) {
      if (r.a == 0 || r.b == 0 || r.a == r.b) continue;
      const int hi = std::max(r.a, r.b), lo = std::min(r.a, r.b);
      int& slot = offdiag_slot_[hi * (m + 1) + lo];
      if (slot >= 0) continue;
      slot = static_cast<int>(offdiag_.size());
      offdiag_.emplace_back(hi, lo);
      for (int k = 0; k < kBlock; ++k)
        for (int i = 0; i < kBlock; ++i) t.emplace_back(kBlock * (hi - 1) + i, kBlock * (lo - 1) + k, 0.0);
    }
    H_.resize(n_, n_);
    H_.setFromTriplets(t.begin(), t.end());
    H_.makeCompressed();
    // Where each block column starts: diagonal (a, column k) at row kBlock·a + k; off-diagonal
    // (hi, lo, column k) at row kBlock·(hi − 1).
    diag_at_.resize(n_);
    offdiag_at_.resize(offdiag_.size() * kBlock);
    for (int c = 0; c < n_; ++c) diag_at_[c] = find(c, c);
    for (size_t s = 0; s < offdiag_.size(); ++s)
      for (int k = 0; k < kBlock; ++k)
        offdiag_at_[s * kBlock + k] = find(kBlock * (offdiag_[s].first - 1), kBlock * (offdiag_[s].second - 1) + k);
  }

  int size() const { return n_; }
  int blocks() const { return m_; }
  // The off-diagonal blocks present, as neighbour pairs (0-based).
  std::vector<std::pair<int, int>> offdiagonalBlocks() const {
    std::vector<std::pair<int, int>> out;
    for (const auto& [hi, lo] : offdiag_) out.emplace_back(hi - 1, lo - 1);
    return out;
  }
  SpMat& matrix() { return H_; }
  const SpMat& matrix() const { return H_; }
  void setZero() { std::fill(H_.valuePtr(), H_.valuePtr() + H_.nonZeros(), 0.0); }
  double& diag(int k) { return H_.valuePtr()[diag_at_[k]]; }
  double diagValue(int k) const { return H_.valuePtr()[diag_at_[k]]; }
  int diagIndex(int k) const { return diag_at_[k]; }
  // Lower triangle of a neighbour's diagonal block (index a ≥ 1).
  template <typename B>
  void addDiagonal(int a, const B& block) {
    double* v = H_.valuePtr();
    for (int k = 0; k < kBlock; ++k) {
      const int at = diag_at_[kBlock * (a - 1) + k];
      for (int i = k; i < kBlock; ++i) v[at + i - k] += block(i, k);
    }
  }
  // The block of rows a, columns b (a ≠ b, both ≥ 1): d²/(dx_a dx_b).
  template <typename B>
  void addOffDiagonal(int a, int b, const B& block) {
    const int hi = std::max(a, b), lo = std::min(a, b);
    const int slot = offdiag_slot_[hi * (m_ + 1) + lo];
    double* v = H_.valuePtr();
    for (int k = 0; k < kBlock; ++k) {
      const int at = offdiag_at_[slot * kBlock + k];
      for (int i = 0; i < kBlock; ++i) v[at + i] += a > b ? block(i, k) : block(k, i);
    }
  }

 private:
  int find(int row, int col) const {
    const int* rows = H_.innerIndexPtr();
    const int begin = H_.outerIndexPtr()[col], end = H_.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(rows + begin, rows + end, row) - rows);
  }
  int m_, n_;
  SpMat H_;
  std::vector<int> offdiag_slot_;
  std::vector<std::pair<int, int>> offdiag_;
  std::vector<int> diag_at_, offdiag_at_;
};

// Normal equations JᵀWJ, Jᵀ W e at a state (IRLS weights for the Cauchy loss) and the cost there,
// in one pass over the data: a trial step's cost comes with its linearisation. The cost is summed
// in one running total, ranges, then heights, then the bias prior.
class NormalEquations {
 public:
  NormalEquations(const JointRefinerParams& params, const std::vector<JointRange>& ranges,
                  const std::vector<JointHeight>& heights, const std::vector<JointHeadingPrior>& priors, int m)
      : params_(params),
        ranges_(ranges),
        heights_(heights),
        priors_(priors),
        m_(m),
        with_bias_(params.bias_sigma_mps > 0),
        c2_(params.robust_k_sigma * params.robust_k_sigma),
        inv_sd_(1.0 / params.range_sigma_m),
        inv_sh_(1.0 / params.height_sigma_m),
        acc_slot_((m + 1) * (m + 1), -1) {
    // One accumulator per pair of agents ranged together (not per possible pair).
    for (const auto& r : ranges_) {
      int& slot = acc_slot_[r.a * (m + 1) + r.b];
      if (slot >= 0) continue;
      slot = static_cast<int>(acc_.size());
      acc_.push_back(PairAcc{});
      acc_pair_.emplace_back(r.a, r.b);
    }
  }

  double linearise(const std::vector<JointAgentState>& s, BlockPattern& Hs, Eigen::VectorXd& gs) {
    const Frames f = frames(s);
    Hs.setZero();
    gs.setZero();
    double total = 0.0;
    addRanges(f, &total);
    scatterPairBlocks(Hs, gs);
    addHeights(f, Hs, gs, &total);
    addBiasPrior(s, Hs, gs, &total);
    addHeadingPriors(s, Hs, gs, &total);
    return total;
  }

 private:
  // The ranges, per pair of agents: a range's Jacobian has 9 distinct entries (b's position part is
  // the negative of a's), so a pair accumulates the 45 products of those 9 (the 6 of the
  // neighbour for an observer pair), not the 78 of a 12×12 block; scattered into H once below.
  void addRanges(const Frames& f, double* total) {
    const int m = m_;
    // Planar rotations written out: R_z(ψ)·v and dR_z/dψ·v = (−(Rv)_y, (Rv)_x, 0) share one product.
    cos_yaw_.assign(m + 1, 1.0);
    sin_yaw_.assign(m + 1, 0.0);
    for (int a = 1; a <= m; ++a) {
      cos_yaw_[a] = f.R[a](0, 0);
      sin_yaw_[a] = f.R[a](1, 0);
    }
    double v[9];
    for (const auto& r : ranges_) {
      const double ca = cos_yaw_[r.a], sa = sin_yaw_[r.a], cb = cos_yaw_[r.b], sb = sin_yaw_[r.b];
      const double dax = r.disp_a_m.x() - f.b[r.a].x() * r.dt_s, day = r.disp_a_m.y() - f.b[r.a].y() * r.dt_s;
      const double dbx = r.disp_b_m.x() - f.b[r.b].x() * r.dt_s, dby = r.disp_b_m.y() - f.b[r.b].y() * r.dt_s;
      const double qax = ca * dax - sa * day, qay = sa * dax + ca * day;  // R_a·D_a, L_0
      const double qbx = cb * dbx - sb * dby, qby = sb * dbx + cb * dby;
      const double dx = f.p[r.a].x() - qax - f.p[r.b].x() + qbx;
      const double dy = f.p[r.a].y() - qay - f.p[r.b].y() + qby;
      const double dz = f.p[r.a].z() - r.disp_a_m.z() - f.p[r.b].z() + r.disp_b_m.z();
      const double norm = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double e = (norm - r.range_m) * inv_sd_;
      *total += r.weight * cauchy(e * e, c2_);
      if (norm < 1e-6) continue;  // direction undefined: no information
      const double k = inv_sd_ / norm;
      const double ux = dx * k, uy = dy * k, uz = dz * k;  // unit direction / σ
      const double w = r.weight * cauchyWeight(e * e, c2_);
      // d e/d p_a = uᵀ/σ, d e/d ψ_a = −uᵀ R'_a D_a/σ, d e/d b_a = uᵀ R_a Δt/σ; b's end with the
      // opposite sign: J_a = v[0..5], J_b = (−v[0..2], v[6..8]).
      v[0] = ux;
      v[1] = uy;
      v[2] = uz;
      v[3] = ux * qay - uy * qax;
      v[4] = with_bias_ ? (ca * ux + sa * uy) * r.dt_s : 0.0;
      v[5] = with_bias_ ? (ca * uy - sa * ux) * r.dt_s : 0.0;
      v[6] = uy * qbx - ux * qby;
      v[7] = with_bias_ ? -(cb * ux + sb * uy) * r.dt_s : 0.0;
      v[8] = with_bias_ ? -(cb * uy - sb * ux) * r.dt_s : 0.0;
      PairAcc& acc = acc_[acc_slot_[r.a * (m + 1) + r.b]];
      const double we = w * e;
      if (r.a > 0 && r.b > 0) {
        for (int i = 0; i < 9; ++i) acc.g[i] += we * v[i];
        double* h = acc.h;
        for (int c = 0; c < 9; ++c) {
          const double wc = w * v[c];
          for (int i = c; i < 9; ++i) *h++ += wc * v[i];
        }
      } else {  // observer pair: the neighbour's 6 entries only
        const double j[6] = {r.a > 0 ? v[0] : -v[0], r.a > 0 ? v[1] : -v[1], r.a > 0 ? v[2] : -v[2],
                             r.a > 0 ? v[3] : v[6],  r.a > 0 ? v[4] : v[7],  r.a > 0 ? v[5] : v[8]};
        for (int i = 0; i < 6; ++i) acc.g[i] += we * j[i];
        double* h = acc.h;
        for (int c = 0; c < 6; ++c) {
          const double wc = w * j[c];
          for (int i = c; i < 6; ++i) *h++ += wc * j[i];
        }
      }
    }
  }

  // The per-pair sums expanded into Hs and gs (and cleared for the next pass).
  void scatterPairBlocks(BlockPattern& Hs, Eigen::VectorXd& gs) {
    // J_a = v[0..5]; J_b = sign · v[idx_b].
    static constexpr int idx_b[kBlock] = {0, 1, 2, 6, 7, 8};
    static constexpr double sign_b[kBlock] = {-1, -1, -1, 1, 1, 1};
    for (size_t slot = 0; slot < acc_.size(); ++slot) {
      PairAcc& acc = acc_[slot];
      const auto [a, b] = acc_pair_[slot];
      const double* h = acc.h;
      if (a > 0 && b > 0) {
        const auto S = [h](int i, int k) { return h[packed<9>(i, k)]; };
        Hs.addDiagonal(a, [&](int i, int k) { return S(i, k); });
        Hs.addDiagonal(b, [&](int i, int k) { return sign_b[i] * sign_b[k] * S(idx_b[i], idx_b[k]); });
        if (a != b) Hs.addOffDiagonal(b, a, [&](int i, int k) { return sign_b[i] * S(idx_b[i], k); });
        for (int i = 0; i < kBlock; ++i) {
          gs(kBlock * (a - 1) + i) += acc.g[i];
          gs(kBlock * (b - 1) + i) += sign_b[i] * acc.g[idx_b[i]];
        }
      } else {
        const int n = a > 0 ? a : b;
        Hs.addDiagonal(n, [h](int i, int k) { return h[packed<kBlock>(i, k)]; });
        for (int i = 0; i < kBlock; ++i) gs(kBlock * (n - 1) + i) += acc.g[i];
      }
      acc = PairAcc{};
    }
  }

  // Index of entry (i, k) of a symmetric N×N matrix in its packed lower triangle (column by column).
  template <int N>
  static constexpr int packed(int i, int k) {
    const int hi = i > k ? i : k, lo = i > k ? k : i;
    return lo * N - lo * (lo - 1) / 2 + (hi - lo);
  }

  void addHeights(const Frames& f, BlockPattern& Hs, Eigen::VectorXd& gs, double* total) const {
    for (const auto& h : heights_) {
      const double e = (h.dz_m - (f.p[h.a].z() - h.disp_a_z_m + h.disp_0_z_m)) * inv_sh_;
      const int z = kBlock * (h.a - 1) + 2;  // d e/d z_a = −1/σ_h
      gs(z) += h.weight * e * -inv_sh_;
      Hs.diag(z) += h.weight * inv_sh_ * inv_sh_;
      *total += h.weight * 0.5 * e * e;
    }
  }

  void addBiasPrior(const std::vector<JointAgentState>& s, BlockPattern& Hs, Eigen::VectorXd& gs,
                    double* total) const {
    for (int a = 0; a < m_; ++a) {
      for (int k = 4; k < 6; ++k) {
        const int j = kBlock * a + k;
        if (with_bias_) {  // prior b ~ N(0, σ_b²)
          const double inv_sb2 = 1.0 / (params_.bias_sigma_mps * params_.bias_sigma_mps);
          Hs.diag(j) += inv_sb2;
          gs(j) += inv_sb2 * s[a].bias_mps(k - 4);
          *total += 0.5 * inv_sb2 * s[a].bias_mps(k - 4) * s[a].bias_mps(k - 4);
        } else {
          Hs.diag(j) = 1.0;  // fixed at zero: the step is 0
        }
      }
    }
  }

  void addHeadingPriors(const std::vector<JointAgentState>& s, BlockPattern& Hs, Eigen::VectorXd& gs,
                        double* total) const {
    for (size_t a = 0; a < priors_.size() && a < s.size(); ++a) {
      const double info = priors_[a].info_per_rad2;
      if (!(info > 0)) continue;
      const double e = std::remainder(s[a].yaw_rad - priors_[a].yaw_rad, 2 * M_PI);
      const int j = kBlock * static_cast<int>(a) + 3;
      Hs.diag(j) += info;
      gs(j) += info * e;
      *total += 0.5 * info * e * e;
    }
  }

  const JointRefinerParams& params_;
  const std::vector<JointRange>& ranges_;
  const std::vector<JointHeight>& heights_;
  const std::vector<JointHeadingPrior>& priors_;
  const int m_;
  const bool with_bias_;
  const double c2_, inv_sd_, inv_sh_;
  // Per pair of agents: the packed lower triangle of Σ w·v·vᵀ (9×9, or 6×6 for an observer
  // pair) and Σ w·e·v.
  struct PairAcc {
    double h[45] = {};
    double g[9] = {};
  };
  std::vector<int> acc_slot_;  // (a, b) → accumulator, −1 none
  std::vector<PairAcc> acc_;
  std::vector<double> cos_yaw_, sin_yaw_;
  std::vector<std::pair<int, int>> acc_pair_;
};

// The factorisation of the damped normal equations (positive definite: the damping and the bias
// prior see to it) by 6×6 blocks (estimator/block_cholesky.hpp), one ordering per solve: faster
// than a dense Cholesky and than Eigen's SimplicialLDLT at every swarm size measured (docs/scale.md).
class Factorisation {
 public:
  explicit Factorisation(const BlockPattern& pattern) : blocks_(pattern.blocks(), pattern.offdiagonalBlocks()) {}
  // False when the matrix could not be factorised (then solve() gives NaN).
  bool factorize(const SpMat& A) { return blocks_.factorize(A); }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const { return blocks_.solve(b); }
  // Marginal covariances (4×4: x, y, z, ψ) of every neighbour: the diagonal blocks of H⁻¹.
  std::vector<Eigen::Matrix4d> marginals(int) const { return blocks_.marginals(); }

 private:
  BlockCholesky blocks_;
};

}  // namespace

JointResult JointRefiner::solve(const std::vector<JointRange>& ranges, const std::vector<JointHeight>& heights,
                                std::vector<JointAgentState>* states,
                                const std::vector<JointHeadingPrior>& priors) const {
  JointResult result;
  const int m = static_cast<int>(states->size());
  const int n = kBlock * m;
  BlockPattern H(m, ranges);
  BlockPattern H_trial = H;  // the same pattern: built once
  SpMat A = H.matrix();
  Factorisation factors(H);
  Eigen::VectorXd g(n), g_trial(n);
  double lambda = params_.initial_damping;
  NormalEquations equations(params_, ranges, heights, priors, m);

  double current = equations.linearise(*states, H, g);
  for (int it = 0; it < params_.max_iterations; ++it) {
    result.iterations = it + 1;
    bool accepted = false;
    for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
      std::copy(H.matrix().valuePtr(), H.matrix().valuePtr() + H.matrix().nonZeros(), A.valuePtr());
      for (int k = 0; k < n; ++k) A.valuePtr()[H.diagIndex(k)] += lambda * std::max(H.diagValue(k), 1e-6);
      factors.factorize(A);
      const Eigen::VectorXd step = factors.solve(-g);
      if (!step.allFinite()) {
        lambda *= 10;
        continue;
      }
      std::vector<JointAgentState> trial = *states;
      for (int a = 0; a < m; ++a) {
        trial[a].p_m += step.segment<3>(kBlock * a);
        trial[a].yaw_rad += step(kBlock * a + 3);
        trial[a].bias_mps += step.segment<2>(kBlock * a + 4);
      }
      const double c = equations.linearise(trial, H_trial, g_trial);
      if (c <= current) {
        *states = trial;
        std::swap(H, H_trial);
        g.swap(g_trial);
        const double decrease = current - c;
        current = c;
        lambda = std::max(lambda * 0.3, 1e-7);
        accepted = true;
        result.last_step = step.cwiseAbs().maxCoeff();
        // Small step, or a cost that barely moves (flat directions in hold take small steps).
        if (step.cwiseAbs().maxCoeff() < params_.converged_step || decrease < params_.converged_cost_decrease * (1.0 + c))
          result.converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!accepted) {  // no descent at any damping: at a minimum to numerical precision
      result.converged = true;
      break;
    }
    if (result.converged) break;
  }
  for (auto& s : *states) s.yaw_rad = std::remainder(s.yaw_rad, 2 * M_PI);
  result.cost = current;
  // Covariance (JᵀWJ)⁻¹ at the solution (H is its linearisation), σ-normalised residuals: m², rad².
  if (params_.covariance) {
    factors.factorize(H.matrix());
    result.cov = factors.marginals(m);
  }
  return result;
}

}  // namespace glint::estimator
