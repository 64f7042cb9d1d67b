// The detection pipeline on synthetic frames: reflection pairing, background, sun, blink ids.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "vision/camera_frames.hpp"
#include "vision/detector.hpp"
#include "vision/ocam_model.hpp"

using namespace glint::vision;

namespace {

const char* kDefault = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";

cv::Mat blank() { return cv::Mat(480, 752, CV_8UC1, cv::Scalar(0)); }

void led(cv::Mat& img, double row, double col, int radius = 2, int value = 200) {
  cv::circle(img, cv::Point(static_cast<int>(std::lround(col)), static_cast<int>(std::lround(row))),
             radius, cv::Scalar(value), cv::FILLED);
}

// A reflection: an elongated core above the threshold and a dimmer tail above sigma only.
void reflection(cv::Mat& img, double row, double col) {
  const cv::Point c(static_cast<int>(std::lround(col)), static_cast<int>(std::lround(row)));
  cv::ellipse(img, c, cv::Size(3, 10), 0, 0, 360, cv::Scalar(45), cv::FILLED);
  cv::ellipse(img, c, cv::Size(2, 5), 0, 0, 360, cv::Scalar(120), cv::FILLED);
}

const Blob* nearest(const std::vector<Blob>& blobs, double row, double col, double tol = 2.0) {
  for (const auto& b : blobs)
    if (std::hypot(b.row - row, b.col - col) <= tol) return &b;
  return nullptr;
}

DetectorConfig config() {
  DetectorConfig c;
  c.threshold = 60;
  c.sigma = 40;
  return c;
}

}  // namespace

TEST(Detector, ReflectionBelowDirectWithoutModel) {
  cv::Mat img = blank();
  led(img, 100, 300);
  reflection(img, 200, 301);
  led(img, 150, 500);  // alone: a marker without a visible reflection
  const auto blobs = detectSingleFrame(img, config());
  ASSERT_EQ(blobs.size(), 3u);
  const Blob* d = nearest(blobs, 100, 300);
  const Blob* r = nearest(blobs, 200, 301);
  const Blob* o = nearest(blobs, 150, 500);
  ASSERT_TRUE(d && r && o);
  EXPECT_EQ(d->cls, BlobClass::Direct);
  EXPECT_EQ(r->cls, BlobClass::Reflection);
  EXPECT_EQ(o->cls, BlobClass::Direct);
  EXPECT_EQ(&blobs[static_cast<std::size_t>(r->partner)], d);
  EXPECT_EQ(&blobs[static_cast<std::size_t>(d->partner)], r);
  // Extent with sigma = 40: the tail (45) counts, the threshold (60) only saw the core.
  // (cv::ellipse's polygon is not exactly symmetric: the centroid is within 0.2 px of the centre.)
  EXPECT_NEAR(r->extent_v_px, 10.0, 0.3);
  EXPECT_NEAR(r->extent_h_px, 3.0, 0.3);
  EXPECT_NEAR(r->pv_col, 301, 1);
  EXPECT_NEAR(r->ph_row, 200, 1);
  EXPECT_EQ(d->extent_v_px, 0.0);  // measured for reflections only
}

// The local box for p_v/p_h stops below the direct blob, even when the margin would reach it.
TEST(Detector, ExtentBoxExcludesTheDirectBlob) {
  cv::Mat img = blank();
  led(img, 183, 301);  // rows 181..185, within the 10 px margin above the tail (190)
  reflection(img, 200, 301);
  const auto blobs = detectSingleFrame(img, config());
  ASSERT_EQ(blobs.size(), 2u);
  const Blob* r = nearest(blobs, 200, 301);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->cls, BlobClass::Reflection);
  EXPECT_NEAR(r->extent_v_px, 10.0, 0.3);  // not ~19 (the direct blob's top row)
}

TEST(Detector, ReflectionAboveIsNotAReflection) {
  cv::Mat img = blank();
  led(img, 300, 300);
  led(img, 100, 420);  // different column
  const auto blobs = detectSingleFrame(img, config());
  ASSERT_EQ(blobs.size(), 2u);
  for (const auto& b : blobs) EXPECT_EQ(b.cls, BlobClass::Direct);
}

