// The metrics of swarm/eval.hpp against hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>

#include "swarm/eval.hpp"

namespace ev = glint::eval;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

ev::TruthSample sample(int64_t utime, std::map<int, ev::AgentTruth> agents) {
  ev::TruthSample s;
  s.utime = utime;
  s.agents = std::move(agents);
  return s;
}

ev::AgentTruth agent(Eigen::Vector3d p, double frame_yaw_rad, double yaw_rad = 0.0) {
  ev::AgentTruth a;
  a.position_m = p;
  a.frame_yaw_rad = frame_yaw_rad;
  a.yaw_rad = yaw_rad;
  return a;
}

void expectVec(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

// Observer 0 at (1, 2, 0) with L_0 turned 90° in W, target 1 at (1, 5, 1) with L_1 at 30°.
// True relative position: (0, 3, 1) in W = (3, 0, 1) in L_0; heading of L_1 in L_0: -60°.
ev::TruthTrack staticPair() {
  std::map<int, ev::AgentTruth> agents{{0, agent({1, 2, 0}, 90 * kDeg)}, {1, agent({1, 5, 1}, 30 * kDeg)}};
  return ev::TruthTrack({sample(0, agents), sample(1000000, agents)}, /*max_gap_s=*/2.0);
}

ev::Estimate estimate(int64_t utime, Eigen::Vector3d p, double yaw_rad, int observer = 0, int target = 1) {
  ev::Estimate e;
  e.utime = utime;
  e.observer = observer;
  e.target = target;
  e.position_m = p;
  e.yaw_rad = yaw_rad;
  return e;
}

}  // namespace

TEST(EvalBasics, WrapAngle) {
  EXPECT_NEAR(ev::wrapAngle(0.0), 0.0, 1e-12);
  EXPECT_NEAR(ev::wrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(ev::wrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(ev::wrapAngle(kPi), kPi, 1e-12);
  EXPECT_NEAR(ev::wrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(ev::wrapAngle(7 * kPi), kPi, 1e-9);
  expectVec(ev::rotZ(kPi / 2, {1, 0, 2}), {0, 1, 2});
}

TEST(EvalTruth, InterpolatesLinearlyAndUnwrapsAngles) {
  // yaw and frame yaw cross ±pi between the samples: 3.0 -> -3.0 is a 0.283 rad step, not -6.
  const ev::TruthTrack truth({sample(1000000, {{0, agent({2, 4, 6}, -3.0, -3.0)}}),
                              sample(0, {{0, agent({0, 0, 0}, 3.0, 3.0)}})},  // out of order on purpose
                             /*max_gap_s=*/2.0);
  const auto mid = truth.at(0, 500000);
  ASSERT_TRUE(mid);
  expectVec(mid->position_m, {1, 2, 3});
  EXPECT_NEAR(ev::wrapAngle(mid->frame_yaw_rad), kPi, 1e-9);
  EXPECT_NEAR(std::cos(mid->yaw_rad), -1.0, 1e-9);
  const auto quarter = truth.at(0, 250000);
  ASSERT_TRUE(quarter);
  expectVec(quarter->position_m, {0.5, 1, 1.5});
  EXPECT_NEAR(quarter->frame_yaw_rad, 3.0 + 0.25 * (2 * kPi - 6.0), 1e-9);
  // Exact samples, outside the track, an unknown agent.
  ASSERT_TRUE(truth.at(0, 0));
  expectVec(truth.at(0, 1000000)->position_m, {2, 4, 6});
  EXPECT_FALSE(truth.at(0, -1));
  EXPECT_FALSE(truth.at(0, 1000001));
  EXPECT_FALSE(truth.at(7, 500000));
  EXPECT_EQ(truth.firstUtime(), 0);
  EXPECT_EQ(truth.lastUtime(), 1000000);
}

TEST(EvalTruth, RefusesToInterpolateAcrossALongGap) {
  const ev::TruthTrack truth({sample(0, {{0, agent({0, 0, 0}, 0)}}), sample(2000000, {{0, agent({1, 0, 0}, 0)}})},
                             /*max_gap_s=*/0.5);
  EXPECT_FALSE(truth.at(0, 1000000));
  EXPECT_TRUE(truth.at(0, 2000000));
}

TEST(EvalRelativeError, PerfectEstimateInARotatedFrameIsZero) {
  const auto truth = staticPair();
  // -60° given in [0, 2pi) as the estimator does.
  const auto e = ev::estimateError(estimate(500000, {3, 0, 1}, 300 * kDeg), truth, 0);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->err_norm_m, 0.0, 1e-9);
  EXPECT_NEAR(e->heading_err_deg, 0.0, 1e-9);
  EXPECT_NEAR(e->t_s, 0.5, 1e-12);
}

TEST(EvalRelativeError, ConstantOffsetGivesThatOffset) {
  const auto truth = staticPair();
  // 0.5 m off in L_0 and 10° off in heading.
  const auto e = ev::estimateError(estimate(250000, {3.3, -0.4, 1}, -50 * kDeg), truth, 0);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->err_norm_m, 0.5, 1e-9);
  expectVec(e->err_local_m, {0.3, -0.4, 0});
  expectVec(e->err_world_m, {0.4, 0.3, 0});  // Rz(90°) (0.3, -0.4, 0)
  EXPECT_NEAR(e->heading_err_deg, 10.0, 1e-9);
  // A heading error across the ±180° seam: true -60°, estimate +130° -> 170°.
  const auto e2 = ev::estimateError(estimate(250000, {3, 0, 1}, 130 * kDeg), truth, 0);
  ASSERT_TRUE(e2);
  EXPECT_NEAR(e2->heading_err_deg, 170.0, 1e-9);
}

TEST(EvalRelativeError, UsesTruthInterpolatedAtTheEstimateTime) {
  // The target moves +2 m along x (W) over one second; the observer's frame is turned 180°.
  const ev::TruthTrack truth({sample(0, {{0, agent({0, 0, 0}, kPi)}, {1, agent({1, 0, 0}, 0)}}),
                              sample(1000000, {{0, agent({0, 0, 0}, kPi)}, {1, agent({3, 0, 0}, 0)}})},
                             /*max_gap_s=*/2.0);
  // At 0.25 s the target is at (1.5, 0, 0) in W = (-1.5, 0, 0) in L_0.
  const auto e = ev::estimateError(estimate(250000, {-1.5, 0, 0}, kPi), truth, 0);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->err_norm_m, 0.0, 1e-9);
  EXPECT_NEAR(e->heading_err_deg, 0.0, 1e-9);
  // Outside the truth: no error.
  EXPECT_FALSE(ev::estimateError(estimate(2000000, {-1.5, 0, 0}, kPi), truth, 0));
  // Non-finite estimate: no error.
  EXPECT_FALSE(ev::estimateError(estimate(250000, {NAN, 0, 0}, kPi), truth, 0));
}

