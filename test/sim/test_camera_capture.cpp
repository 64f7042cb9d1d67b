// The simulated camera's lossless capture (sim/camera_capture, glint-sim-agent --camera-capture):
// FFV1 frames read back bit-exact, sidecar rows read back to the same bits by glint-camera's
// frames CSV reader; refused frames counted; an unwritable directory a clear error at start; and
// the whole chain in one process: SimulatedCamera -> CameraCapture -> CameraDriver (FILE +
// frames) -> DetectorFrontEnd gives the in-process render's blobs, frame for frame.
#include <gtest/gtest.h>

#include <glint/blob_observation_t.hpp>

#include <opencv2/videoio.hpp>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "agents/agent_process.hpp"
#include "agents/camera_driver.hpp"
#include "camera_test_scene.hpp"
#include "sim/camera_capture.hpp"

using glint::sim::CameraCapture;
using glint::sim::CaptureRow;
using glint::testing::Body;

namespace {

std::string tempDir(const std::string& name) {
  return ::testing::TempDir() + "/glint_capture_" + name + "_" + std::to_string(::getpid());
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

std::vector<std::uint8_t> encoded(const glint::blob_observation_t& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

}  // namespace

TEST(CameraCapture, Ffv1FramesAndRowsReadBackBitExact) {
  EXPECT_STREQ(glint::sim::kCaptureCsvHeader, glint::agents::kFramesCsvHeader);  // writer and reader agree
  const std::string dir = tempDir("exact");
  constexpr int kN = 30;
  std::vector<cv::Mat> frames;
  std::vector<CaptureRow> rows;
  cv::RNG rng(5);
  {
    CameraCapture capture(dir, 3, 60.0, cv::Size(752, 480));
    EXPECT_EQ(capture.videoPath(), dir + "/camera_3.mkv");
    EXPECT_EQ(capture.csvPath(), dir + "/camera_3.csv");
    for (int k = 0; k < kN; ++k) {
      cv::Mat m(480, 752, CV_8UC1);
      rng.fill(m, cv::RNG::UNIFORM, 0, 256);  // every value, no spatial redundancy: the hard case
      frames.push_back(m);
      CaptureRow r{2 * k + 1, 16667 * k + 3, 1.0 / 3.0 + k, std::nextafter(0.1, 1.0) * std::sin(k), -1e-300 * k};
      rows.push_back(r);
      EXPECT_TRUE(capture.write(m, r)) << capture.firstFailure();
    }
    EXPECT_EQ(capture.framesWritten(), kN);
    EXPECT_EQ(capture.writeFailures(), 0);
  }  // closed here
  cv::VideoCapture in(dir + "/camera_3.mkv", cv::CAP_FFMPEG);
  ASSERT_TRUE(in.isOpened());
  EXPECT_DOUBLE_EQ(in.get(cv::CAP_PROP_FPS), 60.0);
  const auto fourcc = static_cast<int>(in.get(cv::CAP_PROP_FOURCC));
  EXPECT_EQ(fourcc, cv::VideoWriter::fourcc('F', 'F', 'V', '1'));
  cv::Mat raw, grey;
  std::string why;
  int n = 0;
  while (in.read(raw)) {
    ASSERT_LT(n, kN);
    ASSERT_TRUE(glint::agents::toMono8(raw, &grey, &why)) << why;
    EXPECT_EQ(cv::norm(grey, frames[static_cast<std::size_t>(n)], cv::NORM_INF), 0.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, kN);
  const auto got = glint::agents::readFramesCsv(dir + "/camera_3.csv");
  ASSERT_EQ(got.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(got[k].frame_index, rows[k].frame_index);
    EXPECT_EQ(got[k].utime_us, rows[k].utime_us);
    EXPECT_TRUE(sameBits(got[k].height_m, rows[k].height_m)) << k;
    EXPECT_TRUE(sameBits(got[k].roll_rad, rows[k].roll_rad)) << k;
    EXPECT_TRUE(sameBits(got[k].pitch_rad, rows[k].pitch_rad)) << k;
  }
  std::filesystem::remove_all(dir);
}

TEST(CameraCapture, RefusedFramesAreCountedWithTheFirstReason) {
  const std::string dir = tempDir("refused");
  CameraCapture capture(dir, 0, 60.0, cv::Size(752, 480));
  EXPECT_FALSE(capture.write(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), {0, 0, 1.0, 0.0, 0.0}));
  EXPECT_FALSE(capture.write(cv::Mat(480, 752, CV_8UC3, cv::Scalar(0)), {1, 10, 1.0, 0.0, 0.0}));
  EXPECT_TRUE(capture.write(cv::Mat(480, 752, CV_8UC1, cv::Scalar(9)), {2, 20, 1.0, 0.0, 0.0}));
  EXPECT_EQ(capture.writeFailures(), 2);
  EXPECT_EQ(capture.framesWritten(), 1);
  EXPECT_NE(capture.firstFailure().find("frame 0: 100x100"), std::string::npos) << capture.firstFailure();
  EXPECT_TRUE(capture.close());
  EXPECT_FALSE(capture.write(cv::Mat(480, 752, CV_8UC1, cv::Scalar(9)), {3, 30, 1.0, 0.0, 0.0}));  // after close
  EXPECT_EQ(capture.writeFailures(), 3);
  EXPECT_EQ(glint::agents::readFramesCsv(capture.csvPath()).size(), 1u);  // only the written frame's row
  std::filesystem::remove_all(dir);
}

TEST(CameraCapture, UnwritableDirectoryIsAClearError) {
  const std::string file = tempDir("file");
  std::FILE* f = std::fopen(file.c_str(), "w");
  std::fclose(f);
  try {
    CameraCapture capture(file + "/sub", 0, 60.0, cv::Size(752, 480));  // a regular file as a parent
    FAIL() << "opened a capture under a file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create directory " + file + "/sub"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CameraCapture(tempDir("rate"), 0, 0.0, cv::Size(752, 480)), std::runtime_error);
  std::remove(file.c_str());
}

TEST(CameraCapture, AFullDiskIsAnErrorAtStartOrStopsTheCaptureCounted) {
  // At start: the CSV on a full device.
  const std::string dir = tempDir("full");
  std::filesystem::create_directories(dir);
  std::filesystem::create_symlink("/dev/full", dir + "/camera_0.csv");
  try {
    CameraCapture capture(dir, 0, 60.0, cv::Size(752, 480));
    FAIL() << "opened a capture on /dev/full";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + dir + "/camera_0.csv: No space left on device"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
  // Later: the files may grow no further (RLIMIT_FSIZE, SIGXFSZ ignored: writes fail with EFBIG).
  CameraCapture capture(dir, 0, 60.0, cv::Size(752, 480));
  ASSERT_TRUE(capture.write(cv::Mat(480, 752, CV_8UC1, cv::Scalar(9)), {0, 0, 1.0, 0.0, 0.0}));
  rlimit old{};
  ::getrlimit(RLIMIT_FSIZE, &old);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = std::filesystem::file_size(capture.csvPath()) + 100;
  ::setrlimit(RLIMIT_FSIZE, &small);
  int ok = 0;
  for (int k = 1; k < 20; ++k) ok += capture.write(cv::Mat(480, 752, CV_8UC1, cv::Scalar(9)), {k, 1000 * k, 1.0, 0.0, 0.0});
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_GE(ok, 1);  // 13 to 17 bytes a row: a few fit in 100 bytes
  EXPECT_LE(ok, 8);
  EXPECT_EQ(capture.framesWritten(), 1 + ok);
  EXPECT_EQ(capture.writeFailures(), 19 - ok);  // the failed one and every one after it
  EXPECT_NE(capture.firstFailure().find("the capture stopped"), std::string::npos) << capture.firstFailure();
  capture.close();
  // What was written up to the failure reads back: its rows, each a whole line (the cut one removed).
  const auto rows = glint::agents::readFramesCsv(capture.csvPath());
  EXPECT_EQ(static_cast<std::int64_t>(rows.size()), capture.framesWritten());
  std::filesystem::remove_all(dir);
}

TEST(CameraCapture, FactoryRefusesACaptureItCannotMake) {
  auto factory = glint::sim::simulatedCameraFactory();
  CLI::App app;
  factory.add_options(app);
  const std::string file = tempDir("factory_file");
  std::FILE* f = std::fopen(file.c_str(), "w");
  std::fclose(f);
  const std::string capture_dir = file + "/capture";
  app.parse("--camera-capture " + capture_dir + " --scenario " GLINT_SOURCE_DIR "/config/scenarios/reflection-indoor.yaml",
            false);
  glint::agents::AgentSettings settings;
  settings.id = 0;  // the scenario's observer: the directory cannot be made
  try {
    factory.make(settings);
    FAIL() << "a capture under a regular file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(capture_dir), std::string::npos) << e.what();
  }
  settings.id = 1;  // no camera there: a capture asked for it is an error, not silence
  try {
    factory.make(settings);
    FAIL() << "a capture for an aircraft without a camera";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("aircraft 1 has no camera"), std::string::npos) << e.what();
  }
  std::remove(file.c_str());
}

// The library-level chain; the process-level one is test_camera_capture_process.
TEST(CameraCapture, FileDriverWithFramesGivesTheRendersBlobsFrameForFrame) {
  const std::string dir = tempDir("chain");
  auto setup = glint::testing::cameraSetup("floor-pvc", "compact", 20.0);
  setup.camera.capture_dir = dir;
  const std::vector<Body> bodies = {{{0, 0, 1.25}, 0.0, 0.0}, {{3.0, 0.4, 1.0}, M_PI, 0.0}};
  std::vector<glint::agents::CameraFrame> want;
  std::vector<glint::agents::CameraImage> shown;  // the handler's frame fields (image not kept)
  {
    glint::sim::SimulatedCamera camera(setup.description, setup.camera);
    glint::agents::DetectorFrontEnd front_end(0, camera.description());
    for (int64_t u = 0; u <= 2000000; u += 20000) {
      auto odom = glint::testing::odomAt(u + 1, bodies[0], 0);
      odom.roll_rad = 0.02 * std::sin(u * 1e-6 * 3.0);  // attitude with no short decimal form
      odom.pitch_rad = -0.015 * std::cos(u * 1e-6 * 2.0);
      odom.height_m = 1.25 + 0.01 * std::sin(u * 1e-6);
      ASSERT_EQ(camera.addOdometry(odom), "");
      ASSERT_EQ(camera.addTruth(glint::testing::truthAt(u, bodies),
                                [&](const glint::agents::CameraImage& f) {
                                  want.push_back(front_end.process(f));
                                  glint::agents::CameraImage copy = f;
                                  copy.image = cv::Mat();
                                  shown.push_back(copy);
                                }),
                "");
    }
    ASSERT_NE(camera.capture(), nullptr);
    EXPECT_EQ(camera.capture()->framesWritten(), static_cast<std::int64_t>(want.size()));
  }
  ASSERT_EQ(want.size(), 121u);

  glint::agents::CameraDriverConfig c;
  c.source = dir + "/camera_0.mkv";
  c.frames_csv = dir + "/camera_0.csv";
  c.fast = true;
  c.width = 752;
  c.height = 480;
  glint::agents::CameraDriver driver(c);
  glint::agents::DetectorFrontEnd front_end(0, setup.description);
  glint::agents::DriverFrame f;
  std::size_t n = 0;
  int blobs = 0;
  while (driver.read(&f) == glint::agents::ReadResult::kFrame) {
    ASSERT_LT(n, want.size());
    ASSERT_TRUE(f.attitude.has_value());
    EXPECT_EQ(f.index, shown[n].frame_index);
    EXPECT_EQ(f.utime, shown[n].utime);
    EXPECT_TRUE(sameBits(f.attitude->height_m, shown[n].height_m));
    EXPECT_TRUE(sameBits(f.attitude->roll_rad, shown[n].roll_rad));
    EXPECT_TRUE(sameBits(f.attitude->pitch_rad, shown[n].pitch_rad));
    glint::agents::CameraImage ci;
    ci.frame_index = f.index;
    ci.utime = f.utime;
    ci.image = f.mono8;
    ci.height_m = f.attitude->height_m;
    ci.roll_rad = f.attitude->roll_rad;
    ci.pitch_rad = f.attitude->pitch_rad;
    const auto got = front_end.process(ci).blobs;
    EXPECT_EQ(encoded(got), encoded(want[n].blobs)) << "frame " << n;
    blobs += got.num_blobs;
    ++n;
  }
  EXPECT_EQ(n, want.size());
  EXPECT_EQ(driver.counts().extra_frames, 0);
  EXPECT_EQ(driver.counts().missing_at_end, 0);
  EXPECT_GT(blobs, 100);  // the transmitter and its reflection in most frames
  std::printf("library chain: %zu frames, %d blobs identical\n", n, blobs);
  std::filesystem::remove_all(dir);
}
