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
#include <cstring>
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

// ---- --frames: each frame's index, time, height and attitude from a frames CSV ----

namespace {

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = tempBase(name);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  return path;
}

// n rows with irregular times and frame-index gaps of 1 or 2, attitudes with no short decimal form.
std::vector<glint::agents::FrameRow> sidecarRows(int n) {
  std::vector<glint::agents::FrameRow> rows;
  std::int64_t index = 5, utime = 1000003;
  for (int k = 0; k < n; ++k) {
    glint::agents::FrameRow r;
    r.frame_index = index;
    r.utime_us = utime;
    r.height_m = 1.25 + k / 3.0 * 1e-3;
    r.roll_rad = std::sin(k * 0.7) * 0.05;
    r.pitch_rad = -0.1 / (k + 3.0);
    rows.push_back(r);
    index += k % 7 == 3 ? 2 : 1;
    utime += 16666 + (k % 3);
  }
  return rows;
}

std::string sidecarText(const std::vector<glint::agents::FrameRow>& rows) {
  std::string t = std::string(glint::agents::kFramesCsvHeader) + "\n";
  char line[160];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof(line), "%lld,%lld,%.17g,%.17g,%.17g\n", static_cast<long long>(r.frame_index),
                  static_cast<long long>(r.utime_us), r.height_m, r.roll_rad, r.pitch_rad);
    t += line;
  }
  return t;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

}  // namespace