TEST(EvalSeries, BinsAveragePerPairThenOverPairs) {
  auto err = [](double t_s, int obs, int tgt, double e_m, double h_deg) {
    ev::EstimateError e;
    e.t_s = t_s;
    e.observer = obs;
    e.target = tgt;
    e.err_norm_m = e_m;
    e.heading_err_deg = h_deg;
    return e;
  };
  // Bin 1.0 s: pair (0,1) twice (1 and 3 -> 2), pair (1,0) once (5) -> (2 + 5) / 2 = 3.5.
  const auto bins = ev::binByTime({err(1.04, 0, 1, 1.0, 10), err(0.96, 0, 1, 3.0, 20), err(1.01, 1, 0, 5.0, 40),
                                   err(1.2, 0, 1, 7.0, 1)},
                                  0.1);
  ASSERT_EQ(bins.size(), 2u);
  EXPECT_NEAR(bins[0].t_s, 1.0, 1e-12);
  EXPECT_NEAR(bins[0].rel_err_m, 3.5, 1e-12);
  EXPECT_NEAR(bins[0].heading_err_deg, (15.0 + 40.0) / 2, 1e-12);
  EXPECT_EQ(bins[0].num_pairs, 2);
  EXPECT_NEAR(bins[1].t_s, 1.2, 1e-12);
  EXPECT_NEAR(bins[1].rel_err_m, 7.0, 1e-12);
}

TEST(EvalSeries, TrailingMovingAverage) {
  std::vector<double> t, v;
  for (int k = 0; k < 10; ++k) {
    t.push_back(0.5 * k);
    v.push_back(k);
  }
  // Window 1.0 s: (t - 1, t] holds this sample and the one before it.
  const auto ma = ev::movingAverage(t, v, 1.0);
  ASSERT_EQ(ma.size(), 10u);
  EXPECT_NEAR(ma[0], 0.0, 1e-12);
  EXPECT_NEAR(ma[1], 0.5, 1e-12);
  EXPECT_NEAR(ma[5], 4.5, 1e-12);
  EXPECT_NEAR(ma[9], 8.5, 1e-12);
}

