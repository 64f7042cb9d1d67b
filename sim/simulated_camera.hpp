// The simulated camera source (agents/camera_source.hpp) of glint-sim-agent: renders the
// aircraft's UV fisheye camera (sim/camera_renderer) from the simulator's truth. SIMULATION
// ONLY: TRUTH holds the world poses of every aircraft, which no real aircraft has; the agent's
// detector front end treats the rendered frames exactly as a camera driver's.
//
// Timing (message time only): frame k is exposed at utime_k = round(k * 1e6 / frame_rate_hz) µs
// of simulation time. A frame is rendered once truth brackets utime_k (TRUTH comes at 50 Hz, the
// camera runs at 60 Hz: poses are interpolated linearly between the two bracketing samples).
// Frames whose truth never brackets them (a gap > max_truth_gap_s) are skipped: the detector
// sees them as dropped frames (erased blink bits).
//
// Attitude: the simulator's truth carries no roll/pitch, so the camera is rendered with the
// observer's odometry roll/pitch at exposure and the same values go with the frame (attitude
// estimation error is therefore not simulated; the odometry's own attitude noise is).
// Height: the odometry's range-finder height (height above the reflecting surface z = 0).
//
// Capture (capture_dir, glint-sim-agent --camera-capture DIR): every rendered frame, in order and
// before the frame handler sees it, also goes to DIR/camera_<id>.mkv (lossless FFV1) with its
// frame_index, utime, height and roll/pitch in DIR/camera_<id>.csv (sim/camera_capture.hpp).
#pragma once

#include <glint/truth_t.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "agents/agent_process.hpp"
#include "agents/camera_source.hpp"
#include "sim/camera_capture.hpp"
#include "sim/camera_renderer.hpp"
#include "sim/events.hpp"
#include "sanity/time_gate.hpp"

namespace glint::sim {

struct SimulatedCameraConfig {
  int observer_id = 0;
  CameraRenderConfig render;        // frame_rate_hz, exposure, surface, markers, seed, ...
  double max_truth_gap_s = 0.1;     // longer TRUTH gaps: the frames inside are dropped
  double max_odometry_age_s = 0.2;  // no odometry this recent: no frame (height unknown)
  std::string capture_dir;          // non-empty: every rendered frame captured there
};

class SimulatedCamera final : public agents::CameraSource {
 public:
  // description: the calibration to render through and the detector settings for its frames.
  // Throws std::invalid_argument on a bad render configuration, std::runtime_error when the
  // capture cannot be opened.
  SimulatedCamera(agents::CameraDescription description, SimulatedCameraConfig config);
  ~SimulatedCamera() override;

  const agents::CameraDescription& description() const override { return description_; }
  // Subscribes to TRUTH.
  void subscribe(runtime::Bus& bus, FrameHandler on_frame) override;
  std::string addOdometry(const odometry_t& odom) override { return odometry_.add(odom); }
  std::int64_t framesDelivered() const override { return frames_rendered_; }
  std::int64_t framesDropped() const override { return frames_dropped_; }

  // Adds a truth sample and renders every frame it completes, each handed to on_frame. Returns
  // why the sample was refused, or an empty string.
  std::string addTruth(const truth_t& truth, const FrameHandler& on_frame);

  std::int64_t framesRendered() const { return frames_rendered_; }
  std::int64_t frameUtime(std::int64_t frame_index) const;
  const SimulatedCameraConfig& config() const { return cfg_; }
  // The last rendered frame with the renderer's truth (spots), for tests.
  const RenderedFrame& lastFrame() const { return frame_; }
  // The capture (null without capture_dir).
  const CameraCapture* capture() const { return capture_.get(); }

 private:
  void renderFrame(std::int64_t k, const FrameHandler& on_frame);

  agents::CameraDescription description_;
  SimulatedCameraConfig cfg_;
  std::unique_ptr<CameraRenderer> renderer_;
  std::unique_ptr<CameraCapture> capture_;
  agents::OdometryHistory odometry_;
  std::optional<TruthEvent> prev_truth_, last_truth_;
  sanity::TimeGate<int> truth_gate_;  // one source: the simulator
  std::int64_t next_frame_ = -1;  // next frame index to render
  std::int64_t frames_rendered_ = 0, frames_dropped_ = 0;
  RenderedFrame frame_;
};

// The renderer's scene settings from the names scenarios use (sim/scenario.hpp):
// surface floor-pvc|floor-tiles|water-calm|water-rough|none, markers compact|arms.
// Throws std::invalid_argument for an unknown name.
SurfaceConfig surfaceByName(const std::string& name);
// intensity_scale multiplies every LED's UVDAR intensity (high-power LEDs).
MarkerLayout markersByName(const std::string& name, double spacing_m, double intensity_scale = 1.0);

// glint-sim-agent's camera: --scenario (name or path) whose camera section sets the camera and
// scene; a camera listed there for the aircraft turns the back end on, as --camera does.
// --camera-capture DIR: the lossless capture above (a directory that cannot be written stops the
// agent at start with exit 2).
agents::CameraSourceFactory simulatedCameraFactory();

}  // namespace glint::sim
