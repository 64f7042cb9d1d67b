// BlockCholesky (the joint refinement's factorisation by 6×6 blocks) against Eigen's dense LLT on
// random block-sparse positive definite matrices: the solution, the marginal 4×4 blocks of the
// inverse, and a matrix that is not positive definite refused.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <random>
#include <set>

#include "estimator/block_cholesky.hpp"

namespace {

using glint::estimator::BlockCholesky;
constexpr int kB = BlockCholesky::kBlock;

struct Problem {
  Eigen::MatrixXd dense;
  Eigen::SparseMatrix<double> lower;
  std::vector<std::pair<int, int>> offdiag;
};

// m blocks, each pair of blocks present with probability fill: A = JᵀJ + I of a random J whose
// rows each touch one or two blocks (as ranges do).
Problem randomProblem(int m, double fill, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), p(0.0, 1.0);
  const int n = kB * m;
  Problem pr;
  pr.dense = Eigen::MatrixXd::Identity(n, n);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b <= a; ++b) {
      if (b != a && p(rng) > fill) continue;
      if (b != a) pr.offdiag.emplace_back(a, b);
      for (int row = 0; row < 8; ++row) {
        Eigen::VectorXd j = Eigen::VectorXd::Zero(n);
        for (int k = 0; k < kB; ++k) j(kB * a + k) = u(rng);
        if (b != a)
          for (int k = 0; k < kB; ++k) j(kB * b + k) = u(rng);
        pr.dense += j * j.transpose();
      }
    }
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < n; ++c)
    for (int r = c; r < n; ++r)
      if (pr.dense(r, c) != 0.0) t.emplace_back(r, c, pr.dense(r, c));
  pr.lower.resize(n, n);
  pr.lower.setFromTriplets(t.begin(), t.end());
  return pr;
}

TEST(BlockCholesky, SolvesAndMarginalsMatchTheDenseCholesky) {
  for (const auto& [m, fill] : std::vector<std::pair<int, double>>{{1, 0.0}, {4, 1.0}, {19, 1.0}, {39, 0.3}, {39, 0.05}}) {
    const Problem pr = randomProblem(m, fill, 7u + m);
    BlockCholesky chol(m, pr.offdiag);
    ASSERT_TRUE(chol.factorize(pr.lower)) << m;
    const Eigen::LLT<Eigen::MatrixXd> llt(pr.dense);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(kB * m, -3.0, 5.0);
    const Eigen::VectorXd x = chol.solve(b), x_ref = llt.solve(b);
    EXPECT_LT((x - x_ref).norm(), 1e-10 * (1.0 + x_ref.norm())) << m << " " << fill;
    const Eigen::MatrixXd inv = llt.solve(Eigen::MatrixXd::Identity(kB * m, kB * m));
    const std::vector<Eigen::Matrix4d> cov = chol.marginals();
    ASSERT_EQ(static_cast<int>(cov.size()), m);
    for (int a = 0; a < m; ++a) {
      const Eigen::Matrix4d ref = inv.block<4, 4>(kB * a, kB * a);
      EXPECT_LT((cov[a] - ref).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + ref.cwiseAbs().maxCoeff())) << m << " " << a;
    }
  }
}

TEST(BlockCholesky, RefusesAMatrixThatIsNotPositiveDefinite) {
  Problem pr = randomProblem(6, 0.5, 3u);
  // One unknown with a negative pivot: the factorisation must fail and the answers be NaN.
  for (Eigen::SparseMatrix<double>::InnerIterator it(pr.lower, 14); it; ++it)
    if (it.row() == 14) it.valueRef() = -1.0;
  BlockCholesky chol(6, pr.offdiag);
  EXPECT_FALSE(chol.factorize(pr.lower));
  EXPECT_TRUE(chol.solve(Eigen::VectorXd::Ones(kB * 6)).array().isNaN().all());
  EXPECT_TRUE(chol.marginals()[0].array().isNaN().all());
  // The same object factorises a good matrix afterwards.
  const Problem good = randomProblem(6, 0.5, 3u);
  EXPECT_TRUE(chol.factorize(good.lower));
  EXPECT_TRUE(chol.solve(Eigen::VectorXd::Ones(kB * 6)).allFinite());
}

TEST(BlockCholesky, EmptySystem) {
  BlockCholesky chol(0, {});
  EXPECT_TRUE(chol.factorize(Eigen::SparseMatrix<double>(0, 0)));
  EXPECT_EQ(chol.solve(Eigen::VectorXd()).size(), 0);
  EXPECT_TRUE(chol.marginals().empty());
}

}  // namespace
