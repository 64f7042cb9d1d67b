// What a camera gives the agent, whatever produces the pixels: a camera driver on the aircraft
// (agents/onboard_camera.hpp) or the simulator's renderer (sim/simulated_camera.hpp). The agent
// only detects blobs in the frames and publishes them; it never asks where a frame came from.
//
// Each frame carries the observer's height above the reflecting surface and its roll/pitch at
// the exposure time, because the detector pairs reflections and the estimators place them with
// the attitude the image was taken at, not the one the agent happens to hold when it arrives.
#pragma once

#include <glint/odometry_t.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include "runtime/bus.hpp"
#include "vision/detector.hpp"
#include "vision/ocam_model.hpp"

namespace glint::agents {

// One exposure.
struct CameraImage {
  std::int64_t frame_index = 0;  // counts camera frames: a jump of k > 1 means k - 1 were lost
  std::int64_t utime = 0;        // µs, message time of the exposure
  cv::Mat image;                 // CV_8UC1 (mono8), valid only during the frame handler
  double height_m = 0.0;         // above the reflecting surface, at exposure
  double roll_rad = 0.0, pitch_rad = 0.0;  // observer attitude at exposure
};

// How to read a camera's images: its calibration and the detector settings that suit its exposure.
struct CameraDescription {
  vision::OcamModel model;
  vision::DetectorConfig detector;
  int camera_id = 0;
  std::string detail;  // one line for logs and the status heartbeat
};

class CameraSource {
 public:
  using FrameHandler = std::function<void(const CameraImage& frame)>;

  virtual ~CameraSource() = default;

  virtual const CameraDescription& description() const = 0;
  // Subscribes to the source's own inputs on bus; every frame they complete is handed to
  // on_frame inside the bus's loop. Called once.
  virtual void subscribe(runtime::Bus& bus, FrameHandler on_frame) = 0;
  // The aircraft's own odometry, in time order: the height and attitude at exposure come from
  // it. Returns why the sample was refused, or an empty string.
  virtual std::string addOdometry(const odometry_t& odom) = 0;

  virtual std::int64_t framesDelivered() const = 0;  // handed to the frame handler
  virtual std::int64_t framesDropped() const = 0;    // exposures with no usable frame
};

struct ExposureAttitude {
  double height_m = 0.0, roll_rad = 0.0, pitch_rad = 0.0;
};

// The observer's recent odometry, to look up height and attitude at an exposure time: linear
// between the two samples around it, or the nearest one when the exposure lies beyond them.
// An exposure further than max_age_s from every sample has no attitude: its frame is unusable
// (the height above the surface is unknown).
class OdometryHistory {
 public:
  explicit OdometryHistory(int observer_id, double max_age_s = 0.2) : observer_id_(observer_id), max_age_s_(max_age_s) {}

  // Odometry of other aircraft is ignored quietly. Returns why the sample was refused, or "".
  std::string add(const odometry_t& odom) {
    if (odom.sender_id != observer_id_) return {};
    if (!std::isfinite(odom.height_m) || !std::isfinite(odom.roll_rad) || !std::isfinite(odom.pitch_rad))
      return "odometry height/attitude not finite";
    if (!odom_.empty() && odom.utime <= odom_.back().utime) return "odometry out of order";
    odom_.push_back(odom);
    while (odom_.size() > kKeep) odom_.pop_front();
    return {};
  }

  std::optional<ExposureAttitude> at(std::int64_t t_us) const {
    const odometry_t* o0 = nullptr;
    const odometry_t* o1 = nullptr;
    for (const auto& o : odom_) {
      if (o.utime <= t_us) o0 = &o;
      else if (!o1) o1 = &o;
    }
    // Age from the nearer of the two samples around the exposure.
    std::int64_t age_us = std::numeric_limits<std::int64_t>::max();
    if (o0) age_us = t_us - o0->utime;
    if (o1) age_us = std::min(age_us, o1->utime - t_us);
    if (age_us * 1e-6 > max_age_s_) return std::nullopt;
    if (!o0) o0 = o1;
    ExposureAttitude a{o0->height_m, o0->roll_rad, o0->pitch_rad};
    if (o1 && o1 != o0 && o1->utime > o0->utime) {
      const double v = static_cast<double>(t_us - o0->utime) / static_cast<double>(o1->utime - o0->utime);
      a.height_m += v * (o1->height_m - o0->height_m);
      a.roll_rad += v * (o1->roll_rad - o0->roll_rad);
      a.pitch_rad += v * (o1->pitch_rad - o0->pitch_rad);
    }
    return a;
  }

 private:
  static constexpr std::size_t kKeep = 64;  // > 1 s of 50 Hz odometry: covers any frame latency
  int observer_id_;
  double max_age_s_;
  std::deque<odometry_t> odom_;
};

}  // namespace glint::agents
