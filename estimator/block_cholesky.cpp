#include "estimator/block_cholesky.hpp"

#include <Eigen/Cholesky>
#include <Eigen/OrderingMethods>

#include <algorithm>
#include <cmath>

namespace glint::estimator {

BlockCholesky::BlockCholesky(int m, const std::vector<std::pair<int, int>>& offdiag)
    : m_(m), perm_(m), below_(m), slot_(static_cast<size_t>(m) * m, -1) {
  if (m == 0) return;
  // The block graph (both triangles and the diagonal), ordered by approximate minimum degree.
  std::vector<Eigen::Triplet<double>> t;
  for (int a = 0; a < m; ++a) t.emplace_back(a, a, 1.0);
  for (const auto& [a, b] : offdiag) {
    t.emplace_back(a, b, 1.0);
    t.emplace_back(b, a, 1.0);
  }
  Eigen::SparseMatrix<double> graph(m, m);
  graph.setFromTriplets(t.begin(), t.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;
  Eigen::AMDOrdering<int> amd;
  amd(graph, order);  // order.indices()[new position] = block index
  for (int k = 0; k < m; ++k) perm_[order.indices()[k]] = k;
  // Symbolic factorisation: eliminating position j joins every pair of positions below it.
  std::vector<char> present(static_cast<size_t>(m) * m, 0);
  for (const auto& [a, b] : offdiag) {
    const int i = std::max(perm_[a], perm_[b]), j = std::min(perm_[a], perm_[b]);
    if (i != j) present[static_cast<size_t>(i) * m + j] = 1;
  }
  for (int j = 0; j < m; ++j) {
    for (int i = j + 1; i < m; ++i)
      if (present[static_cast<size_t>(i) * m + j]) below_[j].push_back(i);
    for (size_t x = 0; x < below_[j].size(); ++x)
      for (size_t y = 0; y < x; ++y) present[static_cast<size_t>(below_[j][x]) * m + below_[j][y]] = 1;
  }
  int blocks_below = 0;
  for (int j = 0; j < m; ++j)
    for (const int i : below_[j]) {
      slot_[static_cast<size_t>(i) * m + j] = blocks_below++;
    }
  store_.assign(static_cast<size_t>(m + blocks_below), Block::Zero());
}

void BlockCholesky::mapEntries(const Eigen::SparseMatrix<double>& A) {
  // Where each stored entry of A's lower triangle goes, in elimination order (a block above the
  // diagonal there is stored transposed below it); −1: not read (upper triangle, off pattern).
  const int m = m_;
  dest_.assign(static_cast<size_t>(A.nonZeros()), -1);
  for (int c = 0; c < A.outerSize(); ++c) {
    const int jb = c / kBlock, kc = c % kBlock;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) {
      const int r = static_cast<int>(it.row());
      if (r < c) continue;
      const int ib = r / kBlock, kr = r % kBlock;
      const auto at = static_cast<size_t>(&it.value() - A.valuePtr());
      if (ib == jb) {  // the lower triangle of a diagonal block: all its Cholesky reads
        dest_[at] = static_cast<int>(kBlock * kBlock * perm_[jb] + kBlock * kc + kr);
        continue;
      }
      const int pi = perm_[ib], pj = perm_[jb];
      const int s = slot_[static_cast<size_t>(std::max(pi, pj)) * m + std::min(pi, pj)];
      if (s < 0) continue;
      const int offset = pi > pj ? kBlock * kc + kr : kBlock * kr + kc;
      dest_[at] = static_cast<int>(kBlock * kBlock * (m + s) + offset);
    }
  }
  mapped_outer_.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.outerSize() + 1);
  mapped_inner_.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
}

