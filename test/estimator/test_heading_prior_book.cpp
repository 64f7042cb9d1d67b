// HeadingPriorBook: the share of the window's heading information that leaves it, taken in at
// the solution, faded by the forgetting time and the heading drift; dropped on a fallback.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/heading_prior_book.hpp"

namespace ge = glint::estimator;

namespace {

struct Solve {
  ge::JointProblem jp;
  ge::JointResult res;
  std::vector<ge::JointAgentState> solution{1};
  std::vector<ge::NeighbourPose> out{1};
  Solve(int64_t t_n, double yaw_rad, double yaw_var_rad2) {
    jp.ids = {4};
    jp.out_index = {{4, 0}};
    jp.t_n = t_n;
    Eigen::Matrix4d cov = Eigen::Matrix4d::Identity();
    cov(3, 3) = yaw_var_rad2;
    res.cov = {cov};
    solution[0].yaw_rad = yaw_rad;
    out[0].id = 4;
    out[0].joint = true;
    out[0].origin = ge::PoseOrigin::kJoint;
  }
};

}  // namespace

TEST(HeadingPriorBook, TakesInWhatLeavesTheWindow) {
  const double tau_s = 30.0, window_s = 15.0, drift = 0.003;
  ge::HeadingPriorBook book(ge::HeadingPriorParams{true, drift}, tau_s);
  EXPECT_EQ(book.priors({4})[0].info_per_rad2, 0.0);
  // The first solve only anchors the prior at its solution, without information.
  Solve first(1000000, 0.5, 0.01);
  book.update(first.jp, first.res, first.solution, first.out, window_s);
  ASSERT_EQ(book.entries().count(4), 1u);
  EXPECT_DOUBLE_EQ(book.priors({4})[0].yaw_rad, 0.5);
  EXPECT_EQ(book.priors({4})[0].info_per_rad2, 0.0);

  // One second later: the share leaving is the edge weight over the sum of the weights, per s.
  const double edge = std::exp(-window_s / tau_s), leave_per_s = edge / (tau_s * (1.0 - edge));
  Solve second(2000000, 0.6, 0.01);
  book.update(second.jp, second.res, second.solution, second.out, window_s);
  const double info_1 = leave_per_s * 100.0;
  EXPECT_NEAR(book.priors({4})[0].info_per_rad2, info_1, 1e-9);
  EXPECT_NEAR(book.priors({4})[0].yaw_rad, 0.6, 1e-12);  // all its information is from this solve
  EXPECT_NEAR(info_1, 5.138, 1e-3);

  // Another second: the old information fades (τ and the drift), the new share adds.
  Solve third(3000000, 0.7, 0.01);
  book.update(third.jp, third.res, third.solution, third.out, window_s);
  double faded = info_1 * std::exp(-1.0 / tau_s);
  faded = 1.0 / (1.0 / faded + drift * drift);
  const double added = leave_per_s * (100.0 - info_1);
  EXPECT_NEAR(book.priors({4})[0].info_per_rad2, faded + added, 1e-9);
  EXPECT_NEAR(book.priors({4})[0].yaw_rad, 0.6 + 0.1 * added / (faded + added), 1e-12);
  EXPECT_EQ(book.entries().at(4).utime, 3000000);

  // Not converged yet: kept as it was. A fallback to pairwise: gone.
  Solve late(4000000, 2.0, 0.01);
  late.out[0].joint = false;
  late.out[0].origin = ge::PoseOrigin::kJointNotConverged;
  book.update(late.jp, late.res, late.solution, late.out, window_s);
  EXPECT_NEAR(book.priors({4})[0].info_per_rad2, faded + added, 1e-9);
  late.out[0].origin = ge::PoseOrigin::kJointCostWorse;
  book.update(late.jp, late.res, late.solution, late.out, window_s);
  EXPECT_EQ(book.entries().count(4), 0u);
}

TEST(HeadingPriorBook, OffOrWithoutCovarianceNothingMoves) {
  ge::HeadingPriorBook off(ge::HeadingPriorParams{false, 0.003}, 30.0);
  off.restore(4, ge::HeadingPriorBook::Entry{ge::JointHeadingPrior{1.0, 50.0}, 1000000});
  EXPECT_EQ(off.priors({4})[0].info_per_rad2, 0.0);  // off: the solve sees no prior
  ge::HeadingPriorBook on(ge::HeadingPriorParams{true, 0.003}, 30.0);
  on.restore(4, ge::HeadingPriorBook::Entry{ge::JointHeadingPrior{1.0, 50.0}, 1000000});
  EXPECT_DOUBLE_EQ(on.priors({4, 5})[0].info_per_rad2, 50.0);
  EXPECT_EQ(on.priors({4, 5})[1].info_per_rad2, 0.0);
  Solve no_cov(2000000, 0.0, 0.01);
  no_cov.res.cov.clear();  // a solve between checks: no covariance, no update
  on.update(no_cov.jp, no_cov.res, no_cov.solution, no_cov.out, 15.0);
  EXPECT_DOUBLE_EQ(on.priors({4})[0].yaw_rad, 1.0);
  EXPECT_EQ(on.entries().at(4).utime, 1000000);
  on.forget(4);
  EXPECT_TRUE(on.entries().empty());
}
