#include "vision/camera_frames.hpp"

#include <Eigen/Geometry>

#include "vision/ocam_model.hpp"

namespace glint::vision {

Eigen::Matrix3d bodyFromModel() {
  Eigen::Matrix3d r;
  // Rows: body x = -Z_m, body y = -Y_m, body z = -X_m.
  r << 0, 0, -1,  //
      0, -1, 0,   //
      -1, 0, 0;
  return r;
}

Eigen::Matrix3d gravityFromBody(double roll_rad, double pitch_rad) {
  return (Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d pixelToBody(const OcamModel& model, double row_px, double col_px) {
  return modelToBody(model.cam2world(row_px, col_px));
}

Eigen::Vector3d pixelToGravity(const OcamModel& model, double row_px, double col_px,
                               double roll_rad, double pitch_rad) {
  return compensateRollPitch(pixelToBody(model, row_px, col_px), roll_rad, pitch_rad);
}

Eigen::Vector3d pixelToGravity(const OcamModel& model, double row_px, double col_px,
                               double roll_rad, double pitch_rad, double mount_pitch_rad) {
  const Eigen::Vector3d b_body =
      Eigen::AngleAxisd(mount_pitch_rad, Eigen::Vector3d::UnitY()) * pixelToBody(model, row_px, col_px);
  return compensateRollPitch(b_body, roll_rad, pitch_rad);
}

Eigen::Vector2d gravityToPixel(const OcamModel& model, const Eigen::Vector3d& dir_gravity,
                               double roll_rad, double pitch_rad) {
  const Eigen::Vector3d b_body = gravityFromBody(roll_rad, pitch_rad).transpose() * dir_gravity;
  return model.world2cam(bodyToModel(b_body));
}

}  // namespace glint::vision
