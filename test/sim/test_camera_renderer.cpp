// The rendered UV camera on its own: Fresnel, LED model, geometry, reflections, determinism,
// noise and the image border.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <Eigen/Geometry>

#include <cmath>

#include "sim/camera_renderer.hpp"
#include "vision/camera_frames.hpp"
#include "vision/ocam_model.hpp"

using namespace glint::sim;
using glint::vision::OcamModel;

namespace {

const char* kCalib = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";

const OcamModel& model() {
  static const OcamModel m = OcamModel::fromFile(kCalib);
  return m;
}

BodyPose observerAt(double z_m) {
  BodyPose p;
  p.position_m = {0.0, 0.0, z_m};
  return p;
}

TransmitterState transmitterAt(int id, const Eigen::Vector3d& p_m, double yaw_rad = 0.0) {
  TransmitterState t;
  t.id = id;
  t.pose.position_m = p_m;
  t.pose.yaw_rad = yaw_rad;
  return t;
}

const RenderedSpot* find(const RenderedFrame& f, SpotKind kind, int id, int led = 0) {
  for (const auto& s : f.spots)
    if (s.kind == kind && s.transmitter_id == id && s.led == led) return &s;
  return nullptr;
}

// Sum of (value - dark) over a window around a pixel.
double windowEnergy(const cv::Mat& img, double row, double col, int half, double dark) {
  double sum = 0.0;
  for (int r = static_cast<int>(row) - half; r <= static_cast<int>(row) + half; ++r)
    for (int c = static_cast<int>(col) - half; c <= static_cast<int>(col) + half; ++c)
      sum += img.at<std::uint8_t>(r, c) - dark;
  return sum;
}

}  // namespace

TEST(Fresnel, KnownValues) {
  // Normal incidence: ((n - 1) / (n + 1))^2.
  EXPECT_NEAR(fresnelReflectance(0.0, 1.0, 1.33), 0.0201, 2e-4);
  EXPECT_NEAR(fresnelReflectance(0.0, 1.0, 1.54), std::pow(0.54 / 2.54, 2), 1e-12);
  EXPECT_NEAR(fresnelReflectance(0.0, 1.0, 1.5), 0.04, 1e-12);
  // Grazing incidence tends to 1.
  EXPECT_GT(fresnelReflectance(M_PI / 2 - 1e-4, 1.0, 1.33), 0.999);
  EXPECT_NEAR(fresnelReflectance(M_PI / 2, 1.0, 1.33), 1.0, 1e-9);
  // Brewster's angle: r_p = 0, so R = r_s^2 / 2 (water: r_s^2 = 0.1459 at 53.06 deg).
  const double brewster = std::atan(1.33);
  const double ct = std::cos(std::asin(std::sin(brewster) / 1.33));
  const double rs = (std::cos(brewster) - 1.33 * ct) / (std::cos(brewster) + 1.33 * ct);
  EXPECT_NEAR(fresnelReflectance(brewster, 1.0, 1.33), 0.5 * rs * rs, 1e-12);
  // Monotone from 0 towards grazing (unpolarised, air to water).
  double prev = 0.0;
  for (double a = 0.0; a < M_PI / 2; a += 0.01) {
    const double r = fresnelReflectance(a, 1.0, 1.33);
    EXPECT_GE(r, prev - 1e-12);
    prev = r;
  }
  // Inside the denser medium beyond the critical angle: total internal reflection.
  EXPECT_EQ(fresnelReflectance(1.2, 1.33, 1.0), 1.0);
}

TEST(LedModel, UvdarIntensity) {
  EXPECT_NEAR(uvdarIntensity(1.0, 1.0), 1.34 + 31.47 / (1.0154 * 1.0154), 1e-12);
  EXPECT_NEAR(uvdarIntensity(2.0, 0.5), 0.5 * (1.34 + 31.47 / (2.0154 * 2.0154)), 1e-12);
  EXPECT_EQ(uvdarIntensity(2.0, -0.3), 0.0);
  for (double d = 0.5; d < 50.0; d += 0.5) EXPECT_GT(uvdarIntensity(d, 1.0), uvdarIntensity(d + 0.5, 1.0));
}

