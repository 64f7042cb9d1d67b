// The camera driver's own cost per 752 x 480 frame (decode of a lossless FFV1 video, grey
// conversion, packing into an image_t and its LCM encoding) beside the detector's on the same
// frames (DetectorFrontEnd::process, what --detect adds per frame); with --frames, the same read
// with each frame's row from the frames CSV, and the CSV's parse and check per row (at start).
#include <benchmark/benchmark.h>

#include <glint/image_t.hpp>

#include <unistd.h>

#include <cmath>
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

// n rows as glint-sim-agent --camera-capture writes them (%.17g doubles).
std::string framesCsv(int n, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fprintf(f, "%s\n", glint::agents::kFramesCsvHeader);
  for (int k = 0; k < n; ++k)
    std::fprintf(f, "%d,%lld,%.17g,%.17g,%.17g\n", k, static_cast<long long>(std::llround(k * 1e6 / 60.0)),
                 1.25 + 0.02 * std::sin(k * 0.01), 0.003 * std::sin(k * 0.37), -0.002 * std::cos(k * 0.23));
  std::fclose(f);
  return path;
}

const std::string& framesCsvPath() {
  static const std::string p = framesCsv(kFrames, "/tmp/glint_bench_camera_" + std::to_string(::getpid()) + ".csv");
  return p;
}

std::unique_ptr<glint::agents::CameraDriver> openDriver(bool with_frames = false) {
  glint::agents::CameraDriverConfig c;
  c.source = videoPath();
  c.fast = true;
  if (with_frames) c.frames_csv = framesCsvPath();
  else c.start_utime = 0;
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

// The same read with --frames: index, time and attitude from the CSV's row.
void BM_DriverDecodeWithFramesCsv(benchmark::State& state) {
  auto driver = openDriver(true);
  glint::agents::DriverFrame f;
  for (auto _ : state) {
    if (driver->read(&f) != glint::agents::ReadResult::kFrame) {
      state.PauseTiming();
      driver = openDriver(true);
      state.ResumeTiming();
      driver->read(&f);
    }
    benchmark::DoNotOptimize(f.attitude->height_m);
  }
}
BENCHMARK(BM_DriverDecodeWithFramesCsv)->Unit(benchmark::kMicrosecond);

// The frames CSV's parse and checks (once at start), per row: one minute of 60 Hz rows.
void BM_FramesCsvParsePerRow(benchmark::State& state) {
  const std::string path = framesCsv(3600, "/tmp/glint_bench_camera_minute_" + std::to_string(::getpid()) + ".csv");
  for (auto _ : state) {
    const auto rows = glint::agents::readFramesCsv(path);
    benchmark::DoNotOptimize(rows.data());
  }
  state.SetItemsProcessed(state.iterations() * 3600);
  std::remove(path.c_str());
}
BENCHMARK(BM_FramesCsvParsePerRow)->Unit(benchmark::kMillisecond);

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
  std::remove(framesCsvPath().c_str());
  return 0;
}
