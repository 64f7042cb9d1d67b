// The camera driver's own cost per 752 x 480 frame (decode of a lossless FFV1 video, grey
// conversion, packing into an image_t and its LCM encoding) beside the detector's on the same
// frames (DetectorFrontEnd::process, what --detect adds per frame).
#include <benchmark/benchmark.h>

#include <glint/image_t.hpp>

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "agent_test_images.hpp"
#include "agents/camera_driver.hpp"
#include "agents/detector_front_end.hpp"
#include "camera_test_video.hpp"

namespace {

constexpr int kFrames = 64;

const std::vector<cv::Mat>& frames() {
  static const auto f = glint::testing::blinkingFrames(kFrames);
  return f;
}

const std::string& videoPath() {
  static const std::string p = glint::testing::writeLosslessVideo(
      "/tmp/glint_bench_camera_" + std::to_string(::getpid()), frames(), 60.0);
  return p;
}

std::unique_ptr<glint::agents::CameraDriver> openDriver() {
  glint::agents::CameraDriverConfig c;
  c.source = videoPath();
  c.fast = true;
  c.start_utime = 0;
  return std::make_unique<glint::agents::CameraDriver>(c);
}

// One frame read: decode + conversion (the driver's read).
void BM_DriverDecodeAndConvert(benchmark::State& state) {
  auto driver = openDriver();
  glint::agents::DriverFrame f;
  for (auto _ : state) {
    if (driver->read(&f) != glint::agents::ReadResult::kFrame) {
      state.PauseTiming();
      driver = openDriver();
      state.ResumeTiming();
      driver->read(&f);
    }
    benchmark::DoNotOptimize(f.mono8.data);
  }
}
BENCHMARK(BM_DriverDecodeAndConvert)->Unit(benchmark::kMicrosecond);

// Message packing: the frame as an image_t and its LCM encoding (what publish does).
void BM_DriverPackImage(benchmark::State& state) {
  std::vector<std::uint8_t> buffer;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto img = glint::agents::toImageMessage(frames()[k++ % kFrames], 1000, 1, 0);
    buffer.resize(static_cast<std::size_t>(img.getEncodedSize()));
    img.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
    benchmark::DoNotOptimize(buffer.data());
  }
}
BENCHMARK(BM_DriverPackImage)->Unit(benchmark::kMicrosecond);

// The whole driver path without --detect: read, convert, pack, encode.
void BM_DriverFrameTotal(benchmark::State& state) {
  auto driver = openDriver();
  glint::agents::DriverFrame f;
  std::vector<std::uint8_t> buffer;
  for (auto _ : state) {
    if (driver->read(&f) != glint::agents::ReadResult::kFrame) {
      state.PauseTiming();
      driver = openDriver();
      state.ResumeTiming();
      driver->read(&f);
    }
    const auto img = glint::agents::toImageMessage(f.mono8, f.utime, 1, 0);
    buffer.resize(static_cast<std::size_t>(img.getEncodedSize()));
    img.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
    benchmark::DoNotOptimize(buffer.data());
  }
}
BENCHMARK(BM_DriverFrameTotal)->Unit(benchmark::kMicrosecond);

// The detector on the same frames (in increasing frame index, as the driver hands them).
void BM_DetectorFrontEnd(benchmark::State& state) {
  glint::agents::DetectorFrontEnd fe(1, glint::testing::cameraDescription());
  std::int64_t k = 0;
  for (auto _ : state) {
    glint::agents::CameraImage ci;
    ci.frame_index = k;
    ci.utime = k * 16667;
    ci.image = frames()[static_cast<std::size_t>(k % kFrames)];
    ci.height_m = 1.5;
    ++k;
    const auto out = fe.process(ci);
    benchmark::DoNotOptimize(out.blobs.num_blobs);
  }
}
BENCHMARK(BM_DetectorFrontEnd)->Unit(benchmark::kMicrosecond);

// Grey conversion alone: FFmpeg hands 8-bit BGR, the detector wants mono8.
void BM_DriverConvertBgrToGrey(benchmark::State& state) {
  cv::Mat bgr, grey;
  cv::cvtColor(frames()[0], bgr, cv::COLOR_GRAY2BGR);
  std::string why;
  for (auto _ : state) {
    glint::agents::toMono8(bgr, &grey, &why);
    benchmark::DoNotOptimize(grey.data);
  }
}
BENCHMARK(BM_DriverConvertBgrToGrey)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::remove(videoPath().c_str());
  return 0;
}