TEST(EvalSeries, ConvergenceTime) {
  const std::vector<double> t{0, 1, 2, 3, 4, 5, 6};
  // Below at 1 s, back above at 3 s, below from 4 s on: 4 s.
  EXPECT_NEAR(*ev::convergenceTime(t, {2.0, 0.5, 0.6, 0.9, 0.7, 0.2, 0.1}, 0.75), 4.0, 1e-12);
  // Never below / above again at the end: never.
  EXPECT_FALSE(ev::convergenceTime(t, {2, 2, 2, 2, 2, 2, 2}, 0.75));
  EXPECT_FALSE(ev::convergenceTime(t, {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.8}, 0.75));
  // Exactly at the threshold is not below it.
  EXPECT_FALSE(ev::convergenceTime(t, {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.75}, 0.75));
  // Always below: the first sample.
  EXPECT_NEAR(*ev::convergenceTime(t, {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1}, 0.75), 0.0, 1e-12);
  EXPECT_FALSE(ev::convergenceTime({}, {}, 0.75));
  // meanFrom.
  EXPECT_NEAR(*ev::meanFrom(t, {1, 2, 3, 4, 5, 6, 7}), 4.0, 1e-12);
  EXPECT_NEAR(*ev::meanFrom(t, {1, 2, 3, 4, 5, 6, 7}, 5.0), 6.5, 1e-12);
  EXPECT_FALSE(ev::meanFrom(t, {1, 2, 3, 4, 5, 6, 7}, 10.0));
}

TEST(EvalSeries, ConvergenceOfAStepThroughTheTwoSecondAverage) {
  // 2 m error up to 9.9 s, 0.2 m from 10 s, 0.1 s bins. The trailing 2 s window (20 bins) is below
  // 0.75 m once it holds at most 6 high bins: 2 n + 0.2 (20 - n) < 15 -> n <= 6, i.e. at 11.3 s.
  std::vector<double> t, v;
  for (int k = 0; k < 300; ++k) {
    t.push_back(0.1 * k);
    v.push_back(k < 100 ? 2.0 : 0.2);
  }
  const auto ma = ev::movingAverage(t, v, 2.0);
  const auto conv = ev::convergenceTime(t, ma, 0.75);
  ASSERT_TRUE(conv);
  EXPECT_NEAR(*conv, 11.3, 1e-9);
  EXPECT_NEAR(*ev::meanFrom(t, v, conv), 0.2, 1e-12);
}

TEST(EvalFormation, RotatedTranslatedPerfectShapeIsZero) {
  ev::FormationShape shape;
  shape.leader_id = 0;
  shape.offsets_m = {{0, {0, 0, 0}}, {1, {1, 1, 0}}, {2, {-1, 1, 0}}, {3, {-1, -1, 0}}, {4, {1, -1, 0.5}}};
  const double yaw_rad = 37 * kDeg;
  const Eigen::Vector3d leader_m(4, -2, 1.2);
  std::map<int, Eigen::Vector3d> positions;
  for (const auto& [id, f] : shape.offsets_m) positions[id] = leader_m + ev::rotZ(yaw_rad, f);
  const auto fe = ev::formationError(positions, shape);
  ASSERT_TRUE(fe);
  EXPECT_NEAR(fe->mean_err_m, 0.0, 1e-9);
  EXPECT_NEAR(ev::wrapAngle(fe->yaw_rad - yaw_rad), 0.0, 1e-9);
  EXPECT_EQ(fe->err_m.size(), 4u);  // followers only
  for (const auto& [id, p] : fe->target_world_m) expectVec(p, positions[id]);

  // Follower 2 half a metre too high: the yaw is unchanged, the mean is 0.5 / 4.
  positions[2].z() += 0.5;
  const auto fe2 = ev::formationError(positions, shape);
  ASSERT_TRUE(fe2);
  EXPECT_NEAR(fe2->mean_err_m, 0.125, 1e-9);
  EXPECT_NEAR(fe2->err_m.at(2), 0.5, 1e-9);
  EXPECT_NEAR(ev::wrapAngle(fe2->yaw_rad - yaw_rad), 0.0, 1e-9);

  // Without the leader, or with no follower present: nothing.
  auto no_leader = positions;
  no_leader.erase(0);
  EXPECT_FALSE(ev::formationError(no_leader, shape));
  EXPECT_FALSE(ev::formationError({{0, leader_m}}, shape));
}

