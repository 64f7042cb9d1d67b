// The formation controller on its own: the yaw alignment (against a brute-force search), Eq. 32,
// the gains and saturation, and every way the inputs can make it hover.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "controller/formation_controller.hpp"

namespace glint::controller {
namespace {

constexpr int64_t kNow = 100'000'000;  // µs
constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d rotZ(double yaw, const Eigen::Vector3d& v) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y(),
          v.z()};
}
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// The paper's square, side 2 m, leader 0 in the centre.
FormationShape square() {
  FormationShape s;
  s.leader_id = 0;
  s.offsets_m = {{0, {0, 0, 0}}, {1, {1, 1, 0}}, {2, {-1, 1, 0}}, {3, {-1, -1, 0}}, {4, {1, -1, 0}}};
  return s;
}

// Estimates agent `self` would make if everyone sat at formation yaw `yaw` (in self's frame) and
// self were displaced from its place by `error` (own frame).
std::vector<NeighbourEstimate> perfectEstimates(const FormationShape& shape, int self, double yaw,
                                                const Eigen::Vector3d& error, int64_t utime = kNow) {
  std::vector<NeighbourEstimate> out;
  const Eigen::Vector3d f_self = shape.offsets_m.at(self);
  for (const auto& [id, f] : shape.offsets_m) {
    if (id == self) continue;
    out.push_back({id, rotZ(yaw, f - f_self) - error, utime, true});
  }
  return out;
}

// Brute-force yaw search: a fine grid, then a finer one around the best cell.
double bruteForceYaw(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& f) {
  double best = 0.0, best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 7200; ++k) {
    const double yaw = -M_PI + k * (2.0 * M_PI / 7200.0);
    const double c = alignmentCost(p, f, yaw);
    if (c < best_cost) best_cost = c, best = yaw;
  }
  const double center = best;
  for (int k = -500; k <= 500; ++k) {
    const double yaw = center + k * (0.05 * kDeg / 500.0);
    const double c = alignmentCost(p, f, yaw);
    if (c < best_cost) best_cost = c, best = yaw;
  }
  return best;
}

TEST(ControllerAlignment, ClosedFormMatchesBruteForceSearch) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 2 + trial % 7;
    std::vector<Eigen::Vector3d> f, p;
    const double yaw = M_PI * u(rng);
    const Eigen::Vector3d t(3 * u(rng), 3 * u(rng), u(rng));
    for (int k = 0; k < n; ++k) {
      f.emplace_back(3 * u(rng), 3 * u(rng), 0.5 * u(rng));
      p.push_back(rotZ(yaw, f.back()) + t + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    }
    const YawFit fit = fitFormationYaw(p, f);
    ASSERT_FALSE(fit.degenerate);
    const double brute = bruteForceYaw(p, f);
    EXPECT_LE(fit.cost_m2, alignmentCost(p, f, brute) + 1e-9) << "trial " << trial;
    EXPECT_NEAR(wrap(fit.yaw_rad - brute), 0.0, 0.01 * kDeg) << "trial " << trial;
  }
}

TEST(ControllerAlignment, RecoversTheYawExactlyWithoutNoise) {
  const FormationShape shape = square();
  for (double yaw_deg : {-179.0, -90.0, -12.5, 0.0, 33.0, 135.0, 180.0}) {
    FormationController c(2);
    c.setShape(shape);
    const VelocityCommand cmd = c.compute(kNow, perfectEstimates(shape, 2, yaw_deg * kDeg, Eigen::Vector3d::Zero()));
    ASSERT_EQ(cmd.mode, CommandMode::kFollow);
    EXPECT_NEAR(wrap(cmd.formation_yaw_rad - yaw_deg * kDeg), 0.0, 1e-12);
    EXPECT_LT(cmd.vel_mps.norm(), 1e-12);  // in place: no motion
    EXPECT_EQ(cmd.neighbours_used, 4);
  }
}