bool BlockCholesky::factorize(const Eigen::SparseMatrix<double>& A) {
  if (!A.isCompressed()) {
    Eigen::SparseMatrix<double> compressed = A;
    compressed.makeCompressed();
    return factorize(compressed);
  }
  const int m = m_;
  const bool same = static_cast<Eigen::Index>(mapped_inner_.size()) == A.nonZeros() &&
                    static_cast<Eigen::Index>(mapped_outer_.size()) == A.outerSize() + 1 &&
                    std::equal(mapped_outer_.begin(), mapped_outer_.end(), A.outerIndexPtr()) &&
                    std::equal(mapped_inner_.begin(), mapped_inner_.end(), A.innerIndexPtr());
  if (!same) mapEntries(A);
  for (auto& b : store_) b.setZero();
  double* to = store_.empty() ? nullptr : store_[0].data();
  const double* from = A.valuePtr();
  for (size_t k = 0; k < dest_.size(); ++k)
    if (dest_[k] >= 0) to[dest_[k]] = from[k];
  // Right-looking: factor the diagonal block, scale the blocks below it, update the rest.
  ok_ = false;
  for (int j = 0; j < m; ++j) {
    Eigen::LLT<Block> llt(diag(j));
    if (llt.info() != Eigen::Success || !llt.matrixLLT().allFinite()) return false;
    diag(j) = llt.matrixL();
    const auto& col = below_[j];
    for (const int i : col) {
      Block& L_ij = block(slot_[static_cast<size_t>(i) * m + j]);
      diag(j).transpose().triangularView<Eigen::Upper>().solveInPlace<Eigen::OnTheRight>(L_ij);  // B L_jj⁻ᵀ
    }
    for (size_t x = 0; x < col.size(); ++x) {
      const Block& L_xj = block(slot_[static_cast<size_t>(col[x]) * m + j]);
      diag(col[x]).noalias() -= L_xj * L_xj.transpose();
      for (size_t y = 0; y < x; ++y)
        block(slot_[static_cast<size_t>(col[x]) * m + col[y]]).noalias() -=
            L_xj * block(slot_[static_cast<size_t>(col[y]) * m + j]).transpose();
    }
  }
  ok_ = true;
  return ok_;
}

Eigen::VectorXd BlockCholesky::solve(const Eigen::VectorXd& b) const {
  using Vec = Eigen::Matrix<double, kBlock, 1>;
  if (!ok_) return Eigen::VectorXd::Constant(b.rows(), NAN);
  const int m = m_;
  std::vector<Vec> y(m);
  for (int a = 0; a < m; ++a) y[perm_[a]] = b.segment<kBlock>(kBlock * a);
  for (int j = 0; j < m; ++j) {  // L y = P b
    diag(j).triangularView<Eigen::Lower>().solveInPlace(y[j]);
    for (const int i : below_[j]) y[i].noalias() -= block(slot_[static_cast<size_t>(i) * m + j]) * y[j];
  }
  for (int j = m - 1; j >= 0; --j) {  // Lᵀ x = y
    for (const int i : below_[j]) y[j].noalias() -= block(slot_[static_cast<size_t>(i) * m + j]).transpose() * y[i];
    diag(j).transpose().triangularView<Eigen::Upper>().solveInPlace(y[j]);
  }
  Eigen::VectorXd x(b.rows());
  for (int a = 0; a < m; ++a) x.segment<kBlock>(kBlock * a) = y[perm_[a]];
  return x;
}

std::vector<Eigen::Matrix4d> BlockCholesky::marginals() const {
  using Cols = Eigen::Matrix<double, kBlock, 4>;
  const int m = m_;
  std::vector<Eigen::Matrix4d> cov(m, Eigen::Matrix4d::Constant(NAN));
  if (!ok_) return cov;
  // A⁻¹ = Pᵀ L⁻ᵀ L⁻¹ P: the block of neighbour a is YᵀY with Y = L⁻¹ P E_a (E_a: its x, y, z, ψ
  // columns), which is zero above a's position: one forward solve from there on.
  std::vector<Cols> r(m);
  std::vector<char> touched(m);
  for (int a = 0; a < m; ++a) {
    const int p = perm_[a];
    std::fill(touched.begin() + p, touched.end(), 0);
    r[p].setZero();
    r[p].topRows<4>().setIdentity();
    touched[p] = 1;
    Eigen::Matrix4d c = Eigen::Matrix4d::Zero();
    for (int j = p; j < m; ++j) {
      if (!touched[j]) continue;
      diag(j).triangularView<Eigen::Lower>().solveInPlace(r[j]);
      c.noalias() += r[j].transpose() * r[j];
      for (const int i : below_[j]) {
        if (!touched[i]) r[i].setZero();
        touched[i] = 1;
        r[i].noalias() -= block(slot_[static_cast<size_t>(i) * m + j]) * r[j];
      }
    }
    cov[a] = c;
  }
  return cov;
}

}  // namespace glint::estimator
