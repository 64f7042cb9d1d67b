// The camera driver (glint-camera) on lossless video files: every frame read back pixel exact at
// time index / fps; CAMERA_<id> images as glint-agent reads them; with --detect the blobs the
// in-process DetectorFrontEnd finds in the same frames, frame for frame; a missing device is a
// clear error (exit 2), a truncated file is counted and ends cleanly (exit 0).
#include <gtest/gtest.h>

#include <glint/blob_observation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/status_t.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "agent_test_images.hpp"
#include "agents/camera_driver.hpp"
#include "agents/detector_front_end.hpp"
#include "agents/onboard_camera.hpp"
#include "camera_test_video.hpp"
#include "runtime/process.hpp"

using glint::agents::CameraDriver;
using glint::agents::CameraDriverConfig;
using glint::agents::CameraProcess;
using glint::agents::CameraProcessSettings;
using glint::agents::DriverFrame;
using glint::agents::ReadResult;

namespace {

constexpr double kFps = 60.0;
constexpr int kFrames = 48;

std::string tempBase(const std::string& name) {
  return "/tmp/glint_test_camera_" + std::to_string(::getpid()) + "_" + name;
}

// The test video, written once per test binary and removed at its end.
struct RemoveAtExit {
  std::string path;
  ~RemoveAtExit() {
    if (!path.empty()) std::remove(path.c_str());
  }
};

const std::string& videoPath() {
  static RemoveAtExit cleanup;
  static const std::string path = [] {
    std::string fourcc;
    const std::string p = glint::testing::writeLosslessVideo(tempBase("video"), glint::testing::blinkingFrames(kFrames),
                                                             kFps, &fourcc);
    std::printf("test video: %s (%s)\n", p.c_str(), fourcc.c_str());
    cleanup.path = p;
    return p;
  }();
  return path;
}

const std::vector<cv::Mat>& frames() {
  static const auto f = glint::testing::blinkingFrames(kFrames);
  return f;
}

std::int64_t frameUtime(std::int64_t k, double fps = kFps) { return std::llround(static_cast<double>(k) * 1e6 / fps); }

CameraDriverConfig fileConfig(const std::string& path) {
  CameraDriverConfig c;
  c.source = path;
  c.fast = true;
  c.start_utime = 0;
  return c;
}

std::vector<std::uint8_t> encoded(const glint::blob_observation_t& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

int runMain(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return glint::agents::cameraMain(static_cast<int>(argv.size()), argv.data());
}

}  // namespace

TEST(CameraDriver, LosslessVideoReadsBackEveryFramePixelExactAtIndexOverFps) {
  ASSERT_FALSE(videoPath().empty()) << "this OpenCV writes none of FFV1, HFYU, MPNG";
  CameraDriver driver(fileConfig(videoPath()));
  EXPECT_DOUBLE_EQ(driver.accepted().fps, kFps);
  EXPECT_EQ(driver.accepted().width, 752);
  EXPECT_EQ(driver.accepted().height, 480);
  DriverFrame f;
  int n = 0;
  ReadResult r;
  while ((r = driver.read(&f)) == ReadResult::kFrame) {
    ASSERT_LT(n, kFrames);
    ASSERT_EQ(f.mono8.type(), CV_8UC1);
    ASSERT_EQ(f.mono8.size(), frames()[n].size());
    EXPECT_EQ(cv::norm(f.mono8, frames()[n], cv::NORM_INF), 0.0) << "frame " << n;
    EXPECT_EQ(f.index, n);
    EXPECT_EQ(f.utime, frameUtime(n));
    ++n;
  }
  EXPECT_EQ(r, ReadResult::kEnd);
  EXPECT_EQ(n, kFrames);
  const auto& c = driver.counts();
  EXPECT_EQ(c.frames, kFrames);
  EXPECT_EQ(c.drops, 0);
  EXPECT_EQ(c.read_failures, 0);
  EXPECT_EQ(c.missing_at_end, 0);
  EXPECT_EQ(driver.read(&f), ReadResult::kEnd);  // and stays ended
}

TEST(CameraDriver, FpsOptionSetsTheFrameTimesAndPacing) {
  CameraDriverConfig c = fileConfig(videoPath());
  c.fps = 400.0;
  c.fast = false;
  c.start_utime = 1000000;
  CameraDriver driver(c);
  const auto t0 = std::chrono::steady_clock::now();
  DriverFrame f;
  int n = 0;
  while (driver.read(&f) == ReadResult::kFrame) {
    EXPECT_EQ(f.utime, 1000000 + frameUtime(n, 400.0));
    ++n;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(n, kFrames);
  EXPECT_GE(s, (kFrames - 1) / 400.0 - 1e-3);  // read at its own pace, not faster
}

TEST(CameraDriver, TruncatedFileIsCountedAndEnds) {
  const std::string cut = glint::testing::truncatedCopy(videoPath(), 0.5);
  CameraDriver driver(fileConfig(cut));
  DriverFrame f;
  int n = 0;
  while (driver.read(&f) == ReadResult::kFrame) {
    if (n < kFrames) {
      EXPECT_EQ(f.utime, frameUtime(n));
    }
    ++n;
  }
  EXPECT_LT(n, kFrames);
  EXPECT_GT(n, 0);
  EXPECT_EQ(driver.counts().read_failures, 1);
  EXPECT_EQ(driver.counts().missing_at_end, kFrames - n);
  EXPECT_NE(driver.why().find("ended early"), std::string::npos) << driver.why();
  std::remove(cut.c_str());
}

TEST(CameraDriver, MissingSourcesAreClearErrors) {
  CameraDriverConfig c;
  c.source = "/dev/video97";
  try {
    CameraDriver d(c);
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/video97 does not exist"), std::string::npos) << e.what();
  }
  c.source = "/nonexistent/video.mkv";
  EXPECT_THROW(CameraDriver{c}, std::runtime_error);
  c.source = glint::testing::kCalib;  // a file, but no video (FFmpeg reads text as "tty" video)
  c.width = 752;                      // the size a calibration requires
  c.height = 480;
  try {
    CameraDriver d(c);
    ADD_FAILURE() << "opened a text file as video, backend " << d.accepted().backend << " fps " << d.accepted().fps
                  << " size " << d.accepted().width << "x" << d.accepted().height;
  } catch (const std::runtime_error&) {
  }
}

TEST(CameraDriver, GreyConversion) {
  std::string why;
  cv::Mat grey = frames()[3].clone(), out;
  ASSERT_TRUE(glint::agents::toMono8(grey, &out, &why));
  EXPECT_EQ(cv::norm(out, grey, cv::NORM_INF), 0.0);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);  // a mono sensor as BGR: back to the same values
  ASSERT_TRUE(glint::agents::toMono8(bgr, &out, &why));
  EXPECT_EQ(cv::norm(out, grey, cv::NORM_INF), 0.0);
  cv::Mat y10;
  grey.convertTo(y10, CV_16U, 4.0);  // 10-bit grey
  ASSERT_TRUE(glint::agents::toMono8(y10, &out, &why));
  EXPECT_LE(cv::norm(out, grey, cv::NORM_INF), 1.0);
  EXPECT_FALSE(glint::agents::toMono8(cv::Mat(4, 4, CV_32FC1), &out, &why));
  EXPECT_FALSE(why.empty());
}

TEST(CameraDriver, MonotonicTimestampsMapOntoTheWallClock) {
  timespec mono{};
  ::clock_gettime(CLOCK_MONOTONIC, &mono);
  const double ms = mono.tv_sec * 1e3 + mono.tv_nsec * 1e-6;
  EXPECT_NEAR(static_cast<double>(glint::agents::monotonicMsToWallUs(ms)),
              static_cast<double>(glint::runtime::wallClockMicros()), 5000.0);
}

TEST(CameraProcess, PublishesEveryFrameOnCameraChannelAsTheAgentReadsIt) {
  glint::runtime::ProcessOptions o;
  o.lcm_url = "memq://";
  o.id = 21;
  o.log_level = "warn";
  glint::runtime::Process process("glint-camera", o);
  std::vector<glint::image_t> images;
  process.bus().subscribe<glint::image_t>(
      "CAMERA_21", [&](const glint::image_t& m, const std::string&) { images.push_back(m); }, 4 * kFrames);
  CameraProcessSettings s;
  s.driver = fileConfig(videoPath());
  CameraProcess camera(process, s);
  EXPECT_EQ(process.run(), 0);  // the end of the file stops it cleanly
  glint::testing::drain(process.bus());
  ASSERT_EQ(static_cast<int>(images.size()), kFrames);
  for (int k = 0; k < kFrames; ++k) {
    const auto& m = images[static_cast<std::size_t>(k)];
    EXPECT_EQ(m.utime, frameUtime(k));
    EXPECT_EQ(m.sender_id, 21);
    EXPECT_EQ(m.pixel_format, glint::image_t::FORMAT_MONO8);
    ASSERT_EQ(m.width_px, 752);
    ASSERT_EQ(m.height_px, 480);
    const cv::Mat got(480, 752, CV_8UC1, const_cast<std::uint8_t*>(m.data.data()),
                      static_cast<std::size_t>(m.row_stride_bytes));
    EXPECT_EQ(cv::norm(got, frames()[static_cast<std::size_t>(k)], cv::NORM_INF), 0.0) << "frame " << k;
  }
  EXPECT_EQ(camera.counts().frames, kFrames);
  EXPECT_NE(camera.statusDetail().find("frames=48 drops=0 read_failures=0"), std::string::npos) << camera.statusDetail();

  // glint-agent --camera's source takes every one of them (format, size, order, frame rate).
  glint::agents::OnboardCameraConfig oc;
  oc.observer_id = 21;
  oc.frame_rate_hz = kFps;
  glint::agents::OnboardCamera agent_camera(glint::testing::cameraDescription(), oc);
  for (int k = 0; k <= kFrames; k += 4) agent_camera.addOdometry(glint::testing::odometry(frameUtime(k), 21));
  std::vector<std::int64_t> indices;
  for (const auto& m : images)
    EXPECT_EQ(agent_camera.addImage(m, [&](const glint::agents::CameraImage& f) { indices.push_back(f.frame_index); }), "");
  EXPECT_EQ(agent_camera.framesDelivered(), kFrames);
  EXPECT_EQ(agent_camera.imagesRefused(), 0);
  for (int k = 0; k < kFrames && k < static_cast<int>(indices.size()); ++k) EXPECT_EQ(indices[k], k);
}

TEST(CameraProcess, DetectPublishesTheInProcessFrontEndsBlobsFrameForFrame) {
  glint::runtime::ProcessOptions o;
  o.lcm_url = "memq://";
  o.id = 22;
  o.log_level = "warn";
  glint::runtime::Process process("glint-camera", o);
  std::vector<glint::blob_observation_t> got;
  process.bus().subscribe<glint::blob_observation_t>(
      "BLOBS_22", [&](const glint::blob_observation_t& m, const std::string&) { got.push_back(m); }, 4 * kFrames);
  bool images = false;
  process.bus().subscribe<glint::image_t>("CAMERA_22", [&](const glint::image_t&, const std::string&) { images = true; }, 8);
  CameraProcessSettings s;
  s.driver = fileConfig(videoPath());
  s.detect = true;
  s.calib = glint::testing::kCalib;
  s.level_height_m = 1.5;
  CameraProcess camera(process, s);
  EXPECT_EQ(process.run(), 0);
  glint::testing::drain(process.bus());
  EXPECT_FALSE(images);  // no image traffic with --detect

  auto desc = glint::testing::cameraDescription();
  desc.detector = s.detector;
  glint::agents::DetectorFrontEnd reference(22, desc);
  ASSERT_EQ(static_cast<int>(got.size()), kFrames);
  int with_blobs = 0, identified = 0;
  for (int k = 0; k < kFrames; ++k) {
    glint::agents::CameraImage ci;
    ci.frame_index = k;
    ci.utime = frameUtime(k);
    ci.image = frames()[static_cast<std::size_t>(k)];
    ci.height_m = 1.5;
    const auto want = reference.process(ci).blobs;
    EXPECT_EQ(encoded(got[static_cast<std::size_t>(k)]), encoded(want)) << "frame " << k;
    with_blobs += want.num_blobs > 0;
    for (const auto& b : want.blobs) identified += b.transmitter_id >= 0;
  }
  EXPECT_GT(with_blobs, kFrames / 2);  // most frames have a lit transmitter
  EXPECT_GT(identified, 0);        // and the blink codes were read
  std::printf("blob frames compared: %d, identified blobs: %d\n", kFrames, identified);
}

TEST(CameraMain, MissingDeviceExitsTwo) {
  EXPECT_EQ(runMain({"glint-camera", "--id", "23", "--source", "/dev/video97", "--lcm-url", "memq://", "--log-level",
                     "warn"}),
            2);
}

TEST(CameraMain, TruncatedFileIsCountedAndExitsZero) {
  const std::string cut = glint::testing::truncatedCopy(videoPath(), 0.5);
  EXPECT_EQ(runMain({"glint-camera", "--id", "24", "--source", cut, "--fast", "--lcm-url", "memq://", "--log-level",
                     "warn"}),
            0);
  EXPECT_EQ(runMain({"glint-camera", "--id", "25", "--source", cut, "--fast", "--detect", "--level-height", "1.5",
                     "--calib", glint::testing::kCalib, "--lcm-url", "memq://", "--log-level", "warn"}),
            0);
  std::remove(cut.c_str());
}

TEST(CameraProcess, HeartbeatCarriesTheCountsAndTheAcceptedSettings) {
  glint::runtime::ProcessOptions o;
  o.lcm_url = "memq://";
  o.id = 26;
  o.log_level = "warn";
  glint::runtime::Process process("glint-camera", o);
  std::vector<glint::status_t> beats;
  process.bus().subscribe<glint::status_t>(
      "STATUS_CAMERA_26", [&](const glint::status_t& m, const std::string&) { beats.push_back(m); }, 16);
  CameraProcessSettings s;
  s.driver = fileConfig(videoPath());
  s.driver.fast = false;
  s.driver.fps = 30.0;  // 48 frames: 1.6 s, so a running heartbeat comes in between
  CameraProcess camera(process, s);
  EXPECT_EQ(process.run(), 0);
  glint::testing::drain(process.bus());
  ASSERT_GE(beats.size(), 2u);
  EXPECT_EQ(beats.back().process, "glint-camera");
  EXPECT_EQ(beats.back().state, glint::status_t::STATE_STOPPING);
  EXPECT_NE(beats.back().detail.find("frames=48 drops=0 read_failures=0"), std::string::npos) << beats.back().detail;
  EXPECT_NE(beats.back().detail.find("exposure_us=-1 gain=-1 fps=30"), std::string::npos) << beats.back().detail;
  bool running_with_frames = false;
  for (const auto& b : beats)
    running_with_frames |= b.state == glint::status_t::STATE_RUNNING && b.detail.find("frames=") != std::string::npos;
  EXPECT_TRUE(running_with_frames);
}
