// The detector (vision/detector) on rendered frames, which must show that it finds what a camera
// of the swarm needs found:
//   - >= 99 % of the LEDs that are 4 px or more from every other light found, centroid error
//     <= 0.3 px (max, over every found LED), no false positives; an LED whose blob merged with
//     another LED's (possible just over 4 px apart when saturated) counts as missed;
//   - reflections classed as reflections, lamps as background, blobs near the sun suppressed;
//   - ids decoded within one code period of the first sighting, also with one frame dropped.
// An LED "in the image" is one whose rendered peak clears the threshold by a margin (arm LEDs
// seen from behind are dark: UVDAR's max(0, cos) emission).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>

#include "sim/camera_renderer.hpp"
#include "vision/camera_frames.hpp"
#include "vision/detector.hpp"
#include "vision/ocam_model.hpp"

using namespace glint::sim;
using namespace glint::vision;

namespace {

const char* kCalib = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";

const OcamModel& model() {
  static const OcamModel m = OcamModel::fromFile(kCalib);
  return m;
}

constexpr int kThreshold = 40;
constexpr double kExpectedPeakDn = 2.0 * kThreshold;  // "in the image": well above the threshold

DetectorConfig detectorConfig() {
  DetectorConfig c;
  c.threshold = kThreshold;
  c.sigma = kThreshold;
  return c;
}

BodyPose observerAt(double x, double y, double z, double yaw = 0.0) {
  BodyPose p;
  p.position_m = {x, y, z};
  p.yaw_rad = yaw;
  return p;
}

TransmitterState transmitterAt(int id, const Eigen::Vector3d& p_m, double yaw_rad = 0.0) {
  TransmitterState t;
  t.id = id;
  t.pose.position_m = p_m;
  t.pose.yaw_rad = yaw_rad;
  return t;
}

bool isLight(const RenderedSpot& s) { return s.lit && s.peak_dn > 0.0; }

// Could a blob at (row, col) be light of spot s? (inside its 4-sigma ellipse, plus 2 px)
bool explains(const RenderedSpot& s, double row, double col) {
  if (s.kind == SpotKind::Sun) return std::hypot(row - s.row_px, col - s.col_px) <= s.sigma_major_px + 60.0;
  return std::hypot(row - s.row_px, col - s.col_px) <= 4.0 * s.sigma_major_px + 2.0;
}

const Blob* nearestBlob(const std::vector<Blob>& blobs, double row, double col, double tol) {
  const Blob* best = nullptr;
  double bd = tol;
  for (const auto& b : blobs) {
    const double d = std::hypot(b.row - row, b.col - col);
    if (d <= bd) { bd = d; best = &b; }
  }
  return best;
}

struct Stats {
  int expected = 0, found = 0, false_pos = 0, blobs = 0;
  int merged = 0;  // expected LEDs whose nearest blob also holds another LED (counted as missed)
  double max_err = 0.0, sum_err = 0.0, merged_max_err = 0.0;
  std::vector<double> errs;
  double percentile(double q) const {
    if (errs.empty()) return 0.0;
    std::vector<double> e = errs;
    std::sort(e.begin(), e.end());
    return e[std::min(e.size() - 1, static_cast<std::size_t>(q * static_cast<double>(e.size())))];
  }
  int refl_expected = 0, refl_found = 0;
  double refl_sum_err = 0.0;
  void print(const char* name) const {
    std::printf("[%s] LEDs expected %d found %d (%.2f %%), centroid error mean %.3f p95 %.3f p99 %.3f "
                "max %.3f px, merged with another LED %d (max error %.3f px), false positives %d of %d blobs; "
                "reflections %d/%d found, mean error %.3f px\n",
                name, expected, found, expected ? 100.0 * found / expected : 0.0,
                found ? sum_err / found : 0.0, percentile(0.95), percentile(0.99), max_err, merged, merged_max_err,
                false_pos, blobs, refl_found, refl_expected, refl_found ? refl_sum_err / refl_found : 0.0);
  }
};

// Scores one frame's blobs against the renderer's truth.
void score(const RenderedFrame& f, const std::vector<Blob>& blobs, Stats& st) {
  st.blobs += static_cast<int>(blobs.size());
  for (std::size_t i = 0; i < f.spots.size(); ++i) {
    const RenderedSpot& s = f.spots[i];
    if (!isLight(s) || s.peak_dn < kExpectedPeakDn) continue;
    if (s.kind == SpotKind::Led) {
      // Isolated: 4 px or more from every other LED, and outside every other light's glint.
      bool isolated = true;
      for (std::size_t j = 0; j < f.spots.size() && isolated; ++j) {
        if (j == i || !isLight(f.spots[j])) continue;
        const RenderedSpot& o = f.spots[j];
        const double d = std::hypot(o.row_px - s.row_px, o.col_px - s.col_px);
        if (o.kind == SpotKind::Led && d < 4.0) isolated = false;
        if (o.kind != SpotKind::Led && d < 4.0 * o.sigma_major_px + 4.0) isolated = false;
      }
      if (!isolated) continue;
      ++st.expected;
      const Blob* b = nearestBlob(blobs, s.row_px, s.col_px, 1.0);
      if (!b) continue;
      // Merged: another LED bright enough to be lit sits inside this blob's box (two saturated
      // LEDs a little over 4 px apart can touch above the threshold). Connected components
      // cannot split them, so no centroid of the blob is this LED's: a miss, not a found LED.
      bool merged = false;
      for (std::size_t j = 0; j < f.spots.size() && !merged; ++j) {
        const RenderedSpot& o = f.spots[j];
        if (j == i || o.kind != SpotKind::Led || !isLight(o) || o.peak_dn <= kThreshold) continue;
        merged = o.row_px >= b->box.row - 0.5 && o.row_px <= b->box.bottom() + 0.5 &&
                 o.col_px >= b->box.col - 0.5 && o.col_px <= b->box.right() + 0.5;
      }
      const double e = std::hypot(b->row - s.row_px, b->col - s.col_px);
      if (merged) {
        ++st.merged;
        st.merged_max_err = std::max(st.merged_max_err, e);
        continue;
      }
      ++st.found;
      st.sum_err += e;
      st.errs.push_back(e);
      st.max_err = std::max(st.max_err, e);
      if (e > 0.3 && std::getenv("GLINT_RENDER_DEBUG"))
        std::printf("  err %.2f at (%.1f, %.1f) peak %.0f sigma %.2f area %d box %dx%d range %.1f\n", e, s.row_px,
                    s.col_px, s.peak_dn, s.sigma_major_px, b->area_px, b->box.height, b->box.width, s.range_m);
      if (e > 0.3 && std::getenv("GLINT_RENDER_DEBUG"))
        for (const auto& o : f.spots)
          if (&o != &s && isLight(o) && std::hypot(o.row_px - s.row_px, o.col_px - s.col_px) < 10.0)
            std::printf("    near: %s at (%.1f, %.1f) peak %.0f sigma %.2f, %.2f px away\n", toString(o.kind),
                        o.row_px, o.col_px, o.peak_dn, o.sigma_major_px,
                        std::hypot(o.row_px - s.row_px, o.col_px - s.col_px));
    } else if (s.kind == SpotKind::Reflection) {
      ++st.refl_expected;
      const Blob* b = nearestBlob(blobs, s.row_px, s.col_px, 0.5 * s.sigma_major_px + 1.5);
      if (!b) continue;
      ++st.refl_found;
      st.refl_sum_err += std::hypot(b->row - s.row_px, b->col - s.col_px);
    }
  }
  for (const auto& b : blobs) {
    bool ok = false;
    for (const auto& s : f.spots)
      if (isLight(s) && explains(s, b.row, b.col)) { ok = true; break; }
    if (!ok) ++st.false_pos;
  }
}

// Random indoor scenes: the observer 1-1.5 m above a PVC floor, 1-4 transmitters 2-20 m away
// in front, arm layouts and compact arrays, random yaw, small attitudes.
Stats runRandomScenes(int frames, const CameraRenderConfig& base, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const MarkerLayout arms = MarkerLayout::arms(4, 0.35), compact = MarkerLayout::compactArray(4);
  Stats st;
  CameraRenderConfig cfg = base;
  cfg.seed = seed;
  CameraRenderer r(model(), cfg);
  RenderedFrame f;
  for (int k = 0; k < frames; ++k) {
    BodyPose o = observerAt(0.0, 0.0, 1.0 + 0.5 * u(rng), 2.0 * M_PI * u(rng));
    o.roll_rad = 0.06 * (2.0 * u(rng) - 1.0);
    o.pitch_rad = 0.06 * (2.0 * u(rng) - 1.0);
    std::vector<TransmitterState> tx;
    const int n = 1 + static_cast<int>(4.0 * u(rng));
    for (int i = 0; i < std::min(n, 4); ++i) {
      const double range = 2.0 + 18.0 * u(rng), az = o.yaw_rad + 1.2 * (2.0 * u(rng) - 1.0);
      TransmitterState t = transmitterAt(i, {range * std::cos(az), range * std::sin(az), 1.0 + 1.5 * u(rng)},
                                         2.0 * M_PI * u(rng));
      t.markers = u(rng) < 0.6 ? &arms : &compact;
      tx.push_back(t);
    }
    r.render(o, tx, k, f);
    const auto blobs = detectSingleFrame(f.image, detectorConfig(), &model(), o.roll_rad, o.pitch_rad);
    score(f, blobs, st);
  }
  return st;
}

}  // namespace

