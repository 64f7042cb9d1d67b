// Speed of the rendered UV camera: one 752x480 frame with 4 transmitters in view (Release, one
// core). The renderer must hold the camera's 60 Hz (<= 16 ms a frame); the target is <= 3 ms.
// And what --camera-capture adds per rendered frame (sim/camera_capture).
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/camera_capture.hpp"
#include "sim/camera_renderer.hpp"
#include "vision/ocam_model.hpp"

using namespace glint::sim;

namespace {

const char* kCalib = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";

std::vector<TransmitterState> fourTransmitters() {
  std::vector<TransmitterState> tx;
  const double ranges[4] = {3.0, 6.0, 10.0, 15.0}, az[4] = {-0.8, -0.2, 0.3, 0.9};
  for (int i = 0; i < 4; ++i) {
    TransmitterState t;
    t.id = i;
    t.pose.position_m = {ranges[i] * std::cos(az[i]), ranges[i] * std::sin(az[i]), 1.2 + 0.3 * i};
    t.pose.yaw_rad = 0.7 * i;
    tx.push_back(t);
  }
  return tx;
}

void runBench(benchmark::State& state, CameraRenderConfig cfg) {
  const auto model = glint::vision::OcamModel::fromFile(kCalib);
  cfg.lamps.push_back({Eigen::Vector3d(7.0, -4.0, 3.2), 6.0, true});
  cfg.lamps.push_back({Eigen::Vector3d(5.0, 3.5, 2.8), 4.0, true});
  cfg.markers = MarkerLayout::arms(4, 0.35, 0.0, /*isotropic=*/true);  // all 16 LEDs facing the camera
  CameraRenderer r(model, cfg);  // no blink codes: every LED lit, the worst case
  BodyPose o;
  o.position_m = {0.0, 0.0, 1.3};
  auto tx = fourTransmitters();
  RenderedFrame f;
  std::int64_t k = 0;
  for (auto _ : state) {
    r.render(o, tx, k, f);
    k = (k + 1) % 64;
    benchmark::DoNotOptimize(f.image.data);
  }
  // What the last frame held: lit LEDs and reflections with a visible peak.
  int leds = 0, reflections = 0;
  for (const auto& s : f.spots) {
    if (!s.lit || s.peak_dn < 1.0) continue;
    leds += s.kind == SpotKind::Led;
    reflections += s.kind == SpotKind::Reflection;
  }
  state.counters["leds"] = leds;
  state.counters["reflections"] = reflections;
}

void BM_RenderFrame4TxPvc(benchmark::State& state) { runBench(state, CameraRenderConfig{}); }

void BM_RenderFrame4TxRoughWaterSun(benchmark::State& state) {
  CameraRenderConfig cfg;
  cfg.surface = SurfaceConfig::waterRough();
  cfg.sun.enabled = true;
  cfg.sun.azimuth_rad = 0.5;
  cfg.sun.elevation_rad = 0.3;
  runBench(state, cfg);
}

// glint-sim-agent --camera-capture's cost per rendered frame: FFV1 encode and the CSV row.
void BM_CaptureWriteFrame(benchmark::State& state) {
  const auto model = glint::vision::OcamModel::fromFile(kCalib);
  CameraRenderConfig cfg;
  cfg.markers = MarkerLayout::arms(4, 0.35, 0.0, /*isotropic=*/true);
  CameraRenderer r(model, cfg);
  BodyPose o;
  o.position_m = {0.0, 0.0, 1.3};
  const auto tx = fourTransmitters();
  std::vector<RenderedFrame> frames(8);
  for (std::size_t k = 0; k < frames.size(); ++k) r.render(o, tx, static_cast<std::int64_t>(k), frames[k]);
  const std::string dir = "/tmp/glint_bench_capture_" + std::to_string(::getpid());
  {
    CameraCapture capture(dir, 0, 60.0, cv::Size(model.width(), model.height()));
    std::int64_t k = 0;
    for (auto _ : state) {
      capture.write(frames[static_cast<std::size_t>(k % 8)].image, {k, k * 16667, 1.3, 0.001 * k, -0.002});
      ++k;
    }
    state.counters["failures"] = static_cast<double>(capture.writeFailures());
  }
  std::filesystem::remove_all(dir);
}

}  // namespace

BENCHMARK(BM_CaptureWriteFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderFrame4TxPvc)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_RenderFrame4TxRoughWaterSun)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