TEST(ControllerAlignment, RotatingTheEstimatesRotatesYawAndCommand) {
  const FormationShape shape = square();
  const Eigen::Vector3d error(0.12, -0.07, 0.03);
  FormationController c(3);
  c.setShape(shape);
  const auto base = perfectEstimates(shape, 3, 0.4, error);
  const VelocityCommand ref = c.compute(kNow, base);
  for (double delta : {-2.0, -0.5, 0.3, 1.7, 3.0}) {
    auto rotated = base;
    for (auto& e : rotated) e.rel_position_m = rotZ(delta, e.rel_position_m);
    const VelocityCommand cmd = c.compute(kNow, rotated);
    EXPECT_NEAR(wrap(cmd.formation_yaw_rad - ref.formation_yaw_rad - delta), 0.0, 1e-12);
    EXPECT_LT((cmd.displacement_m - rotZ(delta, ref.displacement_m)).norm(), 1e-12);
    EXPECT_LT((cmd.vel_mps - rotZ(delta, ref.vel_mps)).norm(), 1e-12);
  }
}

TEST(ControllerAlignment, CoincidentPointsAreDegenerate) {
  const std::vector<Eigen::Vector3d> zeros(3, Eigen::Vector3d::Zero());
  EXPECT_TRUE(fitFormationYaw(zeros, zeros).degenerate);
  EXPECT_THROW(fitFormationYaw(zeros, {Eigen::Vector3d::Zero()}), std::invalid_argument);
}

TEST(ControllerCommand, Eq32DisplacementAndGains) {
  // With the yaw known, Eq. 32 gives exactly minus the agent's own placement error.
  const FormationShape shape = square();
  const Eigen::Vector3d error(0.1, -0.05, 0.04);
  const auto est = perfectEstimates(shape, 1, 0.7, error);
  std::vector<Eigen::Vector3d> rel, deltas;
  for (const auto& e : est) {
    rel.push_back(e.rel_position_m);
    deltas.push_back(shape.offsets_m.at(e.id) - shape.offsets_m.at(1));
  }
  EXPECT_LT((targetDisplacement(rel, deltas, 0.7) + error).norm(), 1e-12);
  // Through the controller: Eq. 32 at the fitted yaw (which, with itself among the points,
  // explains part of its own error as a rotation), gains 1 / 1 / 0.5, below saturation, the
  // paper's equal weights.
  ControllerParams paper;
  paper.leader_weight = 1.0;
  FormationController c(1, paper);
  c.setShape(shape);
  const VelocityCommand cmd = c.compute(kNow, est);
  ASSERT_EQ(cmd.mode, CommandMode::kFollow);
  EXPECT_TRUE(cmd.reason.empty());
  EXPECT_LT((cmd.displacement_m - targetDisplacement(rel, deltas, cmd.formation_yaw_rad)).norm(), 1e-12);
  EXPECT_NEAR(wrap(cmd.formation_yaw_rad - 0.7), 0.0, 3.0 * kDeg);
  EXPECT_GT(cmd.displacement_m.normalized().dot(-error.normalized()), 0.8);
  EXPECT_NEAR(cmd.vel_mps.z(), -0.5 * error.z(), 1e-12);  // z is not rotated
  EXPECT_DOUBLE_EQ(cmd.vel_mps.x(), cmd.displacement_m.x());
  EXPECT_DOUBLE_EQ(cmd.vel_mps.z(), 0.5 * cmd.displacement_m.z());
}

