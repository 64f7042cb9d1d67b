// Binarization, connected components and the reflection extent on synthetic images.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "vision/blob.hpp"

using namespace glint::vision;

namespace {
cv::Mat blank() { return cv::Mat(480, 752, CV_8UC1, cv::Scalar(0)); }
}  // namespace

TEST(Blob, LitStrictlyAboveThreshold) {
  cv::Mat img = blank();
  img.at<uint8_t>(10, 10) = 40;
  img.at<uint8_t>(20, 20) = 41;
  cv::Mat lit;
  binarize(img, 40, lit);
  EXPECT_EQ(lit.at<uint8_t>(10, 10), 0);
  EXPECT_EQ(lit.at<uint8_t>(20, 20), 255);
  const auto blobs = findBlobs(img, 40);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].row, 20.0);
  EXPECT_EQ(blobs[0].col, 20.0);
}

TEST(Blob, CentroidsAreasAndBoxesExact) {
  cv::Mat img = blank();
  // Each blob has one value, so the (value - threshold) weighting gives the plain mean.
  // 3x5 rectangle, rows 100..102, cols 200..204: centroid (101, 202), area 15.
  img(cv::Rect(200, 100, 5, 3)).setTo(200);
  // L shape: (300,50),(301,50),(302,50),(302,51): centroid (301.25, 50.25).
  for (auto [r, c] : {std::pair{300, 50}, {301, 50}, {302, 50}, {302, 51}}) img.at<uint8_t>(r, c) = 90;
  // Single pixel at the image corner.
  img.at<uint8_t>(479, 751) = 255;
  // Two diagonal neighbours: one blob under 8-connectivity.
  img.at<uint8_t>(50, 600) = 100;
  img.at<uint8_t>(51, 601) = 100;
  const auto blobs = findBlobs(img, 50);
  ASSERT_EQ(blobs.size(), 4u);
  // (Ordered by band, then OpenCV's label order: here one band per blob, top to bottom.)
  EXPECT_DOUBLE_EQ(blobs[0].row, 50.5);
  EXPECT_DOUBLE_EQ(blobs[0].col, 600.5);
  EXPECT_EQ(blobs[0].area_px, 2);
  EXPECT_DOUBLE_EQ(blobs[1].row, 101.0);
  EXPECT_DOUBLE_EQ(blobs[1].col, 202.0);
  EXPECT_EQ(blobs[1].area_px, 15);
  EXPECT_EQ(blobs[1].box.row, 100);
  EXPECT_EQ(blobs[1].box.col, 200);
  EXPECT_EQ(blobs[1].box.height, 3);
  EXPECT_EQ(blobs[1].box.width, 5);
  EXPECT_EQ(blobs[1].box.bottom(), 102);
  EXPECT_EQ(blobs[1].box.right(), 204);
  EXPECT_DOUBLE_EQ(blobs[2].row, 301.25);
  EXPECT_DOUBLE_EQ(blobs[2].col, 50.25);
  EXPECT_EQ(blobs[2].area_px, 4);
  EXPECT_DOUBLE_EQ(blobs[3].row, 479.0);
  EXPECT_DOUBLE_EQ(blobs[3].col, 751.0);
  EXPECT_EQ(blobs[3].area_px, 1);
  for (const auto& b : blobs) {
    EXPECT_EQ(b.cls, BlobClass::Unknown);
    EXPECT_EQ(b.transmitter_id, -1);
  }
  // Minimum area filter.
  EXPECT_EQ(findBlobs(img, 50, 3).size(), 2u);
}

TEST(Blob, CentroidWeightedByValueAboveThreshold) {
  cv::Mat img = blank();
  // Row of three: 60, 100, 140 over threshold 50 -> weights 10, 50, 90 on cols 10, 11, 12:
  // col = (10*10 + 50*11 + 90*12) / 150 = 11.5333...; the plain mean would be 11.
  img.at<uint8_t>(200, 10) = 60;
  img.at<uint8_t>(200, 11) = 100;
  img.at<uint8_t>(200, 12) = 140;
  // A 2x2 block with one bright pixel, diagonal-connected tail: weights 1, 1, 1, 201 at
  // (300,400),(300,401),(301,400),(301,401) and 5 at (302,402) (8-connected).
  img.at<uint8_t>(300, 400) = 51;
  img.at<uint8_t>(300, 401) = 51;
  img.at<uint8_t>(301, 400) = 51;
  img.at<uint8_t>(301, 401) = 251;
  img.at<uint8_t>(302, 402) = 55;
  const auto blobs = findBlobs(img, 50);
  ASSERT_EQ(blobs.size(), 2u);
  EXPECT_DOUBLE_EQ(blobs[0].row, 200.0);
  EXPECT_NEAR(blobs[0].col, 1730.0 / 150.0, 1e-12);
  EXPECT_EQ(blobs[0].area_px, 3);
  // Area and box are the mask's, unweighted.
  EXPECT_EQ(blobs[1].area_px, 5);
  EXPECT_EQ(blobs[1].box.row, 300);
  EXPECT_EQ(blobs[1].box.col, 400);
  EXPECT_EQ(blobs[1].box.height, 3);
  EXPECT_EQ(blobs[1].box.width, 3);
  const double sw = 1 + 1 + 1 + 201 + 5;
  EXPECT_NEAR(blobs[1].row, (300.0 * 2 + 301.0 * 202 + 302.0 * 5) / sw, 1e-12);
  EXPECT_NEAR(blobs[1].col, (400.0 * 2 + 401.0 * 202 + 402.0 * 5) / sw, 1e-12);
}

