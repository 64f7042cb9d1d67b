// Synthetic camera frames for the agent's tests, without the simulator: bright discs (LEDs as a
// camera driver would deliver them) on a dark mono8 frame of the shipped calibration's size.
#pragma once

#include <glint/image_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <opencv2/imgproc.hpp>

#include <vector>

#include "agents/camera_source.hpp"
#include "runtime/bus.hpp"

namespace glint::testing {

inline const char* kCalib = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";

inline agents::CameraDescription cameraDescription() {
  static const auto model = vision::OcamModel::fromFile(kCalib);
  agents::CameraDescription d;
  d.model = model;
  d.detector.threshold = 40;
  d.detector.sigma = 40;
  d.detail = "test camera";
  return d;
}

struct Spot {
  int row, col;
};

// A 752 x 480 frame: dark level 6, a disc of radius 3 and value 200 at each spot.
inline cv::Mat spotsImage(const std::vector<Spot>& spots) {
  cv::Mat m(480, 752, CV_8UC1, cv::Scalar(6));
  for (const auto& s : spots) cv::circle(m, cv::Point(s.col, s.row), 3, cv::Scalar(200), cv::FILLED);
  return m;
}

// As the camera driver publishes it: rows padded to row_stride_bytes.
inline image_t driverImage(const cv::Mat& mono8, int64_t utime, int sender_id, int row_stride_bytes = 752) {
  image_t img{};
  img.utime = utime;
  img.sender_id = sender_id;
  img.camera_id = 0;
  img.width_px = mono8.cols;
  img.height_px = mono8.rows;
  img.row_stride_bytes = row_stride_bytes;
  img.pixel_format = image_t::FORMAT_MONO8;
  img.size_bytes = row_stride_bytes * mono8.rows;
  img.data.assign(static_cast<std::size_t>(img.size_bytes), 0);
  for (int r = 0; r < mono8.rows; ++r)
    std::copy(mono8.ptr<uint8_t>(r), mono8.ptr<uint8_t>(r) + mono8.cols,
              img.data.begin() + static_cast<std::ptrdiff_t>(r) * row_stride_bytes);
  return img;
}

inline odometry_t odometry(int64_t utime, int sender_id, double height_m = 1.5, double roll_rad = 0.0,
                           double pitch_rad = 0.0) {
  odometry_t o{};
  o.utime = utime;
  o.sender_id = sender_id;
  o.vel_mps[0] = 0.5;
  o.height_m = height_m;
  o.roll_rad = roll_rad;
  o.pitch_rad = pitch_rad;
  return o;
}

// Spins a memq:// bus until nothing is left to deliver.
inline void drain(runtime::Bus& bus) {
  while (bus.spinOnce(0) > 0) {}
}

// A range between aircraft a and b as the simulator's radio sends it (sender -1).
inline uwb_range_t range(int64_t utime, int a, int b, double m) {
  uwb_range_t r{};
  r.utime = utime;
  r.sender_id = -1;
  r.initiator_id = a;
  r.responder_id = b;
  r.range_m = m;
  return r;
}

}  // namespace glint::testing
