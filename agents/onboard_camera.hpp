// The onboard camera source: frames from the aircraft's camera driver, which publishes each
// exposure as an image_t on CAMERA_<id> (mono8, utime = exposure time). The driver knows nothing
// of the aircraft's state, so the height and attitude at exposure come from the agent's own
// odometry. Images the detector cannot read (wrong format or size, inconsistent buffer, out of
// order) are refused and counted, never passed on half-read.
//
// Frame index: round(utime * frame_rate_hz / 1e6), so a lost image leaves a gap in the indices
// and the detector treats its blink bit as erased instead of shifting every later bit.
#pragma once

#include <glint/image_t.hpp>

#include <cstdint>
#include <string>

#include "agents/camera_source.hpp"

namespace glint::agents {

struct OnboardCameraConfig {
  int observer_id = 0;
  double frame_rate_hz = 60.0;      // the driver's nominal rate
  double max_odometry_age_s = 0.2;  // no odometry this close to an exposure: frame dropped
};

class OnboardCamera final : public CameraSource {
 public:
  // description.model sets the image size the driver must deliver.
  OnboardCamera(CameraDescription description, OnboardCameraConfig config);

  // The driver's channel for an aircraft: CAMERA_<id>.
  static std::string channelFor(int observer_id);

  const CameraDescription& description() const override { return description_; }
  void subscribe(runtime::Bus& bus, FrameHandler on_frame) override;
  std::string addOdometry(const odometry_t& odom) override { return odometry_.add(odom); }
  std::int64_t framesDelivered() const override { return delivered_; }
  std::int64_t framesDropped() const override { return dropped_; }

  // One image from the driver; a usable frame goes to on_frame. Returns why the image was
  // refused, or an empty string (also when it was dropped for want of odometry).
  std::string addImage(const image_t& image, const FrameHandler& on_frame);
  std::int64_t imagesRefused() const { return refused_; }
  std::int64_t frameIndex(std::int64_t utime) const;

 private:
  std::string check(const image_t& image) const;

  CameraDescription description_;
  OnboardCameraConfig cfg_;
  OdometryHistory odometry_;
  std::int64_t last_utime_ = -1, last_index_ = -1;
  std::int64_t delivered_ = 0, dropped_ = 0, refused_ = 0;
};

}  // namespace glint::agents