TEST(RenderedFrames, LedsFoundWithSubPixelCentroids) {
  const Stats st = runRandomScenes(300, CameraRenderConfig{}, 11);
  st.print("pvc floor");
  ASSERT_GT(st.expected, 1000);
  EXPECT_GE(st.found, 0.99 * st.expected);
  // Required: every found LED's intensity-weighted centroid within 0.3 px.
  EXPECT_LE(st.max_err, 0.3);
  EXPECT_LE(st.sum_err / st.found, 0.1);
  EXPECT_LE(st.percentile(0.95), 0.15);
  EXPECT_LE(st.merged, 0.005 * st.expected);
  EXPECT_EQ(st.false_pos, 0);
  EXPECT_GE(st.refl_found, 0.98 * st.refl_expected);
}

TEST(RenderedFrames, LedsFoundOverRoughWater) {
  CameraRenderConfig cfg;
  cfg.surface = SurfaceConfig::waterRough();
  const Stats st = runRandomScenes(150, cfg, 12);
  st.print("rough water");
  ASSERT_GT(st.expected, 500);
  EXPECT_GE(st.found, 0.99 * st.expected);
  // Required: every found LED's intensity-weighted centroid within 0.3 px.
  EXPECT_LE(st.max_err, 0.3);
  EXPECT_LE(st.sum_err / st.found, 0.1);
  EXPECT_LE(st.percentile(0.95), 0.15);
  EXPECT_LE(st.merged, 0.005 * st.expected);
  EXPECT_EQ(st.false_pos, 0);
}