TEST(ControllerCommand, LeaderWeightWeighsTheLeadersTerm) {
  // Everyone in place except the leader, seen 0.4 m off along x: weight 1 moves 1/4 of it
  // (the paper), weight 4 = N-1 moves half of it.
  const FormationShape shape = square();
  auto est = perfectEstimates(shape, 1, 0.0, Eigen::Vector3d::Zero());
  for (auto& e : est) if (e.id == 0) e.rel_position_m.x() += 0.4;
  for (double w : {1.0, 4.0}) {
    ControllerParams p;
    p.leader_weight = w;
    p.v_sat_mps = 10.0;
    FormationController c(1, p);
    c.setShape(shape);
    std::vector<Eigen::Vector3d> rel, deltas;
    std::vector<double> weights;
    for (const auto& e : est) {
      rel.push_back(e.rel_position_m);
      deltas.push_back(shape.offsets_m.at(e.id) - shape.offsets_m.at(1));
      weights.push_back(e.id == 0 ? w : 1.0);
    }
    EXPECT_NEAR(targetDisplacement(rel, deltas, 0.0, weights).x(), 0.4 * w / (3.0 + w), 1e-12);
    const VelocityCommand cmd = c.compute(kNow, est);
    EXPECT_LT((cmd.displacement_m - targetDisplacement(rel, deltas, cmd.formation_yaw_rad, weights)).norm(), 1e-12);
  }
  // Unset (the default): the leader weighs as much as all the others in use together.
  {
    ControllerParams p;
    p.v_sat_mps = 10.0;
    FormationController c(1, p);
    c.setShape(shape);
    for (int dropped : {-1, 2}) {  // three others (weight 3), then two (weight 2)
      std::vector<Eigen::Vector3d> rel, deltas;
      std::vector<double> weights;
      std::vector<NeighbourEstimate> used;
      for (const auto& e : est) {
        if (e.id == dropped) continue;
        used.push_back(e);
        rel.push_back(e.rel_position_m);
        deltas.push_back(shape.offsets_m.at(e.id) - shape.offsets_m.at(1));
        weights.push_back(e.id == 0 ? (dropped < 0 ? 3.0 : 2.0) : 1.0);
      }
      const VelocityCommand cmd = c.compute(kNow, used);
      EXPECT_LT((cmd.displacement_m - targetDisplacement(rel, deltas, cmd.formation_yaw_rad, weights)).norm(), 1e-12);
      EXPECT_NEAR(targetDisplacement(rel, deltas, 0.0, weights).x(), 0.2, 1e-12);  // half of it
    }
  }
  for (double bad : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    EXPECT_THROW(FormationController(1, [bad] { ControllerParams p; p.leader_weight = bad; return p; }()),
                 std::invalid_argument);
  }
}

TEST(ControllerCommand, SaturatesTheNormKeepingTheDirection) {
  const FormationShape shape = square();
  FormationController c(4);
  c.setShape(shape);
  const Eigen::Vector3d error(-2.0, 1.0, 1.5);
  const VelocityCommand cmd = c.compute(kNow, perfectEstimates(shape, 4, 0.0, error));
  ASSERT_EQ(cmd.mode, CommandMode::kFollow);
  EXPECT_NEAR(cmd.vel_mps.norm(), 0.3, 1e-12);
  const Eigen::Vector3d unsaturated(cmd.displacement_m.x(), cmd.displacement_m.y(), 0.5 * cmd.displacement_m.z());
  EXPECT_GT(unsaturated.norm(), 0.3);
  EXPECT_NEAR(cmd.vel_mps.normalized().dot(unsaturated.normalized()), 1.0, 1e-12);

  EXPECT_EQ(saturateNorm(Eigen::Vector3d(0.1, 0.1, 0.1), 0.3), Eigen::Vector3d(0.1, 0.1, 0.1));
  EXPECT_NEAR(saturateNorm(Eigen::Vector3d(1e300, -1e300, 1e300), 0.3).norm(), 0.3, 1e-12);
  EXPECT_EQ(saturateNorm(Eigen::Vector3d(NAN, 0, 0), 0.3), Eigen::Vector3d::Zero());
}

TEST(ControllerSafety, NoEstimateMeansHover) {
  FormationController c(1);
  c.setShape(square());
  const VelocityCommand cmd = c.compute(kNow, {});
  EXPECT_TRUE(cmd.hovering());
  EXPECT_EQ(cmd.vel_mps, Eigen::Vector3d::Zero());
  EXPECT_FALSE(cmd.reason.empty());
}

