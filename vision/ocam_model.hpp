// OCamCalib (Scaramuzza) omnidirectional camera model: parser, cam2world, world2cam.
//
// Model frame (Scaramuzza's): X runs along image rows (down), Y along columns (right), the
// optical axis is -Z. Pixels are (row, col), 0-based, pixel centres at integer coordinates.
// The file format (described in config/cameras/README.md) and the two mappings are OCamCalib's
// published ones; this is an independent implementation.
#pragma once

#include <Eigen/Core>

#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

namespace glint::vision {

// A malformed calibration file. what() reads "SOURCE:LINE: reason"; line() is 1-based
// (for a missing line: the line after the last one read).
class OcamParseError : public std::runtime_error {
 public:
  OcamParseError(const std::string& source, int line, const std::string& reason);
  int line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  int line_;
  std::string reason_;
};

class OcamModel {
 public:
  // Parses a calibration text; `source` only names it in error messages.
  static OcamModel parse(std::istream& in, const std::string& source = "<stream>");
  static OcamModel parseString(const std::string& text, const std::string& source = "<string>");
  // Throws OcamParseError (malformed) or std::runtime_error (cannot open).
  static OcamModel fromFile(const std::string& path);

  // Pixel (row, col) -> unit bearing in the model frame. Any pixel is accepted (the
  // polynomial is only meaningful inside the calibrated image circle).
  Eigen::Vector3d cam2world(double row_px, double col_px) const;
  Eigen::Vector3d cam2world(const Eigen::Vector2d& px) const { return cam2world(px.x(), px.y()); }
  // Direction in the model frame (any length > 0) -> pixel (row, col). The optical axis
  // (X = Y = 0) maps to the image centre.
  Eigen::Vector2d world2cam(const Eigen::Vector3d& dir_model) const;

  const std::vector<double>& forwardPoly() const { return pol_; }   // a0..aN-1, z(rho)
  const std::vector<double>& inversePoly() const { return invpol_; }  // b0..bM-1, rho(theta)
  double centerRow() const { return xc_; }
  double centerCol() const { return yc_; }
  double c() const { return c_; }
  double d() const { return d_; }
  double e() const { return e_; }
  int height() const { return height_; }
  int width() const { return width_; }

 private:
  std::vector<double> pol_, invpol_;
  double xc_ = 0.0, yc_ = 0.0;         // centre, row and column
  double c_ = 1.0, d_ = 0.0, e_ = 0.0;  // affine terms
  double inv_det_ = 1.0;                // 1 / (c - d e)
  int height_ = 0, width_ = 0;
};

}  // namespace glint::vision