// With a rolled and pitched observer the reflection is not in the direct blob's image column; the
// model-based rule (same gravity-frame azimuth, lower, below the horizon) still pairs it, and a
// blob right below in the same image column (another azimuth) is left alone.
TEST(Detector, PairingUsesGravityAzimuthWithRollAndPitch) {
  const OcamModel m = OcamModel::fromFile(kDefault);
  const double roll = 0.25, pitch = 0.1, z_o = 1.2;
  const Eigen::Vector3d tx(6.0, 1.5, 0.3);                // transmitter, gravity frame
  const Eigen::Vector3d mirror(6.0, 1.5, -2.0 * z_o - 0.3);  // its image in the surface z = -z_o
  const Eigen::Vector2d pd = gravityToPixel(m, tx, roll, pitch);
  const Eigen::Vector2d pr = gravityToPixel(m, mirror, roll, pitch);
  EXPECT_GT(std::abs(pr.y() - pd.y()), 10.0) << "roll should move the reflection off the column";
  const Eigen::Vector2d distractor(pd.x() + 100.0, pd.y());
  cv::Mat img = blank();
  led(img, pd.x(), pd.y());
  led(img, pr.x(), pr.y(), 2, 120);
  led(img, distractor.x(), distractor.y());
  const auto blobs = detectSingleFrame(img, config(), &m, roll, pitch);
  ASSERT_EQ(blobs.size(), 3u);
  const Blob* d = nearest(blobs, pd.x(), pd.y());
  const Blob* r = nearest(blobs, pr.x(), pr.y());
  const Blob* x = nearest(blobs, distractor.x(), distractor.y());
  ASSERT_TRUE(d && r && x);
  EXPECT_EQ(d->cls, BlobClass::Direct);
  EXPECT_EQ(r->cls, BlobClass::Reflection);
  EXPECT_EQ(&blobs[static_cast<std::size_t>(r->partner)], d);
  EXPECT_EQ(x->cls, BlobClass::Direct);
  EXPECT_EQ(x->partner, -1);
}

TEST(Detector, LargeBlobIsBackground) {
  cv::Mat img = blank();
  led(img, 240, 200, 15, 150);  // ~700 px, below saturation
  led(img, 100, 600);
  const auto blobs = detectSingleFrame(img, config());
  ASSERT_EQ(blobs.size(), 2u);
  EXPECT_EQ(nearest(blobs, 240, 200)->cls, BlobClass::Background);
  EXPECT_EQ(nearest(blobs, 100, 600)->cls, BlobClass::Direct);
}

TEST(Detector, BlobsNearTheSunAreSuppressed) {
  cv::Mat img = blank();
  led(img, 240, 376, 10, 255);  // saturated, ~317 px: under the size rule, caught by the sun rule
  led(img, 240, 376 + 10 + 20, 1);  // 20 px from the sun's edge: dropped
  led(img, 240 - 22, 376 - 22, 1);  // ~21 px from the edge diagonally: dropped
  led(img, 240 - 26, 376 - 26, 1);  // ~27 px from the edge diagonally: kept
  led(img, 240, 376 + 10 + 40, 1);  // 40 px away: kept
  led(img, 100, 600, 3, 255);       // a saturated LED far away (29 px): not a sun, kept
  Detector det(config());
  const auto& blobs = det.process(img, 0);
  EXPECT_EQ(det.suppressedCount(), 2);
  ASSERT_EQ(blobs.size(), 4u);
  ASSERT_TRUE(nearest(blobs, 214, 350));
  EXPECT_EQ(nearest(blobs, 240, 376)->cls, BlobClass::Background);
  ASSERT_TRUE(nearest(blobs, 240, 426));
  EXPECT_EQ(nearest(blobs, 240, 426)->cls, BlobClass::Direct);
  EXPECT_EQ(nearest(blobs, 100, 600)->cls, BlobClass::Direct);
}