TEST(MarkerLayout, ArmsAndCompactArray) {
  const MarkerLayout a = MarkerLayout::arms(4, 0.35);
  ASSERT_EQ(a.leds.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& p = a.leds[k].position_body_m;
    const auto& q = a.leds[(k + 1) % 4].position_body_m;
    EXPECT_NEAR((p - q).norm(), 0.35, 1e-12);
    EXPECT_NEAR(a.leds[k].axis_body.dot(p.normalized()), 1.0, 1e-12);  // radially out
  }
  EXPECT_NEAR(a.leds[0].position_body_m.y(), a.leds[0].position_body_m.x(), 1e-12);  // X frame
  const MarkerLayout c = MarkerLayout::compactArray(6);
  ASSERT_EQ(c.leds.size(), 1u);
  EXPECT_EQ(c.leds[0].intensity_scale, 6.0);
  EXPECT_EQ(c.leds[0].axis_body.squaredNorm(), 0.0);
}

TEST(CameraRenderer, ProjectionMatchesTheCalibration) {
  CameraRenderer r(model(), CameraRenderConfig{});
  BodyPose o = observerAt(1.0);
  o.yaw_rad = 0.4;
  o.roll_rad = 0.05;
  o.pitch_rad = -0.03;
  const Eigen::Vector3d p(3.0, 1.5, 1.8);
  const auto px = r.project(o, p);
  ASSERT_TRUE(px);
  // Same through the vision frames: world -> gravity (yaw removed) -> pixel with roll/pitch.
  const Eigen::Vector3d d = p - o.position_m;
  const Eigen::Vector3d g = Eigen::AngleAxisd(-o.yaw_rad, Eigen::Vector3d::UnitZ()) * d;
  const Eigen::Vector2d ref = glint::vision::gravityToPixel(model(), g, o.roll_rad, o.pitch_rad);
  EXPECT_NEAR((*px - ref).norm(), 0.0, 1e-9);
  // Straight ahead is the image centre.
  const auto c = r.project(observerAt(1.0), Eigen::Vector3d(5.0, 0.0, 1.0));
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->x(), model().centerRow(), 1e-9);
  EXPECT_NEAR(c->y(), model().centerCol(), 1e-9);
  // Behind the camera: not in view.
  EXPECT_FALSE(r.project(observerAt(1.0), Eigen::Vector3d(-5.0, 0.0, 1.0)));
  // A mount pitched down moves a level target up in the image.
  CameraRenderConfig pitched;
  pitched.mount_pitch_rad = 0.2;
  CameraRenderer rp(model(), pitched);
  const auto up = rp.project(observerAt(1.0), Eigen::Vector3d(5.0, 0.0, 1.0));
  ASSERT_TRUE(up);
  EXPECT_LT(up->x(), model().centerRow() - 30.0);
}