TEST(Blob, DiscCentroidSubpixel) {
  cv::Mat img = blank();
  // A symmetric disc centred at (240.5, 376.5): the binary centroid is exact.
  for (int r = 230; r <= 251; ++r)
    for (int c = 366; c <= 387; ++c)
      if ((r - 240.5) * (r - 240.5) + (c - 376.5) * (c - 376.5) <= 25.0) img.at<uint8_t>(r, c) = 180;
  const auto blobs = findBlobs(img, 100);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].row, 240.5, 1e-12);
  EXPECT_NEAR(blobs[0].col, 376.5, 1e-12);
  EXPECT_EQ(blobs[0].area_px, 80);
}

TEST(Blob, ReflectionExtentFarthestPixels) {
  cv::Mat img = blank();
  // A vertically elongated reflection: a bright core and a dimmer tail above sigma.
  cv::ellipse(img, cv::Point(300, 200), cv::Size(3, 12), 0, 0, 360, cv::Scalar(50), cv::FILLED);
  cv::ellipse(img, cv::Point(300, 200), cv::Size(2, 4), 0, 0, 360, cv::Scalar(200), cv::FILLED);
  // A pixel outside the local box must be ignored.
  img.at<uint8_t>(260, 300) = 255;
  Blob b;
  b.row = 200;
  b.col = 300;
  ASSERT_TRUE(measureReflectionExtent(img, 40, Box{185, 290, 31, 21}, b));
  EXPECT_DOUBLE_EQ(b.extent_v_px, 12.0);
  EXPECT_DOUBLE_EQ(b.extent_h_px, 3.0);
  EXPECT_EQ(b.pv_col, 300);
  EXPECT_TRUE(b.pv_row == 188 || b.pv_row == 212);
  EXPECT_EQ(b.ph_row, 200);
  EXPECT_TRUE(b.ph_col == 297 || b.ph_col == 303);
  // Sigma above the tail: only the core counts.
  Blob c = b;
  ASSERT_TRUE(measureReflectionExtent(img, 100, Box{185, 290, 31, 21}, c));
  EXPECT_DOUBLE_EQ(c.extent_v_px, 4.0);
  EXPECT_DOUBLE_EQ(c.extent_h_px, 2.0);
  // Nothing above sigma.
  Blob d;
  EXPECT_FALSE(measureReflectionExtent(img, 254, Box{185, 290, 31, 21}, d));
  EXPECT_EQ(d.pv_row, -1);
}

// The band-wise labelling gives exactly what one full-frame connectedComponentsWithStats gives.
TEST(Blob, BandsMatchFullFrameLabelling) {
  cv::RNG rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat img = blank();
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    // Sparse or dense speckle, and a few blank rows to make bands.
    cv::threshold(img, img, 250 - 10 * (trial % 10), 255, cv::THRESH_TOZERO);
    for (int r = 0; r < img.rows; r += 7 + trial) img.row(r).setTo(0);
    cv::Mat lit, labels, stats, centroids;
    binarize(img, 40, lit);
    const int n = cv::connectedComponentsWithStats(lit, labels, stats, centroids, 8, CV_32S, cv::CCL_GRANA);
    BlobExtractor ex;
    std::vector<Blob> blobs;
    ex.extract(img, 40, blobs);
    ASSERT_EQ(static_cast<int>(blobs.size()), n - 1);
    // Label order differs (GRANA scans 2x2 blocks from each band's first row): compare the
    // components pixel by pixel through blobAt.
    // Reference centroids: each label's pixels weighted by (value - threshold), full frame.
    std::vector<double> sw(static_cast<std::size_t>(n), 0.0), swr = sw, swc = sw;
    for (int r = 0; r < img.rows; ++r)
      for (int c = 0; c < img.cols; ++c) {
        const int l = labels.at<int>(r, c);
        if (l == 0) continue;
        const double w = img.at<uint8_t>(r, c) - 40.0;
        sw[static_cast<std::size_t>(l)] += w;
        swr[static_cast<std::size_t>(l)] += w * r;
        swc[static_cast<std::size_t>(l)] += w * c;
      }
    int checked = 0;
    for (int r = 0; r < img.rows; ++r)
      for (int c = 0; c < img.cols; ++c) {
        const int l = labels.at<int>(r, c);
        const int k = ex.blobAt(r, c);
        ASSERT_EQ(k < 0, l == 0) << r << "," << c;
        if (l == 0) continue;
        const Blob& b = blobs[static_cast<std::size_t>(k)];
        ASSERT_EQ(b.area_px, stats.at<int>(l, cv::CC_STAT_AREA));
        ASSERT_EQ(b.box.row, stats.at<int>(l, cv::CC_STAT_TOP));
        ASSERT_EQ(b.box.col, stats.at<int>(l, cv::CC_STAT_LEFT));
        ASSERT_EQ(b.box.height, stats.at<int>(l, cv::CC_STAT_HEIGHT));
        ASSERT_EQ(b.box.width, stats.at<int>(l, cv::CC_STAT_WIDTH));
        const auto li = static_cast<std::size_t>(l);
        ASSERT_NEAR(b.row, swr[li] / sw[li], 1e-9);
        ASSERT_NEAR(b.col, swc[li] / sw[li], 1e-9);
        ++checked;
      }
    EXPECT_EQ(checked, cv::countNonZero(lit));
  }
}
