// Cholesky factorisation of the joint refinement's normal equations by 6×6 blocks (one block row
// per neighbour: x, y, z, ψ, b_x, b_y), for JointRefiner. The matrix is block sparse: a diagonal
// block per neighbour and one per pair of neighbours ranged together. Its block structure is
// ordered once per solve (approximate minimum degree on the m×m block graph), its fill found
// once, and every factorisation of the solve (one per Levenberg–Marquardt attempt) works on
// fixed-size 6×6 blocks: with twenty aircraft nearly every block is filled, with forty about half.
// Neither Eigen's scalar SimplicialLDLT (index bookkeeping per entry) nor its dense Cholesky
// (arithmetic on the empty blocks) knows the blocks; the supernodal factorisations that would
// (CHOLMOD's) are GPL.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <utility>
#include <vector>

namespace glint::estimator {

class BlockCholesky {
 public:
  static constexpr int kBlock = 6;
  using Block = Eigen::Matrix<double, kBlock, kBlock>;

  // m block rows; the off-diagonal blocks present (pairs of block indices, either order).
  BlockCholesky(int m, const std::vector<std::pair<int, int>>& offdiag);

  // Factorises A (kBlock·m square, compressed; its lower triangle is read, entries outside the
  // block pattern are ignored). False when A is not positive definite (then solve() and
  // marginals() give NaN). Where A's entries go is worked out again only when its sparsity
  // pattern differs from the last one's (one solve factorises the same pattern many times).
  bool factorize(const Eigen::SparseMatrix<double>& A);
  // A⁻¹ b.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  // The top-left 4×4 of each diagonal block of A⁻¹ (block index order).
  std::vector<Eigen::Matrix4d> marginals() const;

 private:
  int m_;
  std::vector<int> perm_;                // block index → position in the elimination order
  std::vector<std::vector<int>> below_;  // per position j: positions i > j with a block (i, j), ascending
  std::vector<int> slot_;                // (i·m + j) → index into blocks_, −1 none (i > j, positions)
  // L's diagonal blocks (lower triangular; A's before factorize ends) by position, then the ones
  // below the diagonal by slot.
  std::vector<Block> store_;
  std::vector<int> dest_;                // A's stored entry k → index into store_'s values, −1 not read
  std::vector<int> mapped_outer_, mapped_inner_;  // the sparsity pattern dest_ was made for
  bool ok_ = false;
  Block& diag(int j) { return store_[j]; }
  const Block& diag(int j) const { return store_[j]; }
  Block& block(int s) { return store_[m_ + s]; }
  const Block& block(int s) const { return store_[m_ + s]; }
  void mapEntries(const Eigen::SparseMatrix<double>& A);
};

}  // namespace glint::estimator
