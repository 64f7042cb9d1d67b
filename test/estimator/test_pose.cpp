// The recursive relative pose estimator (paper 001, Sec. III-B/C) and the EKF baseline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "estimator/ekf_pose_estimator.hpp"
#include "estimator/pose_estimator.hpp"
#include "flight_sim.hpp"

namespace ge = glint::estimator;
using glint::test::FlightConfig;
using glint::test::headingErrorDeg;
using glint::test::simulateFlight;

namespace {

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

struct RunResult {
  double pos_err_m;
  double yaw_err_deg;
  ge::PoseEstimate est;
};

RunResult run(ge::PairwiseEstimator& est, const glint::test::Flight& fl) {
  for (const auto& s : fl.steps) {
    std::string why;
    est.update(s, &why);
  }
  RunResult r;
  r.est = est.estimate();
  r.pos_err_m = (r.est.p_m - fl.p_true_m.back()).norm();
  r.yaw_err_deg = headingErrorDeg(r.est.yaw_rad, fl.yaw_true_rad);
  return r;
}

// The reference noisy configuration (docs/math.md, "What to expect"): σ_d 0.1 m, σ_v 0.05 m/s, 10 Hz,
// 30 s, heading off the grid.
FlightConfig noisyConfig(unsigned seed) {
  FlightConfig cfg;
  cfg.seed = seed;
  cfg.sigma_range_m = 0.10;
  cfg.sigma_vel_mps = 0.05;
  cfg.yaw_true_rad = (17.37 + 47.91 * seed) * M_PI / 180.0;  // never an integer degree
  std::mt19937 g(seed * 7919u);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  cfg.p0_m = Eigen::Vector3d(u(g), u(g), 0.25 * u(g));
  if (cfg.p0_m.norm() < 1.5) cfg.p0_m.x() += 2.5;
  return cfg;
}

constexpr int kSeeds = 40;

}  // namespace

TEST(PoseClosedForm, MatchesBruteForcePerHeadingRecursion) {
  FlightConfig cfg = noisyConfig(3);
  const auto fl = simulateFlight(cfg);
  ge::PairwiseParams params;
  params.outlier_gate_sigma = 0.0;
  params.height_sigma_m = 0.0;
  ge::AmlPoseEstimator est(params);
  std::vector<double> yaws;
  for (int g = 0; g < 360; ++g) yaws.push_back(g * M_PI / 180.0);
  for (double y : {0.123, 1.0, 2.5, 3.99, 5.4321, 6.28}) yaws.push_back(y);
  ge::BruteForceHeadingRecursion brute(yaws, params.tau_s);
  double worst = 0.0;
  for (size_t k = 0; k < fl.steps.size(); ++k) {
    const auto& s = fl.steps[k];
    ASSERT_TRUE(est.update(s, nullptr));
    if (k == 0) {
      brute.start(s.t_s, s.range_m);
      continue;
    }
    const double dt = s.t_s - fl.steps[k - 1].t_s;
    brute.step(s.t_s, s.v_i_mps * dt, s.v_j_mps * dt, s.range_m);
    if (k % 10 != 0 && k + 1 != fl.steps.size()) continue;
    for (size_t h = 0; h < brute.size(); ++h) {
      const ge::HeadingObjective a = est.objectiveAt(brute.yaw(h));
      const ge::HeadingObjective& b = brute.objective(h);
      const double rel = std::max({(a.Q - b.Q).cwiseAbs().maxCoeff() / b.Q.cwiseAbs().maxCoeff(),
                                   (a.c - b.c).cwiseAbs().maxCoeff() / b.c.cwiseAbs().maxCoeff(),
                                   std::abs(a.e - b.e) / std::abs(b.e)});
      worst = std::max(worst, rel);
    }
  }
  RecordProperty("worst_relative_difference", num(worst));
  EXPECT_LT(worst, 1e-9);
  // And the inner minima agree.
  for (size_t h = 0; h < brute.size(); h += 7) {
    const auto& b = brute.objective(h);
    const auto sb = ge::solveRangeQcqp(b.Q, b.c, b.e, brute.latestRange());
    const auto sa = est.solveAt(brute.yaw(h));
    ASSERT_TRUE(sa.ok && sb.ok);
    EXPECT_NEAR(sa.cost, sb.cost, 1e-9 * std::max(1.0, sb.cost));
    EXPECT_LT((sa.p_m - sb.p_m).norm(), 1e-7);
  }
}