TEST(ControllerSafety, StaleEstimatesAreDroppedAndAllStaleMeansHover) {
  const FormationShape shape = square();
  FormationController c(1);
  c.setShape(shape);
  const Eigen::Vector3d error(0.2, 0.0, 0.0);
  // Exactly at the 1 s timeout still counts; just over does not.
  EXPECT_EQ(c.compute(kNow, perfectEstimates(shape, 1, 0.0, error, kNow - 1'000'000)).mode, CommandMode::kFollow);
  const VelocityCommand stale = c.compute(kNow, perfectEstimates(shape, 1, 0.0, error, kNow - 1'000'001));
  EXPECT_TRUE(stale.hovering());
  EXPECT_EQ(stale.neighbours_stale, 4);
  EXPECT_NE(stale.reason.find("stale"), std::string::npos);
  // Two stale, two fresh: it follows on the fresh ones.
  auto mixed = perfectEstimates(shape, 1, 0.0, error);
  mixed[0].utime = mixed[1].utime = kNow - 5'000'000;
  const VelocityCommand m = c.compute(kNow, mixed);
  EXPECT_EQ(m.mode, CommandMode::kFollow);
  EXPECT_EQ(m.neighbours_used, 2);
  EXPECT_EQ(m.neighbours_stale, 2);
  // A configurable timeout.
  ControllerParams p;
  p.estimate_timeout_s = 0.2;
  FormationController strict(1, p);
  strict.setShape(shape);
  EXPECT_TRUE(strict.compute(kNow, perfectEstimates(shape, 1, 0.0, error, kNow - 300'000)).hovering());
}

TEST(ControllerSafety, NonFiniteOrAbsurdInputMeansHover) {
  const FormationShape shape = square();
  FormationController c(2);
  c.setShape(shape);
  for (double bad : {double(NAN), double(INFINITY), -double(INFINITY), 1e300}) {
    auto est = perfectEstimates(shape, 2, 0.0, Eigen::Vector3d(0.1, 0.1, 0.0));
    est[2].rel_position_m.y() = bad;
    const VelocityCommand cmd = c.compute(kNow, est);
    EXPECT_TRUE(cmd.hovering()) << bad;
    EXPECT_EQ(cmd.vel_mps, Eigen::Vector3d::Zero());
    EXPECT_NE(cmd.reason.find(std::to_string(est[2].id)), std::string::npos) << cmd.reason;
  }
  FormationShape broken = shape;
  broken.offsets_m[3].x() = NAN;
  c.setShape(broken);
  const VelocityCommand cmd = c.compute(kNow, perfectEstimates(shape, 2, 0.0, Eigen::Vector3d(0.1, 0, 0)));
  EXPECT_TRUE(cmd.hovering());
  EXPECT_NE(cmd.reason.find("formation offset"), std::string::npos);
}

TEST(ControllerSafety, NoShapeOrNotInShapeMeansHover) {
  FormationController c(7);
  EXPECT_TRUE(c.compute(kNow, perfectEstimates(square(), 1, 0.0, Eigen::Vector3d::Zero())).hovering());
  c.setShape(square());
  const VelocityCommand cmd = c.compute(kNow, perfectEstimates(square(), 1, 0.0, Eigen::Vector3d::Zero()));
  EXPECT_TRUE(cmd.hovering());
  EXPECT_NE(cmd.reason.find("not in the formation"), std::string::npos);
}

TEST(ControllerSafety, InvalidUnknownAndOwnEstimatesAreIgnored) {
  const FormationShape shape = square();
  FormationController c(1);
  c.setShape(shape);
  auto est = perfectEstimates(shape, 1, 0.0, Eigen::Vector3d(0.1, 0, 0));
  est[0].valid = false;
  est.push_back({99, Eigen::Vector3d(5, 5, 5), kNow, true});  // not in the shape
  est.push_back({1, Eigen::Vector3d(NAN, 0, 0), kNow, true}); // itself
  const VelocityCommand cmd = c.compute(kNow, est);
  EXPECT_EQ(cmd.mode, CommandMode::kFollow);
  EXPECT_EQ(cmd.neighbours_used, 3);
  // Every estimate invalid: hover.
  for (auto& e : est) e.valid = false;
  EXPECT_TRUE(c.compute(kNow, est).hovering());
}

TEST(ControllerSafety, EveryCommandIsBoundedAndFinite) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double junk[] = {0.0, 1e-300, 1e6, -1e6, 999.0, double(NAN), double(INFINITY)};
  FormationController c(1);
  c.setShape(square());
  int follows = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<NeighbourEstimate> est;
    const int n = trial % 6;
    for (int k = 0; k < n; ++k) {
      NeighbourEstimate e;
      e.id = static_cast<int>(std::abs(u(rng)) * 6);
      e.rel_position_m = Eigen::Vector3d(5 * u(rng), 5 * u(rng), u(rng));
      if (trial % 7 == 0) e.rel_position_m[k % 3] = junk[(trial / 7 + k) % 7];
      e.utime = kNow - static_cast<int64_t>(std::abs(u(rng)) * 1.5e6);
      est.push_back(e);
    }
    const VelocityCommand cmd = c.compute(kNow, est);
    ASSERT_TRUE(cmd.vel_mps.allFinite());
    ASSERT_LE(cmd.vel_mps.norm(), 0.3 + 1e-12);
    if (cmd.hovering()) {
      ASSERT_EQ(cmd.vel_mps, Eigen::Vector3d::Zero());
      ASSERT_FALSE(cmd.reason.empty());
    } else {
      ++follows;
    }
  }
  EXPECT_GT(follows, 500);
}

TEST(ControllerLeader, HoldsItsPlace) {
  const FormationShape shape = square();
  FormationController leader(0);
  leader.setShape(shape);
  EXPECT_TRUE(leader.isLeader());
  // Whatever it sees (even nothing, or garbage), the leader commands zero.
  for (const auto& est : {std::vector<NeighbourEstimate>{}, perfectEstimates(shape, 0, 0.3, Eigen::Vector3d(1, 1, 0)),
                          std::vector<NeighbourEstimate>{{1, Eigen::Vector3d(NAN, 0, 0), kNow, true}}}) {
    const VelocityCommand cmd = leader.compute(kNow, est);
    EXPECT_EQ(cmd.mode, CommandMode::kLeaderHold);
    EXPECT_EQ(cmd.vel_mps, Eigen::Vector3d::Zero());
  }
  // Optional position hold on its own odometry: back to where it first was, bounded.
  ControllerParams p;
  p.leader_hold_position = true;
  FormationController holder(0, p);
  holder.setShape(shape);
  EXPECT_EQ(holder.compute(kNow, {}, Eigen::Vector3d(1.0, 2.0, 1.0)).vel_mps, Eigen::Vector3d::Zero());
  const VelocityCommand back = holder.compute(kNow, {}, Eigen::Vector3d(1.1, 2.0, 0.9));
  EXPECT_NEAR(back.vel_mps.x(), -0.1, 1e-12);
  EXPECT_NEAR(back.vel_mps.z(), 0.05, 1e-12);
  EXPECT_NEAR(holder.compute(kNow, {}, Eigen::Vector3d(9.0, 2.0, 1.0)).vel_mps.norm(), 0.3, 1e-12);
  EXPECT_TRUE(holder.compute(kNow, {}, Eigen::Vector3d(NAN, 2.0, 1.0)).hovering());
}

TEST(ControllerShape, ChangingTheShapeTakesEffect) {
  FormationShape shape = square();
  FormationController c(1);
  c.setShape(shape);
  const auto est = perfectEstimates(shape, 1, 0.0, Eigen::Vector3d::Zero());
  EXPECT_LT(c.compute(kNow, est).vel_mps.norm(), 1e-12);
  // Agent 1's place moves 0.2 m outwards (along the diagonal): it heads there.
  shape.offsets_m[1] = Eigen::Vector3d(1.0 + 0.2 / std::sqrt(2.0), 1.0 + 0.2 / std::sqrt(2.0), 0.0);
  c.setShape(shape);
  const VelocityCommand cmd = c.compute(kNow, est);
  EXPECT_GT(cmd.vel_mps.x(), 0.05);
  EXPECT_GT(cmd.vel_mps.y(), 0.05);
  EXPECT_EQ(std::string(toString(cmd.mode)), "follow");
}

}  // namespace
}  // namespace glint::controller
