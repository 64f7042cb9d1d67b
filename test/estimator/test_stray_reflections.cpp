// A transmitter's second glint labelled "direct" by the detector (estimator/sources/stray_reflections.hpp):
// counted as a reflection, so the direct bearing stays on the transmitter. Geometry: the observer's
// BlueFOX UV fisheye level at 1.5 m over the surface (frame G: x forward, y left, z up), the
// transmitter 20 m out, 2.5 m above the surface, its two LEDs 0.35 m apart across the view.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "estimator/sources/camera_frame.hpp"
#include "estimator/sources/stray_reflections.hpp"
#include "vision/camera_frames.hpp"

namespace ge = glint::estimator;
using Eigen::Vector3d;

namespace {

const glint::vision::OcamModel& model() {
  static const auto m =
      glint::vision::OcamModel::fromFile(std::string(GLINT_SOURCE_DIR) + "/config/cameras/calib_results_bf_uv_fe.txt");
  return m;
}

constexpr double kZoM = 1.5;

ge::BlobSample blobAt(const Vector3d& p_G, ge::BlobKind kind, int area, bool mirrored) {
  const Vector3d q = mirrored ? Vector3d(p_G.x(), p_G.y(), -2.0 * kZoM - p_G.z()) : p_G;
  const Eigen::Vector2d px = glint::vision::gravityToPixel(model(), q, 0.0, 0.0);
  ge::BlobSample b;
  b.transmitter_id = 1;
  b.kind = kind;
  b.row_px = px.x();
  b.col_px = px.y();
  b.area_px = area;
  return b;
}

double elevationDeg(const Vector3d& b) { return std::atan2(b.z(), std::hypot(b.x(), b.y())) * 180.0 / M_PI; }

}  // namespace

// The LEDs merged into one direct blob, their glints apart: one glint paired, the other left
// labelled direct. Without the correction the direct bearing falls halfway to the water.
TEST(StrayReflections, SecondGlintLabelledDirectIsAReflection) {
  const Vector3d centre(20.0, 0.0, 1.0), led_a(20.0, 0.175, 1.0), led_b(20.0, -0.175, 1.0);
  ge::BlobFrame f;
  f.height_m = kZoM;
  f.blobs = {blobAt(centre, ge::BlobKind::kDirect, 28, false), blobAt(led_a, ge::BlobKind::kReflection, 15, true),
             blobAt(led_b, ge::BlobKind::kDirect, 15, true)};
  const ge::TransmitterView v = ge::groupByTransmitter(f, 0, model(), 0.0).at(1);
  ASSERT_EQ(v.direct.size(), 1u);
  EXPECT_NEAR(elevationDeg(v.measurement.direct), elevationDeg(centre), 0.1);
  ASSERT_TRUE(v.measurement.has_reflection);
  // The merged reflection is between the two glints: at the mirror image's elevation.
  EXPECT_NEAR(elevationDeg(v.measurement.reflection), elevationDeg(Vector3d(20.0, 0.0, -2.0 * kZoM - 1.0)), 0.1);
}

// Real markers stay direct: two LEDs 0.35 m apart vertically at 8 m (close in elevation), and a
// transmitter below the camera's height (its direct blob below the horizon) with its reflection.
TEST(StrayReflections, RealMarkersStayDirect) {
  {
    ge::BlobFrame f;
    f.height_m = kZoM;
    f.blobs = {blobAt(Vector3d(8.0, 0.0, -0.2), ge::BlobKind::kDirect, 15, false),
               blobAt(Vector3d(8.0, 0.0, -0.55), ge::BlobKind::kDirect, 15, false),
               blobAt(Vector3d(8.0, 0.0, -0.2), ge::BlobKind::kReflection, 15, true)};
    std::vector<Vector3d> bearings;
    for (const auto& b : f.blobs) bearings.push_back(ge::pixelToG(model(), b.row_px, b.col_px, 0, 0, 0));
    const auto kinds = ge::correctedKinds(f, bearings);
    EXPECT_EQ(kinds[0], ge::BlobKind::kDirect);
    EXPECT_EQ(kinds[1], ge::BlobKind::kDirect);
    EXPECT_EQ(kinds[2], ge::BlobKind::kReflection);
  }
  {
    // Another transmitter's glint under this one's second marker: only the same id's reflections count.
    ge::BlobFrame f;
    f.height_m = kZoM;
    f.blobs = {blobAt(Vector3d(20.0, 0.0, 1.0), ge::BlobKind::kDirect, 15, false),
               blobAt(Vector3d(20.0, 0.0, -1.4), ge::BlobKind::kDirect, 15, false),
               blobAt(Vector3d(20.0, 0.0, 1.0), ge::BlobKind::kReflection, 15, true)};
    f.blobs[2].transmitter_id = 2;
    std::vector<Vector3d> bearings;
    for (const auto& b : f.blobs) bearings.push_back(ge::pixelToG(model(), b.row_px, b.col_px, 0, 0, 0));
    const auto kinds = ge::correctedKinds(f, bearings);
    EXPECT_EQ(kinds[1], ge::BlobKind::kDirect);
  }
  // Bearings that do not match the blobs: nothing changes.
  ge::BlobFrame f;
  f.blobs.resize(2);
  EXPECT_EQ(ge::correctedKinds(f, {}).size(), 2u);
}