namespace {

// Blinking transmitters, lamps and their reflections over a PVC floor; frame `drop` is never
// delivered to the detector. Checks classes and ids from one code period after first sighting.
void runClassification(int drop, int phase_offset) {
  const CodeSet codes = CodeSet::generate(8, 2, 8, 3, 3);
  const int p = codes.length();
  CameraRenderConfig cfg;
  cfg.exposure_ms = 20.0;  // Table I's upper end: floor reflections of arm LEDs are faint
  cfg.lamps.push_back({Eigen::Vector3d(7.0, -4.0, 3.2), 6.0, true});
  cfg.lamps.push_back({Eigen::Vector3d(5.0, 3.5, 2.8), 4.0, true});
  CameraRenderer r(model(), cfg, &codes);
  const MarkerLayout compact = MarkerLayout::compactArray(4);
  std::vector<TransmitterState> tx = {transmitterAt(1, {4.0, 0.6, 1.6}, 0.3),
                                      transmitterAt(2, {7.0, -1.5, 2.0}, 2.0),
                                      transmitterAt(4, {10.0, 1.8, 1.2}, 0.0)};
  tx[2].markers = &compact;
  for (std::size_t i = 0; i < tx.size(); ++i) tx[i].code_phase = static_cast<int>(i * 3 + phase_offset) % p;
  const BodyPose o = observerAt(0.0, 0.0, 1.3);
  Detector det(detectorConfig(), &model(), &codes);
  std::map<int, int> first_lit;  // transmitter id -> frame
  int checked_direct = 0, checked_refl = 0, checked_lamp = 0;
  RenderedFrame f;
  for (int k = 0; k < 60; ++k) {
    r.render(o, tx, k, f);
    if (k == drop) continue;
    const auto& blobs = det.process(f.image, k, o.roll_rad, o.pitch_rad);
    for (const auto& s : f.spots)
      if (s.kind == SpotKind::Led && isLight(s) && !first_lit.count(s.transmitter_id))
        first_lit[s.transmitter_id] = k;
    for (const auto& s : f.spots) {
      if (std::getenv("GLINT_RENDER_DEBUG") && k == 20)
        std::printf("  %s %d/%d lit %d peak %.0f at (%.1f, %.1f) sigma %.1f x %.1f\n", toString(s.kind),
                    s.transmitter_id, s.led, s.lit, s.peak_dn, s.row_px, s.col_px, s.sigma_major_px, s.sigma_minor_px);
      if (!isLight(s) || s.peak_dn < kExpectedPeakDn) continue;
      const double tol = s.kind == SpotKind::Led || s.kind == SpotKind::Lamp ? 1.5 : 0.5 * s.sigma_major_px + 1.5;
      const Blob* b = nearestBlob(blobs, s.row_px, s.col_px, tol);
      ASSERT_TRUE(b) << toString(s.kind) << " " << s.transmitter_id << " frame " << k;
      const bool settled_id = s.transmitter_id >= 0 && first_lit.count(s.transmitter_id) &&
                              k - first_lit[s.transmitter_id] >= p - 1;
      switch (s.kind) {
        case SpotKind::Led:
          if (!settled_id) break;
          EXPECT_EQ(b->cls, BlobClass::Direct) << "frame " << k << " tx " << s.transmitter_id;
          EXPECT_EQ(b->transmitter_id, s.transmitter_id) << "frame " << k;
          ++checked_direct;
          break;
        case SpotKind::Reflection:
          if (!settled_id) break;
          EXPECT_EQ(b->cls, BlobClass::Reflection) << "frame " << k << " tx " << s.transmitter_id;
          EXPECT_EQ(b->transmitter_id, s.transmitter_id) << "frame " << k;
          EXPECT_GT(b->extent_v_px, b->extent_h_px);
          ++checked_refl;
          break;
        case SpotKind::Lamp:
        case SpotKind::LampReflection:
          if (k <= detectorConfig().background_persist_frames + 1) break;
          EXPECT_EQ(b->cls, BlobClass::Background) << "frame " << k;
          EXPECT_EQ(b->transmitter_id, -1);
          ++checked_lamp;
          break;
        case SpotKind::Sun: break;
      }
    }
  }
  EXPECT_GT(checked_direct, 100);
  EXPECT_GT(checked_refl, 40);
  EXPECT_GT(checked_lamp, 40);
}

}  // namespace