TEST(CameraRenderer, ImageBorderAndSensorNoise) {
  CameraRenderConfig cfg;
  cfg.surface = SurfaceConfig::none();
  CameraRenderer r(model(), cfg);
  const RenderedFrame f = r.render(observerAt(1.0), {}, 0);
  ASSERT_EQ(f.image.type(), CV_8UC1);
  ASSERT_EQ(f.image.rows, 480);
  ASSERT_EQ(f.image.cols, 752);
  EXPECT_TRUE(f.spots.empty());
  // Corners lie outside the image circle and are dark; the mask has both parts.
  EXPECT_EQ(f.image.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(f.image.at<std::uint8_t>(479, 751), 0);
  const int inside = cv::countNonZero(r.imageCircleMask());
  EXPECT_GT(inside, 300000);
  EXPECT_LT(inside, 480 * 752);
  // Inside: the dark level with read noise, nowhere near a detection threshold.
  cv::Scalar mean, stddev;
  cv::meanStdDev(f.image, mean, stddev, r.imageCircleMask());
  EXPECT_NEAR(mean[0], cfg.dark_level_dn, 0.2);
  EXPECT_NEAR(stddev[0], cfg.read_noise_dn, 0.3);
  double mn, mx;
  cv::minMaxLoc(f.image, &mn, &mx);
  EXPECT_LT(mx, 25.0);
}

TEST(CameraRenderer, DeterministicUnderSeed) {
  CameraRenderConfig cfg;
  cfg.surface = SurfaceConfig::waterRough();
  cfg.lamps.push_back({Eigen::Vector3d(6.0, -3.0, 3.0), 6.0, true});
  const std::vector<TransmitterState> tx = {transmitterAt(0, {5.0, 0.5, 1.5}, 0.3),
                                            transmitterAt(1, {9.0, -2.0, 2.0}, 1.0)};
  CameraRenderer a(model(), cfg), b(model(), cfg);
  RenderedFrame fa, fb;
  a.render(observerAt(1.2), tx, 7, fa);
  a.render(observerAt(1.2), tx, 8, fa);  // history must not matter
  a.render(observerAt(1.2), tx, 7, fa);
  b.render(observerAt(1.2), tx, 7, fb);
  EXPECT_EQ(cv::norm(fa.image, fb.image, cv::NORM_INF), 0.0);
  ASSERT_EQ(fa.spots.size(), fb.spots.size());
  for (std::size_t k = 0; k < fa.spots.size(); ++k) {
    EXPECT_EQ(fa.spots[k].row_px, fb.spots[k].row_px);
    EXPECT_EQ(fa.spots[k].col_px, fb.spots[k].col_px);
  }
  // Another frame, or another seed: other noise.
  RenderedFrame f8 = a.render(observerAt(1.2), tx, 8);
  EXPECT_GT(cv::norm(fa.image, f8.image, cv::NORM_L1), 1e4);
  cfg.seed = 2;
  CameraRenderer c(model(), cfg);
  const RenderedFrame fc = c.render(observerAt(1.2), tx, 7);
  EXPECT_GT(cv::norm(fa.image, fc.image, cv::NORM_L1), 1e4);
}

TEST(CameraRenderer, BrightnessFallsWithDistance) {
  CameraRenderConfig cfg;
  cfg.surface = SurfaceConfig::none();
  cfg.read_noise_dn = 0.0;
  cfg.exposure_ms = 0.3;  // keep the spots below saturation to compare their energy
  cfg.markers = MarkerLayout::compactArray(1);
  CameraRenderer r(model(), cfg);
  double prev_energy = 1e18, prev_peak = 1e18, prev_sigma = 1e18;
  for (double d : {1.5, 3.0, 6.0, 12.0, 24.0}) {
    const RenderedFrame f = r.render(observerAt(1.0), {transmitterAt(0, {d, 0.0, 1.0})}, 0);
    const RenderedSpot* s = find(f, SpotKind::Led, 0);
    ASSERT_TRUE(s);
    const double e = windowEnergy(f.image, s->row_px, s->col_px, 8, cfg.dark_level_dn);
    EXPECT_NEAR(e, s->energy_dn, 0.05 * s->energy_dn + 20.0) << d;
    EXPECT_LT(e, prev_energy) << d;
    EXPECT_LT(s->peak_dn, prev_peak) << d;
    EXPECT_LT(s->sigma_major_px, prev_sigma) << d;  // the UVDAR disc shrinks too
    prev_energy = e;
    prev_peak = s->peak_dn;
    prev_sigma = s->sigma_major_px;
  }
  // Viewing angle: an arm LED pointing away from the camera is dark, one facing it bright.
  CameraRenderConfig arms = cfg;
  arms.markers = MarkerLayout::arms(4, 0.35);
  CameraRenderer ra(model(), arms);
  const RenderedFrame f = ra.render(observerAt(1.0), {transmitterAt(0, {4.0, 0.0, 1.0})}, 0);
  // Transmitter yaw 0: LEDs 1 (135 deg) and 2 (225 deg) face the camera at -x, 0 and 3 face away.
  const RenderedSpot* front = find(f, SpotKind::Led, 0, 1);
  const RenderedSpot* back = find(f, SpotKind::Led, 0, 0);
  ASSERT_TRUE(front && back);
  EXPECT_GT(front->peak_dn, 10.0);
  EXPECT_EQ(back->peak_dn, 0.0);
}

TEST(CameraRenderer, ReflectionBelowTheLedAndVerticallyElongated) {
  CameraRenderConfig cfg;
  cfg.markers = MarkerLayout::compactArray(4);
  CameraRenderer r(model(), cfg);
  for (double d : {3.0, 6.0, 10.0}) {
    const double z_o = 1.2, h = 1.6;
    const RenderedFrame f = r.render(observerAt(z_o), {transmitterAt(0, {d, 0.8, h})}, 0);
    const RenderedSpot* led = find(f, SpotKind::Led, 0);
    const RenderedSpot* refl = find(f, SpotKind::Reflection, 0);
    ASSERT_TRUE(led && refl) << d;
    EXPECT_GT(refl->row_px, led->row_px + 20.0) << d;     // below
    EXPECT_NEAR(refl->col_px, led->col_px, 0.1 * (refl->row_px - led->row_px)) << d;
    EXPECT_GT(refl->sigma_major_px, 1.05 * refl->sigma_minor_px) << d;
    EXPECT_LT(std::abs(std::sin(refl->major_angle_rad)), 0.3) << d;  // along the rows
    // The specular point is where the camera's mirror image sees the LED: the mirrored LED.
    const auto mirrored = r.project(observerAt(z_o), Eigen::Vector3d(d, 0.8, -h));
    ASSERT_TRUE(mirrored);
    EXPECT_NEAR(refl->specular_row_px, mirrored->x(), 1e-6);
    EXPECT_NEAR(refl->specular_col_px, mirrored->y(), 1e-6);
    EXPECT_EQ(refl->row_px, refl->specular_row_px);  // a static floor: no wave shift
    // Fresnel at the incidence angle (PVC), angle from the geometry.
    const double incidence = std::atan2(d * z_o / (z_o + h) * std::hypot(1.0, 0.8 / d), z_o);
    EXPECT_NEAR(refl->incidence_rad, incidence, 1e-6);
    EXPECT_NEAR(refl->fresnel, fresnelReflectance(incidence, 1.0, 1.54), 1e-9);
    EXPECT_LT(refl->energy_dn, led->energy_dn);
  }
  // Rougher surface, wider glint.
  CameraRenderConfig rough = cfg;
  rough.surface.slope_sigma_rad = 0.02;
  CameraRenderer rr(model(), rough);
  const RenderedFrame fs = r.render(observerAt(1.2), {transmitterAt(0, {6.0, 0.0, 1.6})}, 0);
  const RenderedFrame fr = rr.render(observerAt(1.2), {transmitterAt(0, {6.0, 0.0, 1.6})}, 0);
  const RenderedSpot* smooth = find(fs, SpotKind::Reflection, 0);
  const RenderedSpot* wide = find(fr, SpotKind::Reflection, 0);
  ASSERT_TRUE(smooth && wide);
  EXPECT_GT(wide->sigma_major_px, 2.0 * smooth->sigma_major_px);
  EXPECT_GT(wide->sigma_major_px, 1.8 * wide->sigma_minor_px);  // a vertical streak
  EXPECT_LT(std::abs(std::sin(wide->major_angle_rad)), 0.2);
  // No surface: no reflection.
  CameraRenderConfig dry = cfg;
  dry.surface = SurfaceConfig::none();
  CameraRenderer rd(model(), dry);
  EXPECT_FALSE(find(rd.render(observerAt(1.2), {transmitterAt(0, {6.0, 0.0, 1.6})}, 0),
                    SpotKind::Reflection, 0));
}

TEST(CameraRenderer, WaterWavesMoveTheGlint) {
  CameraRenderConfig cfg;
  cfg.surface = SurfaceConfig::waterRough();
  cfg.markers = MarkerLayout::compactArray(4);
  CameraRenderer r(model(), cfg);
  const std::vector<TransmitterState> tx = {transmitterAt(0, {12.0, 1.0, 3.0})};
  double min_row = 1e9, max_row = -1e9;
  for (int k = 0; k < 60; k += 5) {
    const RenderedFrame f = r.render(observerAt(3.0), tx, k);
    const RenderedSpot* s = find(f, SpotKind::Reflection, 0);
    ASSERT_TRUE(s);
    min_row = std::min(min_row, s->row_px);
    max_row = std::max(max_row, s->row_px);
    EXPECT_NEAR(s->fresnel, fresnelReflectance(s->incidence_rad, 1.0, 1.33), 1e-12);
    EXPECT_GT(s->specular_row_px, find(f, SpotKind::Led, 0)->row_px);
  }
  EXPECT_GT(max_row - min_row, 1.0);  // the glint wanders with the waves
}

TEST(CameraRenderer, BlinkCodesSwitchLedsAndReflections) {
  const glint::vision::CodeSet codes = glint::vision::CodeSet::generate(8, 2, 8, 3, 3);
  CameraRenderConfig cfg;
  cfg.markers = MarkerLayout::compactArray(4);
  CameraRenderer r(model(), cfg, &codes);
  TransmitterState t = transmitterAt(3, {5.0, 0.0, 1.5});
  t.code_phase = 2;
  for (int k = 0; k < 16; ++k) {
    const RenderedFrame f = r.render(observerAt(1.2), {t}, k);
    const bool bit = codes.code(3)[static_cast<std::size_t>((k + 2) % 8)] != 0;
    EXPECT_EQ(r.blinkBit(3, 2, k), bit);
    const RenderedSpot* led = find(f, SpotKind::Led, 3);
    const RenderedSpot* refl = find(f, SpotKind::Reflection, 3);
    ASSERT_TRUE(led && refl);
    EXPECT_EQ(led->lit, bit);
    EXPECT_EQ(refl->lit, bit);
    const int v = f.image.at<std::uint8_t>(static_cast<int>(std::lround(led->row_px)),
                                           static_cast<int>(std::lround(led->col_px)));
    if (bit) EXPECT_GT(v, 150) << k;
    else EXPECT_LT(v, 20) << k;
  }
  // Default phases come from the seed and the id.
  EXPECT_GE(r.codePhase(5), 0);
  EXPECT_LT(r.codePhase(5), 8);
}

TEST(CameraRenderer, FromWorldTruth) {
  TruthEvent truth;
  truth.agents.resize(3);
  for (int i = 0; i < 3; ++i) {
    truth.agents[i].id = i;
    truth.agents[i].position_m = {3.0 * i, 0.2 * i, 1.5};
    truth.agents[i].yaw_rad = 0.1 * i;
  }
  const auto tx = transmittersFromTruth(truth, 0);
  ASSERT_EQ(tx.size(), 2u);
  EXPECT_EQ(tx[0].id, 1);
  EXPECT_EQ(tx[1].pose.position_m, truth.agents[2].position_m);
  const BodyPose o = poseFromTruth(truth.agents[0], 0.01, 0.02);
  EXPECT_EQ(o.roll_rad, 0.01);
  CameraRenderer r(model(), CameraRenderConfig{});
  const RenderedFrame f = r.render(o, tx, 0);
  int leds = 0;
  for (const auto& s : f.spots) leds += s.kind == SpotKind::Led;
  EXPECT_EQ(leds, 8);  // both aircraft ahead, 4 arm LEDs each
}
