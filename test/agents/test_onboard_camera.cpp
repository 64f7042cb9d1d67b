// The onboard camera source: the camera driver's image_t in, frames with the attitude at
// exposure out; images it cannot read are refused and counted. Then the whole onboard agent over
// a memq:// bus: CAMERA_<id> in, BLOBS_<id> out.
#include <gtest/gtest.h>

#include <glint/blob_observation_t.hpp>

#include "agent_test_images.hpp"
#include "agents/agent_process.hpp"
#include "agents/onboard_camera.hpp"

using glint::agents::CameraImage;
using glint::agents::OnboardCamera;
using glint::agents::OnboardCameraConfig;
using glint::testing::driverImage;
using glint::testing::odometry;
using glint::testing::spotsImage;

namespace {

OnboardCamera camera(int id = 1) {
  OnboardCameraConfig c;
  c.observer_id = id;
  return OnboardCamera(glint::testing::cameraDescription(), c);
}

int64_t frameUtime(int64_t k) { return std::llround(k * 1e6 / 60.0); }

}  // namespace

TEST(OnboardCamera, DriverImagesBecomeFramesWithTheAttitudeAtExposure) {
  auto cam = camera();
  std::vector<CameraImage> frames;
  std::vector<cv::Mat> copies;
  const auto keep = [&](const CameraImage& f) {
    frames.push_back(f);
    copies.push_back(f.image.clone());  // the frame's pixels are only valid inside the handler
  };
  EXPECT_EQ(cam.addOdometry(odometry(0, 1, 1.0, 0.0, 0.0)), "");
  EXPECT_EQ(cam.addOdometry(odometry(20000, 1, 2.0, 0.1, -0.1)), "");
  const cv::Mat image = spotsImage({{200, 300}});
  // Padded rows (stride 800) as some drivers deliver them.
  EXPECT_EQ(cam.addImage(driverImage(image, frameUtime(1), 1, 800), keep), "");
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].frame_index, 1);
  EXPECT_EQ(frames[0].utime, 16667);
  EXPECT_NEAR(frames[0].height_m, 1.0 + 16667.0 / 20000.0, 1e-9);
  EXPECT_NEAR(frames[0].roll_rad, 0.1 * 16667.0 / 20000.0, 1e-9);
  EXPECT_NEAR(frames[0].pitch_rad, -0.1 * 16667.0 / 20000.0, 1e-9);
  EXPECT_EQ(cv::norm(copies[0], image, cv::NORM_INF), 0.0);
  // A lost image leaves a gap in the frame index (the detector's erased blink bit).
  EXPECT_EQ(cam.addImage(driverImage(image, frameUtime(3), 1), keep), "");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].frame_index, 3);
  EXPECT_EQ(cam.framesDelivered(), 2);
  EXPECT_EQ(cam.imagesRefused(), 0);
}

TEST(OnboardCamera, RefusesAndCountsImagesItCannotRead) {
  auto cam = camera();
  int frames = 0;
  const auto count = [&](const CameraImage&) { ++frames; };
  cam.addOdometry(odometry(0, 1));
  const cv::Mat image = spotsImage({{200, 300}});
  auto img = driverImage(image, frameUtime(1), 1);
  auto bad = img;
  bad.pixel_format = 3;
  EXPECT_EQ(cam.addImage(bad, count), "image not mono8");
  bad = driverImage(image(cv::Rect(0, 0, 640, 480)).clone(), frameUtime(1), 1, 640);
  EXPECT_EQ(cam.addImage(bad, count), "image size differs from the calibration's");
  bad = img;
  bad.data.resize(1000);
  EXPECT_EQ(cam.addImage(bad, count), "image size_bytes disagrees with its data");
  bad = img;
  bad.row_stride_bytes = 700;
  EXPECT_EQ(cam.addImage(bad, count), "image row stride shorter than a row");
  bad = img;
  bad.row_stride_bytes = 800;  // rows claimed padded, buffer packed
  EXPECT_EQ(cam.addImage(bad, count), "image data shorter than its rows");
  bad = img;
  bad.sender_id = 2;
  EXPECT_EQ(cam.addImage(bad, count), "image from another aircraft");
  bad = img;
  bad.camera_id = 1;
  EXPECT_EQ(cam.addImage(bad, count), "image from another camera");
  EXPECT_EQ(frames, 0);
  EXPECT_EQ(cam.imagesRefused(), 7);

  EXPECT_EQ(cam.addImage(img, count), "");
  EXPECT_EQ(cam.addImage(img, count), "image out of order");
  EXPECT_EQ(cam.addImage(driverImage(image, frameUtime(1) + 2000, 1), count), "images faster than the frame rate");
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(cam.imagesRefused(), 9);
}

