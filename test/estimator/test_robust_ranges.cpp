// NLOS accounting (estimator/robust_ranges.hpp): the counts' text, and the joint model's range
// residual against hand-computed geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "estimator/robust_ranges.hpp"

using namespace glint::estimator;

namespace {

// cos and sin of each state's heading, as the solver passes them.
void trig(const std::vector<JointAgentState>& s, std::vector<double>* c, std::vector<double>* n) {
  c->clear();
  n->clear();
  for (const auto& st : s) {
    c->push_back(std::cos(st.yaw_rad));
    n->push_back(std::sin(st.yaw_rad));
  }
}

JointRange rangeBetween(int a, int b, double range_m) {
  JointRange r;
  r.a = a;
  r.b = b;
  r.range_m = range_m;
  return r;
}

}  // namespace

TEST(RobustRanges, CountsText) {
  RobustRangeCounts c;
  c.joint_ranges = 3400;
  c.joint_downweighted = 12;
  c.pairwise_ranges = 1700;
  c.pairwise_gated = 5;
  EXPECT_EQ(robustCountsText(c), "ranges down-weighted 12/3400 (joint), gated 5/1700 (pairwise)");
  EXPECT_EQ(robustCountsText({}), "ranges down-weighted 0/0 (joint), gated 0/0 (pairwise)");
}

TEST(RobustRanges, ResidualOfAnExactRangeIsZero) {
  std::vector<JointAgentState> s(1);
  s[0].p_m = Eigen::Vector3d(3.0, 4.0, 0.0);
  s[0].yaw_rad = 0.7;
  JointRange r = rangeBetween(1, 0, 5.0);
  std::vector<double> c, n;
  trig(s, &c, &n);
  EXPECT_NEAR(jointRangeResidual(r, s, c, n), 0.0, 1e-15);
  r.range_m = 4.5;  // a range short by 0.5 m
  EXPECT_NEAR(jointRangeResidual(r, s, c, n), 0.5, 1e-15);
}

TEST(RobustRanges, ResidualMovesEachAgentBackAlongItsDisplacementLessItsBias) {
  // p_1(t_k) = p_1 − Rz(ψ_1)(D_1 − b_1 dt) = (3, 4, 0) − Rz(π/2)(1 − 0.2, 0, 0) = (3, 3.2, 0);
  // p_0(t_k) = −D_0 = (0, 0, −0.5).
  std::vector<JointAgentState> s(1);
  s[0].p_m = Eigen::Vector3d(3.0, 4.0, 0.0);
  s[0].yaw_rad = M_PI / 2;
  s[0].bias_mps = Eigen::Vector2d(0.1, 0.0);
  JointRange r = rangeBetween(1, 0, 4.0);
  r.dt_s = 2.0;
  r.disp_a_m = Eigen::Vector3d(1.0, 0.0, 0.0);
  r.disp_b_m = Eigen::Vector3d(0.0, 0.0, 0.5);
  std::vector<double> c, n;
  trig(s, &c, &n);
  EXPECT_NEAR(jointRangeResidual(r, s, c, n), std::sqrt(9.0 + 3.2 * 3.2 + 0.25) - 4.0, 1e-12);
}

TEST(RobustRanges, ResidualBetweenTwoNeighboursIndexesTheirStates) {
  std::vector<JointAgentState> s(2);
  s[0].p_m = Eigen::Vector3d(3.0, 4.0, 0.0);  // agent 1
  s[1].p_m = Eigen::Vector3d(0.0, 0.0, 1.0);  // agent 2
  const JointRange r = rangeBetween(2, 1, 5.0);
  std::vector<double> c, n;
  trig(s, &c, &n);
  EXPECT_NEAR(jointRangeResidual(r, s, c, n), std::sqrt(26.0) - 5.0, 1e-15);
}