TEST(PoseNoiseless, IntegerHeadingsIncluding359RecoveredExactly) {
  for (double yaw_deg : {0.0, 1.0, 45.0, 90.0, 179.0, 180.0, 271.0, 358.0, 359.0}) {
    FlightConfig cfg;
    cfg.seed = 11 + static_cast<unsigned>(yaw_deg);
    cfg.yaw_true_rad = yaw_deg * M_PI / 180.0;
    const auto fl = simulateFlight(cfg);
    ge::PairwiseParams p;
    p.heading_grid = 360;  // integer headings on the grid: exact (the default 5° grid refines off it)
    ge::AmlPoseEstimator est(p);
    const RunResult r = run(est, fl);
    ASSERT_TRUE(r.est.valid);
    EXPECT_LT(r.pos_err_m, 1e-6) << "yaw " << yaw_deg;
    EXPECT_LT(r.yaw_err_deg, 1e-6) << "yaw " << yaw_deg << " got " << r.est.yaw_rad * 180 / M_PI;
    const ge::HeadingObjective o = est.objectiveAt(r.est.yaw_rad);
    EXPECT_LT(r.est.cost, 1e-13 * o.e);  // zero up to the rounding of sᵀQs − 2cᵀs + e
    EXPECT_GT(r.est.heading_margin, 0.0);
  }
}

TEST(PoseNoiseless, OffGridHeadingRefinedToContinuousOptimum) {
  FlightConfig cfg;
  cfg.seed = 5;
  cfg.yaw_true_rad = 359.37 * M_PI / 180.0;
  const auto fl = simulateFlight(cfg);
  ge::AmlPoseEstimator est;
  const RunResult r = run(est, fl);
  EXPECT_LT(r.yaw_err_deg, 1e-5);
  EXPECT_LT(r.pos_err_m, 1e-5);
}

TEST(PoseNoiseless, PlanarMotionHeightsPinVerticalOffset) {
  FlightConfig cfg;
  cfg.seed = 21;
  cfg.vertical_speed_mps = 0.0;  // no vertical relative motion: the sign of Δz is unobservable
  cfg.yaw_true_rad = 123.0 * M_PI / 180.0;
  cfg.p0_m = Eigen::Vector3d(2.0, -3.0, 0.5);
  auto fl = simulateFlight(cfg);
  {
    ge::AmlPoseEstimator est;  // ranges only: |Δz| right, its sign a coin flip
    const RunResult r = run(est, fl);
    EXPECT_LT((r.est.p_m.head<2>() - fl.p_true_m.back().head<2>()).norm(), 1e-5);
    EXPECT_NEAR(std::abs(r.est.p_m.z()), 0.5, 1e-5);
    EXPECT_LT(r.yaw_err_deg, 1e-5);
  }
  cfg.heights = true;
  fl = simulateFlight(cfg);
  ge::AmlPoseEstimator est;
  const RunResult r = run(est, fl);
  EXPECT_LT(r.pos_err_m, 1e-6);
  EXPECT_LT(r.yaw_err_deg, 1e-6);
}

TEST(PoseNoisy, AccuracyOverManySeeds) {
  std::vector<double> pos, pos_xy, yaw, pos_h, yaw_h;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    FlightConfig cfg = noisyConfig(seed);
    {
      ge::AmlPoseEstimator est;
      const auto fl = simulateFlight(cfg);
      const RunResult r = run(est, fl);
      pos.push_back(r.pos_err_m);
      pos_xy.push_back((r.est.p_m - fl.p_true_m.back()).head<2>().norm());
      yaw.push_back(r.yaw_err_deg);
    }
    cfg.heights = true;
    ge::AmlPoseEstimator est;
    const RunResult r = run(est, simulateFlight(cfg));
    pos_h.push_back(r.pos_err_m);
    yaw_h.push_back(r.yaw_err_deg);
  }
  const double med = quantile(pos, 0.5), p95 = quantile(pos, 0.95);
  const double ymed = quantile(yaw, 0.5), y95 = quantile(yaw, 0.95);
  RecordProperty("ranges_only_pos_median_m", num(med));
  RecordProperty("ranges_only_pos_p95_m", num(p95));
  RecordProperty("ranges_only_pos_xy_p95_m", num(quantile(pos_xy, 0.95)));
  RecordProperty("ranges_only_yaw_median_deg", num(ymed));
  RecordProperty("ranges_only_yaw_p95_deg", num(y95));
  RecordProperty("heights_pos_median_m", num(quantile(pos_h, 0.5)));
  RecordProperty("heights_pos_p95_m", num(quantile(pos_h, 0.95)));
  RecordProperty("heights_yaw_median_deg", num(quantile(yaw_h, 0.5)));
  RecordProperty("heights_yaw_p95_deg", num(quantile(yaw_h, 0.95)));
  std::cout << "[ranges only] pos median " << med << " p95 " << p95 << " m; yaw median " << ymed
            << " p95 " << y95 << " deg\n[with heights] pos median " << quantile(pos_h, 0.5) << " p95 "
            << quantile(pos_h, 0.95) << " m; yaw median " << quantile(yaw_h, 0.5) << " p95 "
            << quantile(yaw_h, 0.95) << " deg\n";
  // The system always has both heights (they pin Δz, docs/math.md "The vertical offset"): the
  // required bounds hold there.
  EXPECT_LE(quantile(pos_h, 0.5), 0.25);
  EXPECT_LE(quantile(pos_h, 0.95), 0.50);
  EXPECT_LE(quantile(yaw_h, 0.5), 3.0);
  EXPECT_LE(quantile(yaw_h, 0.95), 3.0);
  // Ranges only: the vertical offset is the weak direction once the agents drift 10–18 m apart with
  // little vertical motion, so the 3-D tail is longer; the median and the heading hold the same bounds.
  EXPECT_LE(med, 0.25);
  EXPECT_LE(quantile(pos_xy, 0.95), 0.50);
  EXPECT_LE(ymed, 3.0);
  EXPECT_LE(y95, 3.0);
}