TEST(OnboardCamera, ImagesWithoutRecentOdometryAreDroppedNotRefused) {
  auto cam = camera();
  int frames = 0;
  const auto count = [&](const CameraImage&) { ++frames; };
  const cv::Mat image = spotsImage({{200, 300}});
  EXPECT_EQ(cam.addImage(driverImage(image, frameUtime(1), 1), count), "");  // no odometry at all
  cam.addOdometry(odometry(frameUtime(2), 1));
  EXPECT_EQ(cam.addImage(driverImage(image, frameUtime(20), 1), count), "");  // 0.3 s later
  EXPECT_EQ(cam.addImage(driverImage(image, frameUtime(21), 1), count), "");
  EXPECT_EQ(frames, 0);
  EXPECT_EQ(cam.framesDropped(), 3);
  EXPECT_EQ(cam.imagesRefused(), 0);
  cam.addOdometry(odometry(frameUtime(22), 1));
  EXPECT_EQ(cam.addImage(driverImage(image, frameUtime(22), 1), count), "");
  EXPECT_EQ(frames, 1);
}

TEST(OnboardCamera, AgentDetectsTheDriversFramesOverMemq) {
  glint::runtime::LcmBus bus("memq://");
  glint::agents::AgentSettings settings;
  settings.id = 1;
  settings.camera = true;
  glint::agents::OnboardCameraConfig cfg;
  cfg.observer_id = 1;
  glint::agents::AgentProcess agent(
      bus, settings, std::make_unique<OnboardCamera>(glint::testing::cameraDescription(), cfg));
  std::vector<glint::blob_observation_t> blobs;
  int images = 0;
  bus.subscribe<glint::blob_observation_t>("BLOBS_1", [&](const glint::blob_observation_t& m, const std::string&) {
    blobs.push_back(m);
  }, 100);
  bus.subscribe<glint::image_t>("IMAGE_1", [&](const glint::image_t&, const std::string&) { ++images; }, 100);
  const cv::Mat image = spotsImage({{200, 300}, {100, 600}});
  for (int k = 0; k < 12; ++k) {
    bus.publish("ODOM_1", odometry(frameUtime(k) + 1, 1, 1.2));
    auto img = driverImage(image, frameUtime(k), 1);
    if (k == 5) img.pixel_format = 9;  // a corrupt one: refused, counted, survived
    bus.publish("CAMERA_1", img);
    while (bus.spinOnce(0) > 0) {}
  }
  ASSERT_EQ(blobs.size(), 11u);
  for (const auto& m : blobs) {
    EXPECT_EQ(m.sender_id, 1);
    EXPECT_EQ(m.num_blobs, 2);
    EXPECT_NEAR(m.height_m, 1.2, 1e-9);
  }
  EXPECT_EQ(blobs[5].utime, frameUtime(6));
  EXPECT_EQ(images, 0);  // raw frames stay inside unless asked for
  EXPECT_EQ(bus.counters().rejected, 1);
  ASSERT_NE(agent.camera(), nullptr);
  EXPECT_EQ(agent.camera()->framesDelivered(), 11);
  EXPECT_EQ(agent.blobFramesPublished(), 11);
}
