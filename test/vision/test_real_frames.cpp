// Real UV LED frames (ctu-mrs/OCamCalib_UVDAR, GPL-3.0: read in place from the shared data, never
// copied into glint):
// a 6x8 grid of UV LEDs, 48 in every frame, many only 1-2 px.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>

#include "test_data.hpp"
#include "vision/blob.hpp"
#include "vision/detector.hpp"

namespace fs = std::filesystem;
using namespace glint::vision;

namespace {
fs::path gridDir() {
  return glint::test::sharedDataDir() / "uv-led-grid";
}
}  // namespace

TEST(RealFrames, FortyEightLedsAtEveryThresholdFrom30To80) {
  const fs::path dir = gridDir();
  GLINT_SKIP_WITHOUT_SHARED(dir);
  BlobExtractor ex;
  std::vector<Blob> blobs;
  int images = 0;
  for (int i = 1; i <= 11; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "image_%02d.jpg", i);
    const cv::Mat img = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << name;
    ASSERT_EQ(img.rows, 480);
    ASSERT_EQ(img.cols, 752);
    ++images;
    for (int t = 30; t <= 80; ++t) {
      ex.extract(img, t, blobs);
      EXPECT_EQ(blobs.size(), 48u) << name << " threshold " << t;
    }
    // The single-frame pipeline keeps them all (no sun, nothing large).
    DetectorConfig cfg;
    cfg.threshold = 50;
    const auto all = detectSingleFrame(img, cfg);
    EXPECT_EQ(all.size(), 48u) << name;
    int small = 0;
    for (const auto& b : all) {
      EXPECT_NE(b.cls, BlobClass::Background) << name;
      small += b.area_px <= 2;
    }
    if (i == 1) std::printf("[real] %s at threshold 50: %d of 48 blobs have <= 2 px\n", name, small);
  }
  EXPECT_EQ(images, 11);
}
