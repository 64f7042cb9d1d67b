// Speed of the reflection estimator (Release, one core): the two cones + n = 1000 samples + the
// inlier test for one frame (target: <= 0.2 ms median, so a 60 Hz camera with several
// transmitters leaves time for the rest), and one particle-filter step.
// Run: ./build-refl/bin/bench_reflection --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>

#include "estimator/reflection.hpp"
#include "vision/camera_frames.hpp"
#include "vision/ocam_model.hpp"

namespace ge = glint::estimator;
namespace gv = glint::vision;
using Eigen::Vector3d;

namespace {

// A 10 m transmitter over a floor, through the real calibration (pixels -> bearings once).
ge::ReflectionMeasurement frame(double range_m) {
  static const auto model =
      gv::OcamModel::fromFile(std::string(GLINT_SOURCE_DIR) + "/config/cameras/calib_results_bf_uv_fe.txt");
  const double z_o = 1.25;
  const Vector3d t(range_m, 0.5, 0.25), mir(t.x(), t.y(), -2 * z_o - t.z());
  const auto d = gv::gravityToPixel(model, t, 0, 0);
  const auto r = gv::gravityToPixel(model, mir, 0, 0);
  ge::ReflectionMeasurement m;
  m.z_o_m = z_o;
  m.direct = gv::pixelToGravity(model, d.x(), d.y(), 0, 0);
  m.has_reflection = true;
  m.reflection = gv::pixelToGravity(model, r.x(), r.y(), 0, 0);
  m.has_extents = true;
  m.reflection_v = gv::pixelToGravity(model, r.x() + 4, r.y(), 0, 0);
  m.reflection_h = gv::pixelToGravity(model, r.x(), r.y() + 1, 0, 0);
  return m;
}

void BM_ConesSamplesInliers(benchmark::State& state) {
  const auto m = frame(static_cast<double>(state.range(0)));
  const auto params = ge::ReflectionParams::indoor();
  std::mt19937_64 rng(1);
  std::vector<Eigen::Vector3d> inliers;
  inliers.reserve(params.samples);
  int n = 0;
  for (auto _ : state) {
    const auto cones = ge::buildCones(m, params);
    n = ge::sampleInliers(*cones, params.samples, rng, &inliers);
    benchmark::DoNotOptimize(inliers.data());
  }
  state.counters["inliers"] = n;
}
BENCHMARK(BM_ConesSamplesInliers)->Arg(5)->Arg(10)->Unit(benchmark::kMicrosecond);

// One full frame of the filter: cones, samples, inliers, predict, Cauchy update, resampling.
void BM_FilterStep(benchmark::State& state) {
  const auto m = frame(10.0);
  ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, 1);
  double t = 0;
  for (int k = 0; k < 30; ++k) est.update(t += 1.0 / 60, m);
  for (auto _ : state) benchmark::DoNotOptimize(est.update(t += 1.0 / 60, m));
}
BENCHMARK(BM_FilterStep)->Unit(benchmark::kMicrosecond);

// A frame without a reflection: predict + the weak direct-bearing update.
void BM_FilterStepDirectOnly(benchmark::State& state) {
  auto m = frame(10.0);
  ge::ReflectionEstimator est(ge::ReflectionParams::indoor(), {}, 1);
  double t = 0;
  for (int k = 0; k < 30; ++k) est.update(t += 1.0 / 60, m);
  m.has_reflection = false;
  for (auto _ : state) benchmark::DoNotOptimize(est.update(t += 1.0 / 60, m));
}
BENCHMARK(BM_FilterStepDirectOnly)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