// The glint identified, its direct blob not yet: the glint is not taken as the direct light (the
// transmitter is left out of the frame); with a reflection of its own it stays direct.
TEST(StrayReflections, GlintUnderAnUnidentifiedBlobIsNotDirect) {
  const Vector3d p(4.0, 0.5, 0.0);
  ge::BlobFrame f;
  f.height_m = kZoM;
  f.blobs = {blobAt(p, ge::BlobKind::kOther, 40, false), blobAt(p, ge::BlobKind::kDirect, 30, true)};
  f.blobs[0].transmitter_id = -1;
  EXPECT_EQ(ge::groupByTransmitter(f, 0, model(), 0.0).count(1), 0u);
  // A real direct blob below the horizon (a transmitter lower than the camera) with its paired
  // reflection and an unidentified blob above: direct.
  const Vector3d low(4.0, 0.5, -0.8);
  f.blobs = {blobAt(Vector3d(4.0, 0.5, 1.0), ge::BlobKind::kOther, 40, false), blobAt(low, ge::BlobKind::kDirect, 30, false),
             blobAt(low, ge::BlobKind::kReflection, 30, true)};
  f.blobs[0].transmitter_id = -1;
  const auto views = ge::groupByTransmitter(f, 0, model(), 0.0);
  ASSERT_EQ(views.count(1), 1u);
  EXPECT_NEAR(elevationDeg(views.at(1).measurement.direct), elevationDeg(low), 0.1);
  // An unidentified blob just above the "direct" one, both below the horizon: as a mirror pair
  // they would put the transmitter 3.4 m under the surface (R 39 m); the direct blob stays.
  f.blobs = {blobAt(Vector3d(4.0, 0.5, -0.5), ge::BlobKind::kOther, 40, false), blobAt(low, ge::BlobKind::kDirect, 30, false)};
  f.blobs[0].transmitter_id = -1;
  EXPECT_EQ(ge::groupByTransmitter(f, 0, model(), 0.0).count(1), 1u);
}

// The direct blob unidentified for a few frames and the two glints paired with each other (the
// upper one taken as direct, 0.2 px above the other): a pair that would mirror a transmitter
// beyond 200 m is two glints; the transmitter is left out of the frame. A real pair 20 m out stays.
TEST(StrayReflections, TwoGlintsPairedWithEachOtherAreNotDirect) {
  const Vector3d a(20.0, 0.175, 1.0), b(20.0, -0.175, 1.0);
  ge::BlobFrame f;
  f.height_m = kZoM;
  f.blobs = {blobAt(Vector3d(20.0, 0.0, 1.0), ge::BlobKind::kOther, 28, false), blobAt(a, ge::BlobKind::kDirect, 15, true),
             blobAt(b, ge::BlobKind::kReflection, 15, true)};
  f.blobs[0].transmitter_id = -1;
  f.blobs[1].row_px -= 0.2;  // the "direct" glint just above the other
  EXPECT_EQ(ge::groupByTransmitter(f, 0, model(), 0.0).count(1), 0u);
  f.blobs = {blobAt(a, ge::BlobKind::kDirect, 15, false), blobAt(a, ge::BlobKind::kReflection, 15, true)};
  const auto views = ge::groupByTransmitter(f, 0, model(), 0.0);
  ASSERT_EQ(views.count(1), 1u);
  EXPECT_TRUE(views.at(1).measurement.has_reflection);
}
