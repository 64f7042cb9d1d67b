#include "agents/onboard_camera.hpp"

#include <cmath>
#include <stdexcept>

#include "runtime/process.hpp"

namespace glint::agents {

OnboardCamera::OnboardCamera(CameraDescription description, OnboardCameraConfig config)
    : description_(std::move(description)), cfg_(config), odometry_(config.observer_id, config.max_odometry_age_s) {
  if (!(cfg_.frame_rate_hz > 0.0 && cfg_.frame_rate_hz <= 1000.0))
    throw std::invalid_argument("camera frame rate must be in (0, 1000] Hz");
  if (description_.model.width() <= 0 || description_.model.height() <= 0)
    throw std::invalid_argument("camera calibration has no image size");
}

std::string OnboardCamera::channelFor(int observer_id) { return runtime::channel("CAMERA", observer_id); }

std::int64_t OnboardCamera::frameIndex(std::int64_t utime) const {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(utime) * cfg_.frame_rate_hz * 1e-6));
}

void OnboardCamera::subscribe(runtime::Bus& bus, FrameHandler on_frame) {
  // A few frames of slack: an image is ~360 kB and a late one is worth little.
  bus.subscribe<image_t>(channelFor(cfg_.observer_id),
                         [this, &bus, on_frame = std::move(on_frame)](const image_t& image, const std::string& channel) {
                           if (auto why = addImage(image, on_frame); !why.empty()) bus.reject(channel, why);
                         },
                         8);
}

std::string OnboardCamera::check(const image_t& img) const {
  if (img.sender_id != cfg_.observer_id) return "image from another aircraft";
  if (img.camera_id != description_.camera_id) return "image from another camera";
  if (img.pixel_format != image_t::FORMAT_MONO8) return "image not mono8";
  if (img.width_px != description_.model.width() || img.height_px != description_.model.height())
    return "image size differs from the calibration's";
  if (img.size_bytes < 0 || static_cast<std::size_t>(img.size_bytes) != img.data.size())
    return "image size_bytes disagrees with its data";
  if (img.row_stride_bytes < img.width_px) return "image row stride shorter than a row";
  const std::int64_t needed = static_cast<std::int64_t>(img.row_stride_bytes) * (img.height_px - 1) + img.width_px;
  if (needed > img.size_bytes) return "image data shorter than its rows";
  if (img.utime <= last_utime_) return "image out of order";
  if (frameIndex(img.utime) <= last_index_) return "images faster than the frame rate";
  return {};
}

std::string OnboardCamera::addImage(const image_t& img, const FrameHandler& on_frame) {
  if (auto why = check(img); !why.empty()) {
    ++refused_;
    return why;
  }
  last_utime_ = img.utime;
  last_index_ = frameIndex(img.utime);
  const auto attitude = odometry_.at(img.utime);
  if (!attitude) {
    ++dropped_;  // height above the surface unknown: no usable frame
    return {};
  }
  CameraImage f;
  f.frame_index = last_index_;
  f.utime = img.utime;
  // The driver's buffer as it is (rows may be padded); the detector only reads it.
  f.image = cv::Mat(img.height_px, img.width_px, CV_8UC1, const_cast<uint8_t*>(img.data.data()),
                    static_cast<std::size_t>(img.row_stride_bytes));
  f.height_m = attitude->height_m;
  f.roll_rad = attitude->roll_rad;
  f.pitch_rad = attitude->pitch_rad;
  ++delivered_;
  on_frame(f);
  return {};
}

}  // namespace glint::agents
