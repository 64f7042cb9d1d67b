// The camera back end of glint-agent in simulation (issue 5, item 6): renders the aircraft's UV
// fisheye camera from the simulator's truth (sim/camera_renderer), runs the detector
// (vision/detector: blobs, classes, blink-code ids, reflection extents) and turns each frame into
// a blob_observation_t. No bus here: glint-agent feeds it decoded messages and publishes what it
// returns, tests call it directly.
//
// SIMULATION ONLY: the camera is rendered from TRUTH (the world poses of every aircraft), which a
// real aircraft never has; on real hardware the frames come from the camera driver and only the
// detector part of this class applies.
//
// Timing (message time only): frame k is exposed at utime_k = round(k * 1e6 / frame_rate_hz) µs
// of simulation time. A frame is rendered once truth brackets utime_k (TRUTH comes at 50 Hz, the
// camera runs at 60 Hz: poses are interpolated linearly between the two bracketing samples).
// Frames whose truth never brackets them (a gap > max_truth_gap_s) are skipped: the detector
// sees them as dropped frames (erased blink bits).
//
// Attitude: the simulator's truth carries no roll/pitch, so the camera is rendered with the
// observer's odometry roll/pitch at exposure and the same values go into the observation
// (attitude estimation error is therefore not simulated; the odometry's own attitude noise is).
// Height: the odometry's range-finder height (height above the reflecting surface z = 0).
#pragma once

#include <glint/blob_observation_t.hpp>
#include <glint/image_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/truth_t.hpp>

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/camera_renderer.hpp"
#include "vision/blink_code.hpp"
#include "vision/detector.hpp"
#include "vision/ocam_model.hpp"

namespace glint::agents {

// The blink codes every simulated transmitter uses (id k: code k % size) and every detector
// matches against: 8 bits, cyclic distance >= 2, runs <= 3 (test/render's set).
const vision::CodeSet& swarmCodeSet();

struct CameraFrontEndConfig {
  int observer_id = 0;
  int camera_id = 0;
  sim::CameraRenderConfig render;   // frame_rate_hz, exposure, surface, markers, seed, ...
  vision::DetectorConfig detector;  // threshold, sigma, ...
  bool keep_images = false;         // also return the rendered image_t (--publish-images)
  double max_truth_gap_s = 0.1;     // longer TRUTH gaps: the frames inside are dropped
  double max_odometry_age_s = 0.2;  // no odometry this recent: no frame (height unknown)
};

struct CameraFrame {
  blob_observation_t blobs;
  std::optional<image_t> image;  // only with keep_images
  std::vector<sim::RenderedSpot> truth_spots;  // the renderer's truth (for tests)
};

class CameraFrontEnd {
 public:
  // Throws std::invalid_argument on a bad render or detector configuration.
  CameraFrontEnd(const vision::OcamModel& model, CameraFrontEndConfig config);
  ~CameraFrontEnd();

  // Returns why the message was refused, or an empty string. Odometry of other aircraft is
  // ignored quietly.
  std::string addOdometry(const odometry_t& odom);
  // Adds a truth sample and renders every frame that it completes (appended to *out).
  std::string addTruth(const truth_t& truth, std::vector<CameraFrame>* out);

  std::int64_t framesRendered() const { return frames_rendered_; }
  std::int64_t framesDropped() const { return frames_dropped_; }
  const CameraFrontEndConfig& config() const { return cfg_; }
  std::int64_t frameUtime(std::int64_t frame_index) const;

 private:
  void renderFrame(std::int64_t k, std::vector<CameraFrame>* out);

  vision::OcamModel model_;
  CameraFrontEndConfig cfg_;
  std::unique_ptr<sim::CameraRenderer> renderer_;
  std::unique_ptr<vision::Detector> detector_;
  std::optional<sim::TruthEvent> prev_truth_, last_truth_;
  std::deque<odometry_t> odom_;  // own odometry, recent first-in order
  std::int64_t next_frame_ = -1;  // next frame index to render
  std::int64_t frames_rendered_ = 0, frames_dropped_ = 0;
  sim::RenderedFrame frame_;
};

// Builds the renderer's scene settings from names used in scenarios (sim/scenario.hpp):
// surface floor-pvc|floor-tiles|water-calm|water-rough|none, markers compact|arms.
// Throws std::invalid_argument for an unknown name.
sim::SurfaceConfig surfaceByName(const std::string& name);
// intensity_scale multiplies every LED's UVDAR intensity (high-power LEDs).
sim::MarkerLayout markersByName(const std::string& name, double spacing_m, double intensity_scale = 1.0);

}  // namespace glint::agents
