// One detector frame on BLOBS_<i>, as glint-agent and glint-camera --detect both publish it.
#pragma once

#include <string>

#include "agents/detector_front_end.hpp"
#include "runtime/bus.hpp"

namespace glint::agents {

// A frame of more blobs than the detector keeps (noise, a bright textured scene) still goes out
// with its largest blobs; the frame counts as a rejected input (named once), the blobs as dropped.
inline void publishBlobs(runtime::Bus& bus, const std::string& blobs_channel, const CameraFrame& frame) {
  if (frame.capped_blobs > 0) {
    bus.reject(blobs_channel, "a frame with more blobs than the detector keeps (max_blobs): the largest kept");
    bus.countDropped(frame.capped_blobs);
  }
  bus.publish(blobs_channel, frame.blobs);
}

}  // namespace glint::agents