TEST(RenderedFrames, ReflectionsLampsAndIds) {
  for (int phase = 0; phase < 8; phase += 3) runClassification(-1, phase);
}

TEST(RenderedFrames, IdsWithOneDroppedFrame) {
  for (int drop : {2, 5, 9, 13}) runClassification(drop, drop % 8);
}

TEST(RenderedFrames, BlobsNearTheSunSuppressed) {
  CameraRenderConfig cfg;
  cfg.sun.enabled = true;
  cfg.sun.azimuth_rad = 0.5;
  cfg.sun.elevation_rad = 0.25;
  cfg.markers = MarkerLayout::compactArray(4);
  CameraRenderer r(model(), cfg);
  const BodyPose o = observerAt(0.0, 0.0, 1.2);
  const double ce = std::cos(cfg.sun.elevation_rad);
  const Eigen::Vector3d sun_dir(ce * std::cos(0.5), ce * std::sin(0.5), std::sin(0.25));
  const auto sun_px = r.project(o, o.position_m + 1e3 * sun_dir);
  ASSERT_TRUE(sun_px);
  // One transmitter just beside the glare (< 25 px from its saturated edge), one far from it.
  auto placeAt = [&](double row, double col, double range_m) -> Eigen::Vector3d {
    const Eigen::Vector3d b = pixelToBody(model(), row, col);  // yaw 0, level: world = body
    return o.position_m + range_m * b;
  };
  const double edge = cfg.sun.radius_px + 2.35 * cfg.sun.halo_px;
  const Eigen::Vector3d near_sun = placeAt(sun_px->x(), sun_px->y() - edge - 12.0, 6.0);
  const Eigen::Vector3d far_away = placeAt(sun_px->x() + 40.0, sun_px->y() + 250.0, 6.0);
  const RenderedFrame f = r.render(o, {transmitterAt(0, near_sun), transmitterAt(1, far_away)}, 0);
  Detector det(detectorConfig(), &model());
  const auto& blobs = det.process(f.image, 0);
  EXPECT_GE(det.suppressedCount(), 1);
  const RenderedSpot* near_led = nullptr;
  const RenderedSpot* far_led = nullptr;
  for (const auto& s : f.spots) {
    if (s.kind == SpotKind::Led && s.transmitter_id == 0) near_led = &s;
    if (s.kind == SpotKind::Led && s.transmitter_id == 1) far_led = &s;
  }
  ASSERT_TRUE(near_led && far_led);
  EXPECT_GT(near_led->peak_dn, kExpectedPeakDn);
  EXPECT_FALSE(nearestBlob(blobs, near_led->row_px, near_led->col_px, 3.0));  // suppressed
  const Blob* fb = nearestBlob(blobs, far_led->row_px, far_led->col_px, 1.5);
  ASSERT_TRUE(fb);
  EXPECT_EQ(fb->cls, BlobClass::Direct);
  const Blob* sun = nearestBlob(blobs, sun_px->x(), sun_px->y(), 5.0);
  ASSERT_TRUE(sun);
  EXPECT_EQ(sun->cls, BlobClass::Background);
}