TEST(FramesCsv, RowsReadBackBitExact) {
  const auto rows = sidecarRows(40);
  const std::string path = writeText("rows.csv", sidecarText(rows));
  const auto got = glint::agents::readFramesCsv(path);
  ASSERT_EQ(got.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(got[k].frame_index, rows[k].frame_index);
    EXPECT_EQ(got[k].utime_us, rows[k].utime_us);
    EXPECT_TRUE(sameBits(got[k].height_m, rows[k].height_m)) << k;
    EXPECT_TRUE(sameBits(got[k].roll_rad, rows[k].roll_rad)) << k;
    EXPECT_TRUE(sameBits(got[k].pitch_rad, rows[k].pitch_rad)) << k;
  }
  // CRLF line ends and a last line without its newline read the same.
  std::string crlf;
  for (const char c : sidecarText(rows)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  crlf.resize(crlf.size() - 2);
  EXPECT_EQ(glint::agents::readFramesCsv(writeText("crlf.csv", crlf)).size(), rows.size());
  std::remove(path.c_str());
  std::remove(tempBase("crlf.csv").c_str());
}

TEST(FramesCsv, HostileInputIsAClearErrorNamingTheLine) {
  const std::string h = std::string(glint::agents::kFramesCsvHeader) + "\n";
  const std::string ok1 = "0,1000,1.5,0,0\n";
  struct Case {
    std::string text, where;
  };
  const std::vector<Case> cases = {
      {"", "empty"},
      {h, "no rows"},
      {"frame,utime,height,roll,pitch\n" + ok1, ":1: header"},
      {h + "0,1000,1.5,0\n", ":2: 5 fields expected, 4"},
      {h + "0,1000,1.5,0,0,7\n", ":2: more than 5 fields"},
      {h + ok1 + "\n1,2000,1.5,0,0\n", ":3: empty line"},
      {h + "0,1000,nan,0,0\n", ":2: height_m 'nan'"},
      {h + "0,1000,1.5,inf,0\n", ":2: roll_rad 'inf'"},
      {h + "0,1000,1.5,0,1e400\n", ":2: pitch_rad '1e400'"},
      {h + "0,1000,0x1p1,0,0\n", ":2: height_m '0x1p1'"},
      {h + "0,1000, 1.5,0,0\n", ":2: height_m ' 1.5'"},
      {h + "0,1000,1e9,0,0\n", ":2: height_m 1e+09 out of [-10, 1000]"},
      {h + "0,1000,1.5,3.5,0\n", ":2: roll_rad 3.5 out of [-3.2, 3.2]"},
      {h + "0,1000,1.5,0,-4\n", ":2: pitch_rad -4 out of"},
      {h + "0,-1,1.5,0,0\n", ":2: utime_us -1 out of"},
      {h + "0,4102444800000001,1.5,0,0\n", ":2: utime_us 4102444800000001 out of"},
      {h + "0,99999999999999999999,1.5,0,0\n", ":2: utime_us '99999999999999999999' is not an integer"},
      {h + "1.5,1000,1.5,0,0\n", ":2: frame_index '1.5' is not an integer"},
      {h + "-3,1000,1.5,0,0\n", ":2: frame_index -3 out of"},
      {h + "+3,1000,1.5,0,0\n", ":2: frame_index '+3'"},
      {h + ok1 + "1,1000,1.5,0,0\n", ":3: utime_us 1000 does not increase"},
      {h + ok1 + "0,2000,1.5,0,0\n", ":3: frame_index 0 does not increase"},
      {h + ok1 + std::string("1,2000,1.5\0,0,0\n", 16), ":3: height_m"},
      {h + ok1 + std::string(300, '7') + "\n", ":3: line longer than 256 bytes"},
  };
  for (const auto& c : cases) {
    const std::string path = writeText("hostile.csv", c.text);
    try {
      glint::agents::readFramesCsv(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(c.where), std::string::npos) << e.what() << "\nwanted: " << c.where;
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    std::remove(path.c_str());
  }
}

TEST(FramesCsv, DriverTakesIndexTimeAndAttitudeFromTheRows) {
  const auto rows = sidecarRows(kFrames);
  const std::string csv = writeText("frames.csv", sidecarText(rows));
  CameraDriverConfig c = fileConfig(videoPath());
  c.start_utime = -1;
  c.frames_csv = csv;
  CameraDriver driver(c);
  EXPECT_EQ(driver.frameRows(), static_cast<std::size_t>(kFrames));
  DriverFrame f;
  int n = 0;
  while (driver.read(&f) == ReadResult::kFrame) {
    ASSERT_LT(n, kFrames);
    const auto& r = rows[static_cast<std::size_t>(n)];
    EXPECT_EQ(f.index, r.frame_index);
    EXPECT_EQ(f.utime, r.utime_us);
    ASSERT_TRUE(f.attitude.has_value());
    EXPECT_TRUE(sameBits(f.attitude->height_m, r.height_m));
    EXPECT_TRUE(sameBits(f.attitude->roll_rad, r.roll_rad));
    EXPECT_TRUE(sameBits(f.attitude->pitch_rad, r.pitch_rad));
    EXPECT_EQ(cv::norm(f.mono8, frames()[static_cast<std::size_t>(n)], cv::NORM_INF), 0.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, kFrames);
  const auto& counts = driver.counts();
  EXPECT_EQ(counts.frames, kFrames);
  EXPECT_EQ(counts.drops, rows.back().frame_index - rows.front().frame_index + 1 - kFrames);  // the index gaps
  EXPECT_GT(counts.drops, 0);
  EXPECT_EQ(counts.extra_frames, 0);
  EXPECT_EQ(counts.missing_at_end, 0);
  std::remove(csv.c_str());
}

TEST(FramesCsv, PacedAtTheRowsTimes) {
  auto rows = sidecarRows(kFrames);
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k].utime_us = 5000000 + static_cast<std::int64_t>(k) * 25000;  // 40 Hz
  const std::string csv = writeText("paced.csv", sidecarText(rows));
  CameraDriverConfig c = fileConfig(videoPath());
  c.fast = false;
  c.frames_csv = csv;
  CameraDriver driver(c);
  const auto t0 = std::chrono::steady_clock::now();
  DriverFrame f;
  int n = 0;
  while (driver.read(&f) == ReadResult::kFrame) ++n;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(n, kFrames);
  // The rows' 1.175 s, not the container's 60 Hz (0.78 s).
  EXPECT_GE(s, (kFrames - 1) * 25000e-6 - 1e-3);
  std::remove(csv.c_str());
}

TEST(FramesCsv, MoreFramesThanRowsAreCountedAndNotDelivered) {
  const auto rows = sidecarRows(kFrames - 8);
  const std::string csv = writeText("short.csv", sidecarText(rows));
  CameraDriverConfig c = fileConfig(videoPath());
  c.frames_csv = csv;
  CameraDriver driver(c);
  DriverFrame f;
  int n = 0;
  while (driver.read(&f) == ReadResult::kFrame) ++n;
  EXPECT_EQ(n, kFrames - 8);
  EXPECT_EQ(driver.counts().frames, kFrames - 8);
  EXPECT_EQ(driver.counts().extra_frames, 8);
  EXPECT_EQ(driver.counts().missing_at_end, 0);
  EXPECT_EQ(driver.counts().read_failures, 0);
  EXPECT_NE(driver.why().find("8 of them beyond the frames CSV's rows"), std::string::npos) << driver.why();
  std::remove(csv.c_str());
}

TEST(FramesCsv, FewerFramesThanRowsCountMissingAtEnd) {
  const auto rows = sidecarRows(kFrames + 12);
  const std::string csv = writeText("long.csv", sidecarText(rows));
  CameraDriverConfig c = fileConfig(videoPath());
  c.frames_csv = csv;
  CameraDriver driver(c);
  DriverFrame f;
  int n = 0;
  while (driver.read(&f) == ReadResult::kFrame) ++n;
  EXPECT_EQ(n, kFrames);
  EXPECT_EQ(driver.counts().missing_at_end, 12);
  EXPECT_EQ(driver.counts().extra_frames, 0);
  EXPECT_EQ(driver.counts().read_failures, 0);  // the video itself is whole
  EXPECT_NE(driver.why().find("48 of 60 frames in the frames CSV"), std::string::npos) << driver.why();
  std::remove(csv.c_str());
}

TEST(FramesCsv, NeedsAVideoFileSource) {
  const std::string csv = writeText("dev.csv", sidecarText(sidecarRows(4)));
  CameraDriverConfig c;
  c.source = "gst:videotestsrc ! appsink";
  c.frames_csv = csv;
  try {
    CameraDriver d(c);
    FAIL() << "a pipeline took --frames";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--frames needs a video file"), std::string::npos) << e.what();
  }
  std::remove(csv.c_str());
}

TEST(CameraProcess, DetectWithFramesUsesTheRowsAttitudeWithoutOdometry) {
  glint::runtime::ProcessOptions o;
  o.lcm_url = "memq://";
  o.id = 27;
  o.log_level = "warn";
  glint::runtime::Process process("glint-camera", o);
  std::vector<glint::blob_observation_t> got;
  process.bus().subscribe<glint::blob_observation_t>(
      "BLOBS_27", [&](const glint::blob_observation_t& m, const std::string&) { got.push_back(m); }, 4 * kFrames);
  const auto rows = sidecarRows(kFrames);
  const std::string csv = writeText("detect.csv", sidecarText(rows));
  CameraProcessSettings s;
  s.driver = fileConfig(videoPath());
  s.driver.start_utime = -1;
  s.driver.frames_csv = csv;
  s.detect = true;
  s.calib = glint::testing::kCalib;
  CameraProcess camera(process, s);
  EXPECT_EQ(process.run(), 0);
  glint::testing::drain(process.bus());
  EXPECT_EQ(camera.noAttitude(), 0);

  auto desc = glint::testing::cameraDescription();
  desc.detector = s.detector;
  glint::agents::DetectorFrontEnd reference(27, desc);
  ASSERT_EQ(static_cast<int>(got.size()), kFrames);
  for (int k = 0; k < kFrames; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k)];
    const auto& m = got[static_cast<std::size_t>(k)];
    EXPECT_EQ(m.utime, r.utime_us);
    EXPECT_TRUE(sameBits(m.height_m, r.height_m));
    EXPECT_TRUE(sameBits(m.roll_rad, r.roll_rad));
    EXPECT_TRUE(sameBits(m.pitch_rad, r.pitch_rad));
    glint::agents::CameraImage ci;
    ci.frame_index = r.frame_index;
    ci.utime = r.utime_us;
    ci.image = frames()[static_cast<std::size_t>(k)];
    ci.height_m = r.height_m;
    ci.roll_rad = r.roll_rad;
    ci.pitch_rad = r.pitch_rad;
    EXPECT_EQ(encoded(m), encoded(reference.process(ci).blobs)) << "frame " << k;
  }
  EXPECT_NE(camera.statusDetail().find("extra_frames=0"), std::string::npos) << camera.statusDetail();
  std::remove(csv.c_str());
}

