// The agent's detector front end and the odometry history its camera sources share: frames in,
// blob_observation_t out, without the simulator (synthetic frames).
#include <gtest/gtest.h>

#include <cmath>

#include "agent_test_images.hpp"
#include "agents/detector_front_end.hpp"

using glint::agents::CameraImage;
using glint::agents::DetectorFrontEnd;
using glint::agents::OdometryHistory;
using glint::testing::cameraDescription;
using glint::testing::spotsImage;

namespace {

CameraImage frameOf(const cv::Mat& image, int64_t k) {
  CameraImage f;
  f.frame_index = k;
  f.utime = std::llround(k * 1e6 / 60.0);
  f.image = image;
  f.height_m = 1.4;
  f.roll_rad = 0.01;
  f.pitch_rad = -0.02;
  return f;
}

}  // namespace

TEST(DetectorFrontEnd, BlobsOfAFrameWithTheAttitudeAtExposure) {
  auto camera = cameraDescription();
  camera.camera_id = 2;
  DetectorFrontEnd fe(3, camera);
  const auto f = fe.process(frameOf(spotsImage({{200, 300}, {100, 600}}), 5));
  const auto& m = f.blobs;
  EXPECT_EQ(m.utime, std::llround(5 * 1e6 / 60.0));
  EXPECT_EQ(m.sender_id, 3);
  EXPECT_EQ(m.camera_id, 2);
  EXPECT_EQ(m.image_height_px, 480);
  EXPECT_EQ(m.image_width_px, 752);
  EXPECT_EQ(m.threshold, 40);
  EXPECT_DOUBLE_EQ(m.height_m, 1.4);
  EXPECT_DOUBLE_EQ(m.roll_rad, 0.01);
  EXPECT_DOUBLE_EQ(m.pitch_rad, -0.02);
  ASSERT_EQ(m.num_blobs, 2);
  ASSERT_EQ(m.blobs.size(), 2u);
  // Blobs come band by band from the top.
  EXPECT_NEAR(m.blobs[0].row_px, 100.0, 0.01);
  EXPECT_NEAR(m.blobs[0].col_px, 600.0, 0.01);
  EXPECT_NEAR(m.blobs[1].row_px, 200.0, 0.01);
  EXPECT_NEAR(m.blobs[1].col_px, 300.0, 0.01);
  for (const auto& b : m.blobs) {
    EXPECT_EQ(b.area_px, 29);  // a filled disc of radius 3
    EXPECT_EQ(b.transmitter_id, -1);  // one frame: no blink code yet
  }
  EXPECT_FALSE(f.image.has_value());
  EXPECT_EQ(fe.framesProcessed(), 1);
}

TEST(DetectorFrontEnd, ImagesOnlyWhenAsked) {
  DetectorFrontEnd fe(0, cameraDescription(), true);
  const cv::Mat image = spotsImage({{240, 376}});
  const auto f = fe.process(frameOf(image, 0));
  ASSERT_TRUE(f.image.has_value());
  EXPECT_EQ(f.image->size_bytes, 752 * 480);
  EXPECT_EQ(static_cast<int>(f.image->data.size()), 752 * 480);
  EXPECT_EQ(f.image->row_stride_bytes, 752);
  EXPECT_EQ(f.image->pixel_format, glint::image_t::FORMAT_MONO8);
  EXPECT_TRUE(std::equal(f.image->data.begin(), f.image->data.end(), image.data));
}

TEST(DetectorFrontEnd, DarkFrameHasNoBlobs) {
  DetectorFrontEnd fe(0, cameraDescription());
  EXPECT_EQ(fe.process(frameOf(spotsImage({}), 0)).blobs.num_blobs, 0);
}

TEST(OdometryHistory, InterpolatesAttitudeAndHeightAtExposure) {
  OdometryHistory h(1);
  EXPECT_EQ(h.add(glint::testing::odometry(100000, 1, 1.0, 0.0, 0.1)), "");
  EXPECT_EQ(h.add(glint::testing::odometry(120000, 1, 2.0, 0.2, 0.3)), "");
  const auto a = h.at(105000);
  ASSERT_TRUE(a.has_value());
  EXPECT_NEAR(a->height_m, 1.25, 1e-12);
  EXPECT_NEAR(a->roll_rad, 0.05, 1e-12);
  EXPECT_NEAR(a->pitch_rad, 0.15, 1e-12);
  // Beyond the samples: the nearest one, while it is recent enough.
  EXPECT_NEAR(h.at(90000)->height_m, 1.0, 1e-12);
  EXPECT_NEAR(h.at(300000)->height_m, 2.0, 1e-12);
  EXPECT_FALSE(h.at(330000).has_value());  // 0.21 s after the last sample
  EXPECT_FALSE(h.at(-120000).has_value());
}

TEST(OdometryHistory, RefusesBadOdometryAndIgnoresOtherAircraft) {
  OdometryHistory h(1);
  auto bad = glint::testing::odometry(1000, 1);
  bad.height_m = INFINITY;
  EXPECT_NE(h.add(bad), "");
  bad = glint::testing::odometry(1000, 1);
  bad.pitch_rad = NAN;
  EXPECT_NE(h.add(bad), "");
  EXPECT_EQ(h.add(glint::testing::odometry(2000, 1)), "");
  EXPECT_NE(h.add(glint::testing::odometry(2000, 1)), "");  // not increasing
  EXPECT_EQ(h.add(glint::testing::odometry(500, 4, 9.0)), "");  // another aircraft: ignored
  EXPECT_NEAR(h.at(2000)->height_m, 1.5, 1e-12);
}