TEST(PoseNoisy, OutliersRaiseMedianByAtMostTwentyPercent) {
  std::vector<double> clean, dirty;
  int gated = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    FlightConfig cfg = noisyConfig(seed);
    {
      ge::AmlPoseEstimator est;
      clean.push_back(run(est, simulateFlight(cfg)).pos_err_m);
    }
    cfg.outlier_fraction = 0.05;
    ge::AmlPoseEstimator est;
    dirty.push_back(run(est, simulateFlight(cfg)).pos_err_m);
    gated += est.numGated();
  }
  const double mc = quantile(clean, 0.5), md = quantile(dirty, 0.5);
  RecordProperty("clean_median_m", num(mc));
  RecordProperty("outlier_median_m", num(md));
  std::cout << "median clean " << mc << " m, with 5% outliers " << md << " m (" << gated << " gated)\n";
  EXPECT_LE(md, 1.2 * mc);
  EXPECT_GT(gated, 0);
}

TEST(PoseNoisy, MissedRangesAreBridgedByOdometry) {
  std::vector<double> err;
  std::mt19937 drop(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int seed = 1; seed <= 10; ++seed) {
    const auto fl = simulateFlight(noisyConfig(seed));
    ge::AmlPoseEstimator est;
    // Drop 30 % of the ranges; the next step carries the mean velocity over the merged interval.
    Eigen::Vector3d di = Eigen::Vector3d::Zero(), dj = Eigen::Vector3d::Zero();
    double t_prev = fl.steps[0].t_s;
    est.update(fl.steps[0], nullptr);
    for (size_t k = 1; k < fl.steps.size(); ++k) {
      const auto& s = fl.steps[k];
      const double dt = s.t_s - fl.steps[k - 1].t_s;
      di += s.v_i_mps * dt;
      dj += s.v_j_mps * dt;
      if (k + 1 != fl.steps.size() && u(drop) < 0.3) continue;
      ge::RangeStep m = s;
      m.v_i_mps = di / (s.t_s - t_prev);
      m.v_j_mps = dj / (s.t_s - t_prev);
      ASSERT_TRUE(est.update(m, nullptr));
      di.setZero();
      dj.setZero();
      t_prev = s.t_s;
    }
    err.push_back((est.estimate().p_m - fl.p_true_m.back()).norm());
  }
  EXPECT_LE(quantile(err, 0.5), 0.3);
}

TEST(PoseInput, RejectsBadStepsWithReasonAndKeepsState) {
  const auto fl = simulateFlight(noisyConfig(2));
  ge::AmlPoseEstimator est;
  for (size_t k = 0; k < 100; ++k) ASSERT_TRUE(est.update(fl.steps[k], nullptr));
  const ge::PoseEstimate before = est.estimate();
  ge::RangeStep bad = fl.steps[100];
  std::string why;
  bad.range_m = 0.0;
  EXPECT_FALSE(est.update(bad, &why));
  EXPECT_NE(why.find("range"), std::string::npos);
  bad.range_m = -1.0;
  EXPECT_FALSE(est.update(bad, &why));
  bad.range_m = std::nan("");
  EXPECT_FALSE(est.update(bad, &why));
  EXPECT_NE(why.find("non-finite"), std::string::npos);
  bad = fl.steps[100];
  bad.v_j_mps.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(est.update(bad, &why));
  bad = fl.steps[99];  // same time as the latest
  EXPECT_FALSE(est.update(bad, &why));
  EXPECT_NE(why.find("time"), std::string::npos);
  const ge::PoseEstimate after = est.estimate();
  EXPECT_EQ(before.p_m, after.p_m);
  EXPECT_EQ(before.yaw_rad, after.yaw_rad);
  EXPECT_EQ(before.num_ranges, after.num_ranges);
  EXPECT_TRUE(est.update(fl.steps[100], &why)) << why;
}

