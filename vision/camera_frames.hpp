// Frames around the camera.
//
// model   : OCamCalib's frame, X along image rows (down), Y along columns (right), optical axis -Z.
// body    : the observer's body frame (FLU): x forward along the optical axis, y left, z up.
//           The camera looks along body x; image rows point down (-z), columns right (-y).
//           So body = (-Z, -Y, -X) of the model frame: x_b = -Z_m, y_b = -Y_m, z_b = -X_m.
// gravity : body frame with roll and pitch removed (yaw kept): z along -gravity. This is the
//           frame of paper 000's Eqs. 2-3 and of the reflection geometry (surface z = -z_o).
#pragma once

#include <Eigen/Core>

namespace glint::vision {

class OcamModel;

// Rotation taking model-frame vectors into the body frame (a proper rotation, det +1).
Eigen::Matrix3d bodyFromModel();
inline Eigen::Vector3d modelToBody(const Eigen::Vector3d& v_model) { return bodyFromModel() * v_model; }
inline Eigen::Vector3d bodyToModel(const Eigen::Vector3d& v_body) {
  return bodyFromModel().transpose() * v_body;
}

// Attitude convention: Z-Y-X (yaw, pitch, roll) Euler angles of the body in FLU, so the body's
// orientation in the gravity frame is R_gb = R_y(pitch) R_x(roll). Positive roll lowers the
// right side (rotation about +x), positive pitch lowers the nose (rotation about +y = left).
// Paper 000 writes the compensation as R(-psi) R(-phi) (psi roll, phi pitch): rotations by the
// negated angles of the passive (frame) kind, which is this same active R_y(pitch) R_x(roll).
Eigen::Matrix3d gravityFromBody(double roll_rad, double pitch_rad);

// Eqs. 2-3: a body-frame bearing expressed in the gravity-aligned frame.
inline Eigen::Vector3d compensateRollPitch(const Eigen::Vector3d& b_body, double roll_rad,
                                           double pitch_rad) {
  return gravityFromBody(roll_rad, pitch_rad) * b_body;
}

// Pixel (row, col) -> unit bearing in the body frame / in the gravity-aligned frame.
Eigen::Vector3d pixelToBody(const OcamModel& model, double row_px, double col_px);
Eigen::Vector3d pixelToGravity(const OcamModel& model, double row_px, double col_px,
                               double roll_rad, double pitch_rad);
// The same for a camera pitched down by mount_pitch_rad from body x (R_body_camera =
// R_y(mount_pitch), > 0 looking down): the one pixel -> gravity step of the detector's reflection
// pairing and of the estimator's camera path, so both read a pitched mount alike.
Eigen::Vector3d pixelToGravity(const OcamModel& model, double row_px, double col_px,
                               double roll_rad, double pitch_rad, double mount_pitch_rad);
// Gravity-frame direction -> pixel (row, col), the inverse of pixelToGravity.
Eigen::Vector2d gravityToPixel(const OcamModel& model, const Eigen::Vector3d& dir_gravity,
                               double roll_rad, double pitch_rad);

}  // namespace glint::vision
