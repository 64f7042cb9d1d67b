// The agent's camera front end: a camera frame in, the detector run on it (vision/detector:
// blobs, classes, blink-code ids, reflection extents) and one blob_observation_t out, plus the
// raw image_t when it is asked for. It knows nothing about where frames come from (see
// agents/camera_source.hpp) and nothing about the bus: AgentProcess feeds it and publishes.
#pragma once

#include <glint/blob_observation_t.hpp>
#include <glint/image_t.hpp>

#include <memory>
#include <optional>

#include "agents/camera_source.hpp"
#include "vision/blink_code.hpp"
#include "vision/detector.hpp"
#include "vision/ocam_model.hpp"

namespace glint::agents {

// The blink codes every transmitter of the swarm uses (id k: code k % size) and every detector
// matches against: 8 bits, cyclic distance >= 2, runs <= 3.
const vision::CodeSet& swarmCodeSet();

struct CameraFrame {
  blob_observation_t blobs;
  std::optional<image_t> image;  // only with keep_images
  int capped_blobs = 0;           // blobs the detector's cap (max_blobs) dropped from this frame
};

class DetectorFrontEnd {
 public:
  // keep_images: also return each frame as an image_t (IMAGE_<id> with --publish-images).
  // Throws std::invalid_argument on a bad detector configuration.
  DetectorFrontEnd(int observer_id, const CameraDescription& camera, bool keep_images = false);
  ~DetectorFrontEnd();
  DetectorFrontEnd(const DetectorFrontEnd&) = delete;
  DetectorFrontEnd& operator=(const DetectorFrontEnd&) = delete;

  // Frames must come in increasing frame_index (the detector tracks blink codes across them).
  CameraFrame process(const CameraImage& frame);

  std::int64_t framesProcessed() const { return frames_; }

 private:
  int observer_id_;
  int camera_id_;
  int threshold_;
  bool keep_images_;
  vision::OcamModel model_;  // the detector keeps a pointer to it
  std::unique_ptr<vision::Detector> detector_;
  std::int64_t frames_ = 0;
};

// The image as an image_t (mono8, rows packed).
image_t toImageMessage(const cv::Mat& mono8, std::int64_t utime, int sender_id, int camera_id);

}  // namespace glint::agents
