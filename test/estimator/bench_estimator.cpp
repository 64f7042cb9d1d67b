// Google Benchmark of the estimator library (not a ctest): trilateration per solve, pose update, full
// heading solve, and the closed-form heading recursion against the brute-force one.
#include <benchmark/benchmark.h>

#include <random>

#include "estimator/pose_estimator.hpp"
#include "estimator/trilateration.hpp"
#include "flight_sim.hpp"

namespace ge = glint::estimator;

namespace {

struct TrilatProblem {
  std::vector<Eigen::Vector3d> anchors;
  std::vector<std::vector<double>> ranges;  // several noisy draws
};

TrilatProblem makeProblem(int n) {
  std::mt19937_64 rng(42 + n);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.1);
  TrilatProblem pr;
  for (int k = 0; k < n; ++k) pr.anchors.emplace_back(10.0 * u(rng), 8.0 * u(rng), 3.0 * u(rng));
  const Eigen::Vector3d p(4.0, 3.5, 1.2);
  for (int t = 0; t < 64; ++t) {
    std::vector<double> d;
    for (const auto& a : pr.anchors) d.push_back((p - a).norm() + noise(rng));
    pr.ranges.push_back(d);
  }
  return pr;
}

void BM_Trilaterate(benchmark::State& st, ge::TrilaterationMethod m) {
  const TrilatProblem pr = makeProblem(static_cast<int>(st.range(0)));
  ge::TrilaterationOptions opt;
  opt.method = m;
  size_t k = 0;
  for (auto _ : st) {
    auto r = ge::trilaterate(pr.anchors, pr.ranges[k++ & 63], opt);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK_CAPTURE(BM_Trilaterate, aml, ge::TrilaterationMethod::kAml)->Arg(4)->Arg(8)->Arg(16);
BENCHMARK_CAPTURE(BM_Trilaterate, dos, ge::TrilaterationMethod::kDos)->Arg(4)->Arg(8)->Arg(16);
BENCHMARK_CAPTURE(BM_Trilaterate, ml, ge::TrilaterationMethod::kMl)->Arg(4)->Arg(8)->Arg(16);

// The solvers alone, without the mirror/degeneracy classification of trilaterate().
void BM_TrilaterateCore(benchmark::State& st, int which) {
  const TrilatProblem pr = makeProblem(static_cast<int>(st.range(0)));
  size_t k = 0;
  for (auto _ : st) {
    const auto& d = pr.ranges[k++ & 63];
    if (which == 0) benchmark::DoNotOptimize(ge::trilaterateAml(pr.anchors, d));
    if (which == 1) benchmark::DoNotOptimize(ge::trilaterateDos(pr.anchors, d));
    if (which == 2) benchmark::DoNotOptimize(ge::refineMl(pr.anchors, d, *ge::trilaterateAml(pr.anchors, d)));
  }
}
BENCHMARK_CAPTURE(BM_TrilaterateCore, aml, 0)->Arg(4)->Arg(8)->Arg(16);
BENCHMARK_CAPTURE(BM_TrilaterateCore, dos, 1)->Arg(4)->Arg(8)->Arg(16);
BENCHMARK_CAPTURE(BM_TrilaterateCore, aml_then_ml, 2)->Arg(4)->Arg(8)->Arg(16);

glint::test::Flight benchFlight(double duration_s) {
  glint::test::FlightConfig cfg;
  cfg.seed = 3;
  cfg.duration_s = duration_s;
  cfg.sigma_range_m = 0.1;
  cfg.sigma_vel_mps = 0.05;
  cfg.yaw_true_rad = 1.234;
  cfg.heights = true;
  return glint::test::simulateFlight(cfg);
}

void BM_PoseUpdate(benchmark::State& st) {
  const auto fl = benchFlight(600.0);
  ge::AmlPoseEstimator est;
  size_t k = 0;
  double t_off = 0.0;
  for (auto _ : st) {
    ge::RangeStep s = fl.steps[k];
    s.t_s += t_off;
    benchmark::DoNotOptimize(est.update(s, nullptr));
    if (++k == fl.steps.size()) {
      k = 0;
      t_off += fl.steps.back().t_s + 0.1;
    }
  }
}
BENCHMARK(BM_PoseUpdate);

// estimate() again and again on one history: after the first call the heading is tracked from the
// last solution (the full solve over the heading grid is bench_scale's BM_HeadingFullSolve).
void BM_PoseEstimateTracking(benchmark::State& st) {
  const auto fl = benchFlight(30.0);
  ge::PairwiseParams params;
  params.heading_grid = static_cast<int>(st.range(0));
  ge::AmlPoseEstimator est(params);
  for (const auto& s : fl.steps) est.update(s, nullptr);
  for (auto _ : st) benchmark::DoNotOptimize(est.estimate());
}
BENCHMARK(BM_PoseEstimateTracking)->Arg(360)->Unit(benchmark::kMicrosecond);

// Brute force: one (Q, c, e) per heading, updated each step; cost grows with the number of headings.
void BM_BruteForceUpdate(benchmark::State& st) {
  const auto fl = benchFlight(600.0);
  const int n = static_cast<int>(st.range(0));
  std::vector<double> yaws;
  for (int g = 0; g < n; ++g) yaws.push_back(2.0 * M_PI * g / n);
  ge::BruteForceHeadingRecursion bf(yaws, 15.0);
  bf.start(0.0, fl.steps[0].range_m);
  size_t k = 1;
  double t = 0.0;
  for (auto _ : st) {
    const auto& s = fl.steps[k];
    t += 0.1;
    bf.step(t, s.v_i_mps * 0.1, s.v_j_mps * 0.1, s.range_m);
    if (++k == fl.steps.size()) k = 1;
  }
}
BENCHMARK(BM_BruteForceUpdate)->Arg(36)->Arg(360)->Arg(3600);

// Closed form: the same per-update cost whatever the heading resolution (the grid only enters estimate()).
void BM_ClosedFormUpdate(benchmark::State& st) {
  const auto fl = benchFlight(600.0);
  ge::PairwiseParams params;
  params.heading_grid = static_cast<int>(st.range(0));
  params.outlier_gate_sigma = 0.0;
  ge::AmlPoseEstimator est(params);
  size_t k = 0;
  double t_off = 0.0;
  for (auto _ : st) {
    ge::RangeStep s = fl.steps[k];
    s.t_s += t_off;
    est.update(s, nullptr);
    if (++k == fl.steps.size()) {
      k = 0;
      t_off += fl.steps.back().t_s + 0.1;
    }
  }
}
BENCHMARK(BM_ClosedFormUpdate)->Arg(36)->Arg(360)->Arg(3600);

// One heading's inner solve (Q, c, e rebuilt from the closed form + the exact QCQP).
void BM_PoseSolveOneHeading(benchmark::State& st) {
  const auto fl = benchFlight(30.0);
  ge::AmlPoseEstimator est;
  for (const auto& s : fl.steps) est.update(s, nullptr);
  double yaw = 0.0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(est.solveAt(yaw));
    yaw += 0.0174533;
  }
}
BENCHMARK(BM_PoseSolveOneHeading);

}  // namespace

BENCHMARK_MAIN();
