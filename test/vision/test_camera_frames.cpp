// Model <-> body frame and the roll/pitch compensation of paper 000's Eqs. 2-3.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "vision/camera_frames.hpp"
#include "vision/ocam_model.hpp"

using namespace glint::vision;

namespace {
const char* kDefault = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";
}

TEST(CameraFrames, BodyFromModelIsAProperRotation) {
  const Eigen::Matrix3d r = bodyFromModel();
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
  // body = (-Z, -Y, -X) of the model frame.
  EXPECT_EQ(modelToBody({0, 0, -1}), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(modelToBody({0, -1, 0}), Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(modelToBody({-1, 0, 0}), Eigen::Vector3d(0, 0, 1));
}

TEST(CameraFrames, PixelDirectionsInTheBodyFrame) {
  const OcamModel m = OcamModel::fromFile(kDefault);
  const double r0 = m.centerRow(), c0 = m.centerCol();
  const Eigen::Vector3d centre = pixelToBody(m, r0, c0);
  EXPECT_NEAR((centre - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);  // optical axis = +x
  const Eigen::Vector3d above = pixelToBody(m, r0 - 50, c0);
  EXPECT_GT(above.z(), 0.1);  // up
  EXPECT_NEAR(above.y(), 0.0, 1e-3);
  EXPECT_GT(above.x(), 0.0);
  const Eigen::Vector3d below = pixelToBody(m, r0 + 50, c0);
  EXPECT_LT(below.z(), -0.1);
  const Eigen::Vector3d right = pixelToBody(m, r0, c0 + 50);
  EXPECT_LT(right.y(), -0.1);  // right = -y (y points left)
  EXPECT_NEAR(right.z(), 0.0, 1e-3);
  const Eigen::Vector3d left = pixelToBody(m, r0, c0 - 50);
  EXPECT_GT(left.y(), 0.1);
  // ~0.22 deg/px near the centre (docs/math.md, camera model).
  const double deg_per_px = std::acos(pixelToBody(m, r0, c0 + 10).dot(centre)) * 180.0 / M_PI / 10.0;
  EXPECT_NEAR(deg_per_px, 0.22, 0.01);
}

TEST(CameraFrames, GravityFromBodyConventions) {
  const double a = 0.3;
  // Positive roll lowers the right side: the left axis (+y) tilts up.
  EXPECT_GT((gravityFromBody(a, 0) * Eigen::Vector3d::UnitY()).z(), 0.2);
  // Positive pitch lowers the nose: the forward axis tilts down.
  EXPECT_LT((gravityFromBody(0, a) * Eigen::Vector3d::UnitX()).z(), -0.2);
  const Eigen::Matrix3d r = gravityFromBody(0.2, -0.1);
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
  // Z-Y-X order: pitch applied after roll.
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  EXPECT_NEAR((r - expected).norm(), 0.0, 1e-15);
}

// A target on the horizon straight ahead, seen by a camera pitched nose-down, appears above the
// image centre; compensation maps its bearing back to the horizon.
TEST(CameraFrames, RollPitchCompensationRecoversTheHorizon) {
  const OcamModel m = OcamModel::fromFile(kDefault);
  const double pitch = 0.15, roll = -0.08;
  const Eigen::Vector3d target_g(10.0, 0.0, 0.0);
  const Eigen::Vector2d px = gravityToPixel(m, target_g, 0.0, pitch);
  EXPECT_LT(px.x(), m.centerRow() - 20);  // above the centre
  const Eigen::Vector3d g = pixelToGravity(m, px.x(), px.y(), 0.0, pitch);
  EXPECT_NEAR((g - target_g.normalized()).norm(), 0.0, 1e-4);  // world2cam is a polynomial fit
  // With roll too, and an off-axis target.
  const Eigen::Vector3d t2 = Eigen::Vector3d(6.0, 2.0, -1.3).normalized();
  const Eigen::Vector2d px2 = gravityToPixel(m, t2, roll, pitch);
  EXPECT_NEAR((pixelToGravity(m, px2.x(), px2.y(), roll, pitch) - t2).norm(), 0.0, 1e-4);
  // Body-frame bearing: the compensation is exactly R_gb.
  const Eigen::Vector3d b = pixelToBody(m, px2.x(), px2.y());
  EXPECT_NEAR((compensateRollPitch(b, roll, pitch) - gravityFromBody(roll, pitch) * b).norm(), 0.0, 1e-15);
}