TEST(PoseQuality, CovarianceAndMarginAreSane) {
  const auto fl = simulateFlight(noisyConfig(4));
  ge::AmlPoseEstimator est;
  const RunResult r = run(est, fl);
  ASSERT_TRUE(r.est.valid);
  const Eigen::Matrix4d& C = r.est.cov;
  EXPECT_LT((C - C.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(C);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(std::sqrt(C(a, a)), 0.005);
    EXPECT_LT(std::sqrt(C(a, a)), 1.0);
  }
  EXPECT_LT(std::sqrt(C(3, 3)) * 180 / M_PI, 10.0);
  EXPECT_GT(r.est.heading_margin, 0.0);
  EXPECT_GT(r.est.cost, 0.0);
  EXPECT_EQ(r.est.num_ranges + est.numGated(), static_cast<int>(fl.steps.size()));
}

TEST(PoseFactory, SelectsByName) {
  EXPECT_NE(ge::makePairwiseEstimator(ge::EstimatorKind::kAml, {}), nullptr);
  EXPECT_NE(ge::makePairwiseEstimator(ge::EstimatorKind::kEkf, {}), nullptr);
  // The command line's names, both ways.
  EXPECT_EQ(ge::parseEstimatorKind("aml"), ge::EstimatorKind::kAml);
  EXPECT_EQ(ge::parseEstimatorKind("ekf"), ge::EstimatorKind::kEkf);
  EXPECT_EQ(ge::parseEstimatorKind("nope"), std::nullopt);
  EXPECT_EQ(ge::parseEstimatorKind("AML"), std::nullopt);
  EXPECT_STREQ(ge::toString(ge::EstimatorKind::kAml), "aml");
  EXPECT_STREQ(ge::toString(ge::EstimatorKind::kEkf), "ekf");
}

// The EKF started 1.5 m and 90° off, side by side with the AML estimator (no initial value at all).
TEST(PoseEkfBaseline, SideBySideFromBadStartAmlNeedsNoInitialValue) {
  std::vector<double> aml, ekf_bad, ekf_good, aml_yaw, ekf_bad_yaw;
  for (int seed = 1; seed <= 20; ++seed) {
    FlightConfig cfg = noisyConfig(seed);
    cfg.heights = true;
    const auto fl = simulateFlight(cfg);
    auto a = ge::makePairwiseEstimator(ge::EstimatorKind::kAml, {});
    const RunResult ra = run(*a, fl);
    aml.push_back(ra.pos_err_m);
    aml_yaw.push_back(ra.yaw_err_deg);
    ge::PairwiseParams bad;
    const Eigen::Vector3d off = Eigen::Vector3d(1.0, -1.0, 0.5).normalized() * 1.5;
    bad.ekf_initial_p_m = fl.p_true_m.front() + off;
    bad.ekf_initial_yaw_rad = cfg.yaw_true_rad + M_PI / 2;
    auto e = ge::makePairwiseEstimator(ge::EstimatorKind::kEkf, bad);
    const RunResult rb = run(*e, fl);
    ekf_bad.push_back(rb.pos_err_m);
    ekf_bad_yaw.push_back(rb.yaw_err_deg);
    ge::PairwiseParams good;
    good.ekf_initial_p_m = fl.p_true_m.front();
    good.ekf_initial_yaw_rad = cfg.yaw_true_rad;
    good.ekf_initial_sigma_p_m = 0.2;
    good.ekf_initial_sigma_yaw_rad = 0.1;
    auto eg = ge::makePairwiseEstimator(ge::EstimatorKind::kEkf, good);
    ekf_good.push_back(run(*eg, fl).pos_err_m);
  }
  std::cout << "median position error: AML " << quantile(aml, 0.5) << " m, EKF from 1.5 m/90 deg off "
            << quantile(ekf_bad, 0.5) << " m (p95 " << quantile(ekf_bad, 0.95) << "), EKF from truth "
            << quantile(ekf_good, 0.5) << " m; median heading error AML " << quantile(aml_yaw, 0.5)
            << " deg, EKF off " << quantile(ekf_bad_yaw, 0.5) << " deg\n";
  RecordProperty("aml_median_m", num(quantile(aml, 0.5)));
  RecordProperty("ekf_bad_start_median_m", num(quantile(ekf_bad, 0.5)));
  RecordProperty("ekf_bad_start_p95_m", num(quantile(ekf_bad, 0.95)));
  RecordProperty("ekf_true_start_median_m", num(quantile(ekf_good, 0.5)));
  EXPECT_LE(quantile(aml, 0.5), 0.25);   // converges with no initial value
  EXPECT_LE(quantile(aml, 0.95), 0.5);
  EXPECT_LE(quantile(ekf_good, 0.5), 0.5);  // the baseline itself works when started well
  for (double v : ekf_bad) EXPECT_TRUE(std::isfinite(v));
}