TEST(Detector, PersistentStaticBlobBecomesBackground) {
  const CodeSet codes = CodeSet::generate(8, 2, 8, 3, 3);
  DetectorConfig cfg = config();
  Detector det(cfg, nullptr, &codes);
  for (int k = 0; k < 60; ++k) {
    cv::Mat img = blank();
    led(img, 50, 100, 2, 180);  // a lamp, lit every frame
    const bool bit = codes.code(0)[static_cast<std::size_t>(k % 8)];
    if (bit) led(img, 300, 500);
    const auto& blobs = det.process(img, k);
    const Blob* lamp = nearest(blobs, 50, 100);
    ASSERT_TRUE(lamp);
    if (k < cfg.background_persist_frames) {
      EXPECT_NE(lamp->cls, BlobClass::Background) << "frame " << k;
    } else {
      EXPECT_EQ(lamp->cls, BlobClass::Background) << "frame " << k;
      EXPECT_EQ(lamp->transmitter_id, -1);
    }
    if (bit && k >= 8) {
      const Blob* t = nearest(blobs, 300, 500);
      ASSERT_TRUE(t);
      EXPECT_EQ(t->cls, BlobClass::Direct) << "frame " << k;
      EXPECT_EQ(t->transmitter_id, 0);
    }
  }
}

TEST(Detector, RejectsPersistenceShorterThanACodeRun) {
  const CodeSet codes = CodeSet::generate(8, 2, 8, 3, 3);
  DetectorConfig cfg;
  cfg.background_persist_frames = 3;
  EXPECT_THROW(Detector(cfg, nullptr, &codes), std::invalid_argument);
}

namespace {

struct Scene {
  double row, col, refl_row;
};

// Two transmitters with their reflections, blinking codes 1 and 2 from `phase`; frame `drop`
// (if >= 0) is never delivered. Checks the ids from one code period after the first sighting.
void runIdentification(const CodeSet& codes, int phase, int drop) {
  const int p = codes.length();
  const Scene sc[2] = {{120, 200, 260}, {150, 550, 330}};
  const int ids[2] = {1, 2};
  Detector det(config(), nullptr, &codes);
  int first_lit[2] = {-1, -1};
  for (int k = 0; k < 3 * p; ++k) {
    bool bit[2];
    cv::Mat img = blank();
    for (int t = 0; t < 2; ++t) {
      bit[t] = codes.code(ids[t])[static_cast<std::size_t>((k + phase) % p)];
      if (bit[t]) {
        led(img, sc[t].row, sc[t].col);
        reflection(img, sc[t].refl_row, sc[t].col);
      }
    }
    if (k == drop) continue;  // the camera dropped this frame
    for (int t = 0; t < 2; ++t)
      if (bit[t] && first_lit[t] < 0) first_lit[t] = k;
    const auto& blobs = det.process(img, k);
    for (int t = 0; t < 2; ++t) {
      if (!bit[t]) continue;
      const Blob* d = nearest(blobs, sc[t].row, sc[t].col);
      const Blob* r = nearest(blobs, sc[t].refl_row, sc[t].col);
      ASSERT_TRUE(d && r);
      if (k - first_lit[t] >= p - 1) {
        EXPECT_EQ(d->transmitter_id, ids[t]) << "phase " << phase << " drop " << drop << " frame " << k;
        EXPECT_EQ(d->cls, BlobClass::Direct);
        EXPECT_EQ(r->cls, BlobClass::Reflection) << "phase " << phase << " drop " << drop << " frame " << k;
        EXPECT_EQ(r->transmitter_id, ids[t]);
        EXPECT_GT(r->extent_v_px, r->extent_h_px);
      } else if (k == first_lit[t]) {
        EXPECT_EQ(d->transmitter_id, -1);
        EXPECT_EQ(d->cls, BlobClass::Unknown);  // not identified yet
      }
    }
  }
}

}  // namespace

TEST(Detector, BlinkIdsAtEveryCyclicShift) {
  const CodeSet codes = CodeSet::generate(8, 2, 8, 3, 3);
  ASSERT_GE(codes.size(), 3u);
  for (int phase = 0; phase < codes.length(); ++phase) runIdentification(codes, phase, -1);
}

TEST(Detector, BlinkIdsWithOneDroppedFrame) {
  const CodeSet codes = CodeSet::generate(8, 2, 8, 3, 3);
  for (int phase = 0; phase < codes.length(); ++phase)
    for (int drop = 1; drop < 2 * codes.length(); ++drop) runIdentification(codes, phase, drop);
}
