// Google Benchmark: camera model and per-frame detection on 752x480 mono8 frames.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>

#include "test_data.hpp"
#include "vision/blink_code.hpp"
#include "vision/blob.hpp"
#include "vision/detector.hpp"
#include "vision/ocam_model.hpp"

using namespace glint::vision;
namespace fs = std::filesystem;

namespace {

const OcamModel& model() {
  // The default calibration shipped in config/ (a copy of the shared one).
  static const OcamModel m = [] {
    return OcamModel::fromFile(GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt");
  }();
  return m;
}

// A frame with dark-current noise (below threshold) and `n` LEDs with reflections.
cv::Mat syntheticFrame(int n, const std::vector<bool>& lit, std::uint32_t seed) {
  cv::Mat img(480, 752, CV_8UC1);
  cv::setRNGSeed(static_cast<int>(seed));
  cv::randu(img, 0, 25);
  for (int i = 0; i < n; ++i) {
    if (!lit[static_cast<std::size_t>(i)]) continue;
    const cv::Point d(80 + 150 * i, 150 + 10 * i), r(80 + 150 * i, 300 + 10 * i);
    cv::circle(img, d, 2, cv::Scalar(220), cv::FILLED);
    cv::ellipse(img, r, cv::Size(3, 9), 0, 0, 360, cv::Scalar(50), cv::FILLED);
    cv::ellipse(img, r, cv::Size(2, 4), 0, 0, 360, cv::Scalar(140), cv::FILLED);
  }
  return img;
}

void BM_Cam2World(benchmark::State& st) {
  const OcamModel& m = model();
  double r = 0, c = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(m.cam2world(r, c));
    r = r >= 479 ? 0 : r + 1.37;
    c = c >= 751 ? 0 : c + 2.11;
  }
}
BENCHMARK(BM_Cam2World);

void BM_World2Cam(benchmark::State& st) {
  const OcamModel& m = model();
  std::vector<Eigen::Vector3d> dirs;
  for (int r = 0; r < 480; r += 16)
    for (int c = 0; c < 752; c += 16) dirs.push_back(m.cam2world(r, c));
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(m.world2cam(dirs[i]));
    i = i + 1 == dirs.size() ? 0 : i + 1;
  }
}
BENCHMARK(BM_World2Cam);

void BM_BinarizeCCL_RealFrame(benchmark::State& st) {
  const fs::path p = glint::test::sharedDataDir() / "uv-led-grid" / "image_01.jpg";
  if (!fs::exists(p)) {
    st.SkipWithError(glint::test::missingShared(p).c_str());
    return;
  }
  const cv::Mat img = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  BlobExtractor ex;
  std::vector<Blob> blobs;
  for (auto _ : st) {
    ex.extract(img, 50, blobs);
    benchmark::DoNotOptimize(blobs.data());
  }
  st.counters["blobs"] = static_cast<double>(blobs.size());
}
BENCHMARK(BM_BinarizeCCL_RealFrame)->Unit(benchmark::kMicrosecond);

void BM_BinarizeCCL_Synthetic(benchmark::State& st) {
  const cv::Mat img = syntheticFrame(4, {true, true, true, true}, 1);
  BlobExtractor ex;
  std::vector<Blob> blobs;
  for (auto _ : st) {
    ex.extract(img, 40, blobs);
    benchmark::DoNotOptimize(blobs.data());
  }
  st.counters["blobs"] = static_cast<double>(blobs.size());
}
BENCHMARK(BM_BinarizeCCL_Synthetic)->Unit(benchmark::kMicrosecond);

// Detection + sun check + background + tracking + ids + pairing + extents, 4 transmitters
// blinking 8-bit codes with their reflections, through the camera model.
void BM_DetectorFrame(benchmark::State& st) {
  const CodeSet codes = CodeSet::generate(8, 2, 8, 3, 3);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < codes.length(); ++k) {
    std::vector<bool> lit;
    for (int t = 0; t < 4; ++t) lit.push_back(codes.code(t)[static_cast<std::size_t>(k)]);
    frames.push_back(syntheticFrame(4, lit, static_cast<std::uint32_t>(k)));
  }
  DetectorConfig cfg;
  cfg.threshold = 40;
  Detector det(cfg, &model(), &codes);
  std::int64_t k = 0;
  for (auto _ : st) {
    const auto& blobs = det.process(frames[static_cast<std::size_t>(k % codes.length())], k, 0.02, -0.01);
    benchmark::DoNotOptimize(blobs.data());
    ++k;
  }
}
BENCHMARK(BM_DetectorFrame)->Unit(benchmark::kMicrosecond);

// The hostile frame: 800 x 800 with a lit pixel every 4 px, 40000 blobs; the cap (max_blobs, 512
// by default) keeps tracking and pairing from going quadratic in them. Arg: max_blobs.
void BM_DetectorSpecks(benchmark::State& st) {
  cv::Mat img(800, 800, CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < 800; r += 4)
    for (int c = 0; c < 800; c += 4) img.at<std::uint8_t>(r, c) = 200;
  DetectorConfig cfg;
  cfg.max_blobs = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(detectSingleFrame(img, cfg).size());
}
BENCHMARK(BM_DetectorSpecks)->Arg(512)->Arg(4096)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