TEST(EvalFormation, YawIsFittedAboutTheLeader) {
  // One follower, target 1 m east of the leader, actually 2 m north: the best yaw about the leader
  // is 90°, the residual the 1 m difference in distance.
  ev::FormationShape shape;
  shape.leader_id = 3;
  shape.offsets_m = {{3, {0, 0, 0}}, {5, {1, 0, 0}}};
  const auto fe = ev::formationError({{3, {10, 10, 0}}, {5, {10, 12, 0}}}, shape);
  ASSERT_TRUE(fe);
  EXPECT_NEAR(fe->yaw_rad, kPi / 2, 1e-9);
  EXPECT_NEAR(fe->mean_err_m, 1.0, 1e-9);
}

TEST(EvalFormation, ShapeAtPicksTheLatest) {
  std::vector<ev::FormationShape> shapes(2);
  shapes[0].utime = 100;
  shapes[0].leader_id = 1;
  shapes[1].utime = 200;
  shapes[1].leader_id = 2;
  EXPECT_EQ(ev::shapeAt(shapes, 50)->leader_id, 1);  // before the first: the first
  EXPECT_EQ(ev::shapeAt(shapes, 150)->leader_id, 1);
  EXPECT_EQ(ev::shapeAt(shapes, 200)->leader_id, 2);
  EXPECT_EQ(ev::shapeAt({}, 200), nullptr);
}

TEST(EvalRun, ConstantOffsetAndPerfectFormation) {
  // Two agents, 10 s of truth at 50 Hz, the observer's frame at 90°; every estimate 0.5 m off.
  std::vector<ev::TruthSample> samples;
  for (int k = 0; k <= 500; ++k) {
    samples.push_back(sample(1000000 + 20000LL * k, {{0, agent({0, 0, 1}, 90 * kDeg)}, {1, agent({2, 0, 1}, 0)}}));
  }
  const ev::TruthTrack truth(samples);
  std::vector<ev::Estimate> estimates;
  for (int k = 0; k < 100; ++k) {
    // True (2, 0, 0) in W = (0, -2, 0) in L_0; heading of L_1 in L_0 -90°.
    estimates.push_back(estimate(1000000 + 100000LL * k + 3000, {0.3, -2.4, 0}, -90 * kDeg));
  }
  estimates.push_back(estimate(1000000, {0, 0, 0}, 0, 0, 0));  // self pair: ignored
  ev::FormationShape shape;
  shape.leader_id = 0;
  shape.offsets_m = {{0, {0, 0, 0}}, {1, {0, 2, 0}}};  // any yaw: 2 m away is perfect
  const auto run = ev::evaluateRun(truth, estimates, {shape}, 1000000);
  ASSERT_TRUE(run.has_primary);
  EXPECT_EQ(run.primary, ev::Source::kUwb);
  EXPECT_EQ(run.errors.size(), 100u);
  EXPECT_EQ(run.estimates_without_truth, 0);
  ASSERT_TRUE(run.convergence_time_s);
  EXPECT_NEAR(*run.convergence_time_s, 0.0, 1e-9);
  const auto& uwb = run.sources.at(ev::Source::kUwb);
  EXPECT_NEAR(*uwb.rel_err_mean_m, 0.5, 1e-9);
  EXPECT_NEAR(*uwb.rel_err_after_m, 0.5, 1e-9);
  EXPECT_NEAR(*uwb.heading_err_mean_deg, 0.0, 1e-9);
  expectVec(uwb.mae_m, {0.3, 0.4, 0.0});
  EXPECT_NEAR(*run.formation_err_mean_m, 0.0, 1e-9);
  EXPECT_EQ(run.formation.t_s.size(), 501u);
}

TEST(EvalRun, PrefersFusedForConvergence) {
  std::map<int, ev::AgentTruth> agents{{0, agent({0, 0, 0}, 0)}, {1, agent({1, 0, 0}, 0)}};
  const ev::TruthTrack truth({sample(0, agents), sample(10000000, agents)}, /*max_gap_s=*/20.0);
  std::vector<ev::Estimate> estimates;
  for (int k = 0; k < 50; ++k) {
    auto uwb = estimate(100000LL * k, {1, 0, 0}, 0);  // perfect
    auto fused = estimate(100000LL * k, {2, 0, 0}, 0);  // 1 m off: never converges
    fused.source = ev::Source::kFused;
    estimates.push_back(uwb);
    estimates.push_back(fused);
  }
  const auto run = ev::evaluateRun(truth, estimates, {}, 0);
  EXPECT_EQ(run.primary, ev::Source::kFused);
  EXPECT_FALSE(run.convergence_time_s);
  EXPECT_FALSE(run.sources.at(ev::Source::kFused).rel_err_after_m);
  EXPECT_TRUE(run.sources.at(ev::Source::kUwb).convergence_time_s);
  EXPECT_FALSE(run.formation_err_mean_m);  // no shape
}
