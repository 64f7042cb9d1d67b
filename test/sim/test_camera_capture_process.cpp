// The simulated camera's lossless capture as processes, over udpm inside a private network
// namespace: glint-sim (reflection-indoor) + glint-sim-agent --camera-capture DIR for a few
// simulated seconds, the BLOBS_0 the agent published recorded; then glint-camera --source
// DIR/camera_0.mkv --frames DIR/camera_0.csv --detect --fast with the scenario's calibration and
// detector settings publishes the same BLOBS_0, frame for frame and bit for bit. And the same
// capture re-encoded as H.264: how far its blobs are from the lossless ones (printed, bounded).
#include <gtest/gtest.h>

#include <glint/blob_observation_t.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "../runtime/process_harness.hpp"
#include "agents/camera_driver.hpp"
#include "runtime/bus.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"

using glint::blob_observation_t;
using glint::testing::Child;
using glint::testing::Heartbeats;
using glint::testing::InNamespace;
using glint::testing::spinUntil;
using namespace std::chrono_literals;

namespace {

constexpr const char* kScenario = "reflection-indoor";
constexpr double kSimSeconds = 3.0;

std::string num17(double v) {
  char t[40];
  std::snprintf(t, sizeof(t), "%.17g", v);
  return t;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

std::vector<std::uint8_t> encoded(const blob_observation_t& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// Runs glint-sim + glint-sim-agent --camera-capture dir for kSimSeconds, then stops the agent
// with stop_signal; the agent's BLOBS_0.
std::vector<blob_observation_t> captureRun(const std::string& dir, const std::string& log_base, int stop_signal) {
  glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
  std::vector<blob_observation_t> blobs;
  bus.subscribe<blob_observation_t>("BLOBS_0", [&](const blob_observation_t& m, const std::string&) {
    blobs.push_back(m);
  }, 20000);
  Heartbeats agent_beats(bus, "STATUS_AGENT_0");
  Child agent({glint::testing::binDir() + "/glint-sim-agent", "--id", "0", "--lcm-url", glint::testing::kTestLcmUrl,
               "--scenario", kScenario, "--camera-capture", dir},
              log_base + "_agent.log");
  EXPECT_TRUE(agent_beats.awaitCount(1, 5000ms)) << "no agent heartbeat\n" << agent.output();
  Child sim({glint::testing::binDir() + "/glint-sim", "--lcm-url", glint::testing::kTestLcmUrl, "--scenario", kScenario,
             "--duration", num17(kSimSeconds)},
            log_base + "_sim.log");
  EXPECT_TRUE(spinUntil(bus, [&] { return !sim.alive(); }, 30000ms)) << "the simulator did not finish\n" << sim.output();
  EXPECT_EQ(sim.exitCode(), 0) << sim.output();
  spinUntil(bus, [] { return false; }, 300ms);  // the last frames
  agent.signal(stop_signal);  // a normal stop: the capture is closed on the way out
  EXPECT_EQ(agent.waitExit(3000ms), 0) << agent.output();
  spinUntil(bus, [] { return false; }, 200ms);
  EXPECT_NE(agent.output().find("frames written"), std::string::npos) << agent.output();
  return blobs;
}

struct CameraRun {
  std::vector<blob_observation_t> blobs;
  std::string output;
  int exit_code = -1;
};

// glint-camera --detect on a capture, with the scenario's calibration and detector settings (the
// values simulatedCameraFactory gives the agent's front end).
CameraRun detectRun(const std::string& video, const std::string& csv, const std::string& log) {
  const auto scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath(kScenario));
  const auto& c = scenario.camera;
  glint::runtime::LcmBus bus(glint::testing::kTestLcmUrl);
  CameraRun run;
  bus.subscribe<blob_observation_t>("BLOBS_0", [&](const blob_observation_t& m, const std::string&) {
    run.blobs.push_back(m);
  }, 20000);
  Child camera({glint::testing::binDir() + "/glint-camera", "--id", "0", "--lcm-url", glint::testing::kTestLcmUrl,
                "--source", video, "--frames", csv, "--detect", "--fast", "--calib",
                glint::sim::calibrationPath(c.calibration), "--threshold", std::to_string(c.threshold), "--sigma",
                std::to_string(c.sigma), "--camera-pitch", num17(c.mount_pitch_rad)},
               log);
  EXPECT_TRUE(spinUntil(bus, [&] { return !camera.alive(); }, 30000ms)) << camera.output();
  spinUntil(bus, [] { return false; }, 300ms);
  run.exit_code = camera.exitCode();
  run.output = camera.output();
  return run;
}

int videoFrames(const std::string& path) {
  cv::VideoCapture in(path, cv::CAP_FFMPEG);
  cv::Mat m;
  int n = 0;
  while (in.read(m)) ++n;
  return n;
}

// x264 writes its options into the stream: the rate control part of them, else "unknown".
std::string encoderSettings(const std::string& path) {
  const std::string bytes = glint::testing::readFile(path);
  const auto at = bytes.find("x264 - core");
  if (at == std::string::npos) return "unknown (not x264)";
  const auto end = bytes.find('\0', at);
  const std::string text = bytes.substr(at, std::min<std::size_t>(end - at, 2000));
  std::string out = text.substr(0, text.find(" - H.264"));
  for (const char* key : {" rc=", " crf=", " bitrate=", " bframes=", " keyint="}) {
    const auto k = text.find(key);
    if (k != std::string::npos) out += text.substr(k, text.find(' ', k + 1) - k);
  }
  return out;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

TEST_F(InNamespace, GlintCameraOnTheSimAgentsLosslessCaptureGivesItsBlobs) {
  const std::string dir = ::testing::TempDir() + "/glint_capture_lossless_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  const auto live = captureRun(dir, logPath("capture_lossless"), SIGTERM);
  const std::string video = dir + "/camera_0.mkv", csv = dir + "/camera_0.csv";
  // Complete after a normal stop: every rendered frame's row, and as many frames in the video.
  const auto rows = glint::agents::readFramesCsv(csv);
  ASSERT_GE(live.size(), 100u);
  ASSERT_EQ(rows.size(), live.size());
  EXPECT_EQ(videoFrames(video), static_cast<int>(rows.size()));

  const auto replay = detectRun(video, csv, logPath("capture_lossless_camera"));
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_EQ(replay.output.find("extra"), std::string::npos) << replay.output;
  EXPECT_EQ(replay.output.find("missing"), std::string::npos) << replay.output;
  ASSERT_EQ(replay.blobs.size(), live.size());
  int blobs = 0, identified = 0;
  for (std::size_t k = 0; k < live.size(); ++k) {
    const auto& a = live[k];
    const auto& b = replay.blobs[k];
    EXPECT_EQ(a.utime, rows[k].utime_us);
    EXPECT_EQ(b.utime, a.utime) << "frame " << k;
    EXPECT_EQ(b.sender_id, a.sender_id);
    EXPECT_EQ(b.camera_id, a.camera_id);
    EXPECT_EQ(b.image_height_px, a.image_height_px);
    EXPECT_EQ(b.image_width_px, a.image_width_px);
    EXPECT_EQ(b.threshold, a.threshold);
    EXPECT_TRUE(sameBits(b.height_m, a.height_m)) << "frame " << k;
    EXPECT_TRUE(sameBits(b.roll_rad, a.roll_rad)) << "frame " << k;
    EXPECT_TRUE(sameBits(b.pitch_rad, a.pitch_rad)) << "frame " << k;
    ASSERT_EQ(b.num_blobs, a.num_blobs) << "frame " << k;
    for (int j = 0; j < a.num_blobs; ++j) {
      const auto& x = a.blobs[static_cast<std::size_t>(j)];
      const auto& y = b.blobs[static_cast<std::size_t>(j)];
      EXPECT_TRUE(sameBits(y.row_px, x.row_px) && sameBits(y.col_px, x.col_px)) << "frame " << k << " blob " << j;
      EXPECT_EQ(y.area_px, x.area_px);
      EXPECT_EQ(y.box_row_px, x.box_row_px);
      EXPECT_EQ(y.box_col_px, x.box_col_px);
      EXPECT_EQ(y.box_height_px, x.box_height_px);
      EXPECT_EQ(y.box_width_px, x.box_width_px);
      EXPECT_EQ(y.blob_class, x.blob_class);
      EXPECT_EQ(y.transmitter_id, x.transmitter_id);
      EXPECT_TRUE(sameBits(y.extent_v_px, x.extent_v_px) && sameBits(y.extent_h_px, x.extent_h_px));
      identified += x.transmitter_id >= 0;
    }
    EXPECT_EQ(encoded(b), encoded(a)) << "frame " << k;  // and nothing else differs
    blobs += a.num_blobs;
  }
  EXPECT_GT(blobs, static_cast<int>(live.size()) / 2);  // the transmitter 2 m ahead and its reflection
  EXPECT_GT(identified, 0);
  std::printf("lossless capture: %zu frames, %d blobs (%d identified) identical to the agent's\n", live.size(), blobs,
              identified);
  std::filesystem::remove_all(dir);
}

TEST_F(InNamespace, H264CaptureBlobsAgainstTheLosslessOnes) {
  const std::string dir = ::testing::TempDir() + "/glint_capture_h264_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  // The encoder first: no H.264 writer here, nothing to measure.
  struct Format {
    const char* fourcc;
    const char* extension;
  };
  const Format formats[] = {{"avc1", ".mp4"}, {"H264", ".mkv"}, {"X264", ".mkv"}};
  std::filesystem::create_directories(dir);
  std::string h264, used;
  cv::VideoWriter writer;
  for (const auto& f : formats) {
    const std::string path = dir + "/camera_0_h264" + f.extension;
    if (writer.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(f.fourcc[0], f.fourcc[1], f.fourcc[2], f.fourcc[3]),
                    60.0, cv::Size(752, 480), {cv::VIDEOWRITER_PROP_IS_COLOR, 0})) {
      h264 = path;
      used = f.fourcc;
      break;
    }
  }
  if (h264.empty()) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "no H.264 encoder: this OpenCV's FFmpeg writes none of avc1/H264/X264";
  }

  const auto live = captureRun(dir, logPath("capture_h264"), SIGINT);
  const std::string video = dir + "/camera_0.mkv", csv = dir + "/camera_0.csv";
  ASSERT_GE(live.size(), 100u);
  ASSERT_EQ(glint::agents::readFramesCsv(csv).size(), live.size());  // complete after SIGINT too
  ASSERT_EQ(videoFrames(video), static_cast<int>(live.size()));
  // Re-encode the lossless capture frame by frame (OpenCV's FFmpeg defaults for the codec).
  {
    cv::VideoCapture in(video, cv::CAP_FFMPEG);
    ASSERT_TRUE(in.isOpened());
    cv::Mat raw, grey;
    std::string why;
    while (in.read(raw)) {
      ASSERT_TRUE(glint::agents::toMono8(raw, &grey, &why)) << why;
      writer.write(grey);
    }
    writer.release();
  }
  const auto lossy = detectRun(h264, csv, logPath("capture_h264_camera"));
  EXPECT_EQ(lossy.exit_code, 0) << lossy.output;
  ASSERT_EQ(lossy.blobs.size(), live.size()) << lossy.output;

  // Per frame: the lossy blobs matched to the lossless ones, nearest first within 5 px.
  constexpr double kGatePx = 5.0;
  int same_count = 0, lossless_blobs = 0, lossy_blobs = 0, matched = 0, lost = 0, gained = 0, same_id = 0;
  std::vector<double> dist_px;
  for (std::size_t k = 0; k < live.size(); ++k) {
    const auto& a = live[k];
    const auto& b = lossy.blobs[k];
    ASSERT_EQ(b.utime, a.utime);
    EXPECT_TRUE(sameBits(b.height_m, a.height_m) && sameBits(b.roll_rad, a.roll_rad) && sameBits(b.pitch_rad, a.pitch_rad));
    same_count += a.num_blobs == b.num_blobs;
    lossless_blobs += a.num_blobs;
    lossy_blobs += b.num_blobs;
    struct Pair {
      double d;
      int i, j;
    };
    std::vector<Pair> pairs;
    for (int i = 0; i < a.num_blobs; ++i)
      for (int j = 0; j < b.num_blobs; ++j) {
        const auto& x = a.blobs[static_cast<std::size_t>(i)];
        const auto& y = b.blobs[static_cast<std::size_t>(j)];
        const double d = std::hypot(x.row_px - y.row_px, x.col_px - y.col_px);
        if (d <= kGatePx) pairs.push_back({d, i, j});
      }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& p, const Pair& q) { return p.d < q.d; });
    std::vector<bool> used_a(static_cast<std::size_t>(a.num_blobs)), used_b(static_cast<std::size_t>(b.num_blobs));
    int m = 0;
    for (const auto& p : pairs) {
      if (used_a[static_cast<std::size_t>(p.i)] || used_b[static_cast<std::size_t>(p.j)]) continue;
      used_a[static_cast<std::size_t>(p.i)] = used_b[static_cast<std::size_t>(p.j)] = true;
      dist_px.push_back(p.d);
      same_id += a.blobs[static_cast<std::size_t>(p.i)].transmitter_id == b.blobs[static_cast<std::size_t>(p.j)].transmitter_id;
      ++m;
    }
    matched += m;
    lost += a.num_blobs - m;
    gained += b.num_blobs - m;
  }
  const double frames = static_cast<double>(live.size());
  const double same_share = same_count / frames;
  const double median_px = percentile(dist_px, 0.5), p95_px = percentile(dist_px, 0.95);
  const double max_px = dist_px.empty() ? NAN : *std::max_element(dist_px.begin(), dist_px.end());
  std::printf(
      "H.264 (%s, %s, %lld bytes) against lossless FFV1 (%lld bytes): %zu frames, same blob count in %.1f%%; "
      "blobs %d lossless, %d lossy, %d matched (<= %.0f px), %d lost, %d gained; centroid difference over matched: "
      "median %.4f px, 95th percentile %.4f px, max %.4f px; same transmitter id in %d of %d matched\n",
      used.c_str(), std::filesystem::path(h264).extension().c_str(),
      static_cast<long long>(std::filesystem::file_size(h264)), static_cast<long long>(std::filesystem::file_size(video)),
      live.size(), 100.0 * same_share, lossless_blobs, lossy_blobs, matched, kGatePx, lost, gained, median_px, p95_px,
      max_px, same_id, matched);
  std::printf("H.264 encoder settings: %s\n", encoderSettings(h264).c_str());
  // Bounds a little beyond what this encoder gives (docs/camera.md has the measured values).
  ASSERT_GT(lossless_blobs, 100);
  EXPECT_GE(same_share, 0.95);
  EXPECT_LE(median_px, 0.15);
  EXPECT_LE(p95_px, 0.5);
  EXPECT_LE(lost + gained, lossless_blobs / 20);
  std::filesystem::remove_all(dir);
}

TEST_F(InNamespace, SimAgentRefusesACaptureItCannotWrite) {
  const std::string file = ::testing::TempDir() + "/glint_capture_file_" + std::to_string(getpid());
  std::FILE* f = std::fopen(file.c_str(), "w");
  std::fclose(f);
  Child agent({glint::testing::binDir() + "/glint-sim-agent", "--id", "0", "--lcm-url", glint::testing::kTestLcmUrl,
               "--scenario", kScenario, "--camera-capture", file + "/capture"},
              logPath("capture_unwritable"));
  EXPECT_EQ(agent.waitExit(5000ms), 2) << agent.output();
  EXPECT_NE(agent.output().find("cannot create directory " + file + "/capture"), std::string::npos) << agent.output();
  std::remove(file.c_str());
}