TEST(CameraMain, FramesCsvBadLineExitsTwoAndExcludesTimingOptions) {
  const std::string bad = writeText("bad.csv", std::string(glint::agents::kFramesCsvHeader) + "\n0,0,1.5,0,0\n1,5,nan,0,0\n");
  EXPECT_EQ(runMain({"glint-camera", "--id", "28", "--source", videoPath(), "--frames", bad, "--fast", "--detect",
                     "--calib", glint::testing::kCalib, "--lcm-url", "memq://", "--log-level", "warn"}),
            2);
  const std::string good = writeText("good.csv", sidecarText(sidecarRows(kFrames)));
  EXPECT_EQ(runMain({"glint-camera", "--id", "29", "--source", videoPath(), "--frames", good, "--fast", "--detect",
                     "--calib", glint::testing::kCalib, "--lcm-url", "memq://", "--log-level", "warn"}),
            0);
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--level-height", "1.5"},
                                               std::vector<std::string>{"--fps", "30"},
                                               std::vector<std::string>{"--start-utime", "0"}}) {
    std::vector<std::string> args = {"glint-camera", "--id", "30", "--source", videoPath(), "--frames", good, "--fast",
                                     "--lcm-url", "memq://", "--log-level", "warn"};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_NE(runMain(args), 0) << extra[0] << " was taken with --frames";
  }
  std::remove(bad.c_str());
  std::remove(good.c_str());
}
