#include "sim/simulated_camera.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "agents/detector_front_end.hpp"
#include "geometry/rotation.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"
#include "sanity/message_checks.hpp"

namespace glint::sim {

SurfaceConfig surfaceByName(const std::string& name) {
  if (name == "floor-pvc") return SurfaceConfig::floorPvc();
  if (name == "floor-tiles") return SurfaceConfig::floorTiles();
  if (name == "water-calm") return SurfaceConfig::waterCalm();
  if (name == "water-rough") return SurfaceConfig::waterRough();
  if (name == "none") return SurfaceConfig::none();
  throw std::invalid_argument("unknown surface '" + name + "'");
}

MarkerLayout markersByName(const std::string& name, double spacing_m, double intensity_scale) {
  MarkerLayout m;
  if (name == "compact") m = MarkerLayout::compactArray();
  else if (name == "arms") m = MarkerLayout::arms(4, spacing_m);
  else throw std::invalid_argument("unknown marker layout '" + name + "'");
  for (auto& led : m.leds) led.intensity_scale *= intensity_scale;
  return m;
}

namespace {

TruthEvent toTruthEvent(const truth_t& msg) {
  TruthEvent e;
  e.utime = msg.utime;
  for (int k = 0; k < msg.num_agents; ++k) {
    AgentTruth a;
    a.id = msg.agent_id[k];
    a.position_m = Eigen::Vector3d(msg.position_m[k][0], msg.position_m[k][1], msg.position_m[k][2]);
    a.vel_mps = Eigen::Vector3d(msg.vel_mps[k][0], msg.vel_mps[k][1], msg.vel_mps[k][2]);
    a.yaw_rad = msg.yaw_rad[k];
    a.frame_yaw_offset_rad = msg.frame_yaw_rad[k];
    e.agents.push_back(a);
  }
  return e;
}

// Truth linearly interpolated between a and b at t_us (world frame; yaw along the shorter arc).
TruthEvent interpolate(const TruthEvent& a, const TruthEvent& b, std::int64_t t_us) {
  const double span = static_cast<double>(b.utime - a.utime);
  const double u = span > 0 ? std::clamp((t_us - a.utime) / span, 0.0, 1.0) : 1.0;
  TruthEvent at;
  at.utime = t_us;
  for (const auto& tb : b.agents) {
    AgentTruth x = tb;
    for (const auto& ta : a.agents) {
      if (ta.id != tb.id) continue;
      x.position_m = ta.position_m + u * (tb.position_m - ta.position_m);
      x.vel_mps = ta.vel_mps + u * (tb.vel_mps - ta.vel_mps);
      x.yaw_rad = geometry::lerpAngle(ta.yaw_rad, tb.yaw_rad, u);
    }
    at.agents.push_back(x);
  }
  return at;
}

}  // namespace

SimulatedCamera::SimulatedCamera(agents::CameraDescription description, SimulatedCameraConfig config)
    : description_(std::move(description)),
      cfg_(std::move(config)),
      odometry_(cfg_.observer_id, cfg_.max_odometry_age_s) {
  renderer_ = std::make_unique<CameraRenderer>(description_.model, cfg_.render, &agents::swarmCodeSet());
  if (!cfg_.capture_dir.empty()) {
    capture_ = std::make_unique<CameraCapture>(cfg_.capture_dir, cfg_.observer_id, cfg_.render.frame_rate_hz,
                                               cv::Size(description_.model.width(), description_.model.height()));
    spdlog::info("camera capture: {} and {}", capture_->videoPath(), capture_->csvPath());
  }
}

SimulatedCamera::~SimulatedCamera() {
  if (!capture_) return;
  capture_->close();
  if (capture_->writeFailures() > 0)
    spdlog::error("camera capture {}: {} frames written, {} lost ({})", capture_->videoPath(), capture_->framesWritten(),
                  capture_->writeFailures(), capture_->firstFailure());
  else
    spdlog::info("camera capture {}: {} frames written", capture_->videoPath(), capture_->framesWritten());
}

std::int64_t SimulatedCamera::frameUtime(std::int64_t k) const {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e6 / cfg_.render.frame_rate_hz));
}

void SimulatedCamera::subscribe(runtime::Bus& bus, FrameHandler on_frame) {
  bus.subscribe<truth_t>("TRUTH", [this, &bus, on_frame = std::move(on_frame)](const truth_t& truth, const std::string& channel) {
    if (auto why = addTruth(truth, on_frame); !why.empty()) bus.reject(channel, why);
  }, 200);
}

std::string SimulatedCamera::addTruth(const truth_t& msg, const FrameHandler& on_frame) {
  if (msg.num_agents < 0 || static_cast<int>(msg.agent_id.size()) != msg.num_agents) return "truth arrays malformed";
  if (const char* why = sanity::check(msg); *why) return why;
  // A wild time must neither freeze the frames ("out of order" ever after) nor start a render
  // loop over a gap of centuries; a simulator that really restarted is taken after a few.
  const auto t = truth_gate_.check(0, msg.utime);
  if (!t.ok()) return t.reason;
  if (t.rebased()) prev_truth_.reset(), last_truth_.reset();
  if (last_truth_ && msg.utime <= last_truth_->utime) return "truth out of order";
  TruthEvent e = toTruthEvent(msg);
  for (const auto& a : e.agents)
    if (!a.position_m.allFinite() || !std::isfinite(a.yaw_rad)) return "truth not finite";
  bool has_self = false;
  for (const auto& a : e.agents) has_self |= a.id == cfg_.observer_id;
  if (!has_self) return "truth lacks the observer";
  prev_truth_ = std::move(last_truth_);
  last_truth_ = std::move(e);
  if (!prev_truth_) {
    // First sample: start at the first frame at or after it.
    next_frame_ = static_cast<std::int64_t>(std::ceil(last_truth_->utime * 1e-6 * cfg_.render.frame_rate_hz - 1e-9));
    if (frameUtime(next_frame_) == last_truth_->utime) renderFrame(next_frame_++, on_frame);
    return {};
  }
  const bool gap = (last_truth_->utime - prev_truth_->utime) * 1e-6 > cfg_.max_truth_gap_s;
  while (frameUtime(next_frame_) <= last_truth_->utime) {
    if (gap) {
      ++frames_dropped_;
      ++next_frame_;
      continue;
    }
    renderFrame(next_frame_++, on_frame);
  }
  return {};
}

void SimulatedCamera::renderFrame(std::int64_t k, const FrameHandler& on_frame) {
  const std::int64_t t_us = frameUtime(k);
  const TruthEvent at = interpolate(prev_truth_ ? *prev_truth_ : *last_truth_, *last_truth_, t_us);
  const auto attitude = odometry_.at(t_us);
  if (!attitude) {
    ++frames_dropped_;  // height above the surface unknown: no usable frame
    return;
  }
  const AgentTruth* self = nullptr;
  for (const auto& x : at.agents)
    if (x.id == cfg_.observer_id) self = &x;
  const BodyPose observer = poseFromTruth(*self, attitude->roll_rad, attitude->pitch_rad);
  renderer_->render(observer, transmittersFromTruth(at, cfg_.observer_id), k, frame_);
  ++frames_rendered_;
  agents::CameraImage f;
  f.frame_index = k;
  f.utime = t_us;
  f.image = frame_.image;
  f.height_m = attitude->height_m;
  f.roll_rad = attitude->roll_rad;
  f.pitch_rad = attitude->pitch_rad;
  if (capture_) {
    const std::int64_t failures = capture_->writeFailures();
    if (!capture_->write(f.image, {f.frame_index, f.utime, f.height_m, f.roll_rad, f.pitch_rad}) && failures == 0)
      spdlog::error("camera capture {}: {} (further failures counted)", capture_->videoPath(), capture_->firstFailure());
  }
  on_frame(f);
}

agents::CameraSourceFactory simulatedCameraFactory() {
  auto scenario_name = std::make_shared<std::string>();
  agents::CameraSourceFactory f;
  auto capture_dir = std::make_shared<std::string>();
  f.add_options = [scenario_name, capture_dir](CLI::App& app) {
    app.add_option("--scenario", *scenario_name,
                   "scenario (name or path) whose camera section sets the camera and scene; a camera "
                   "listed there for this id turns the back end on");
    app.add_option("--camera-capture", *capture_dir,
                   "write every rendered frame losslessly to DIR/camera_<id>.mkv (FFV1, mono8) with "
                   "frame_index,utime_us,height_m,roll_rad,pitch_rad per frame in DIR/camera_<id>.csv "
                   "(glint-camera --frames reads it)");
  };
  f.make = [scenario_name, capture_dir](const agents::AgentSettings& settings) -> std::unique_ptr<agents::CameraSource> {
    const int id = settings.id;
    Scenario scenario;
    if (!scenario_name->empty()) scenario = loadScenario(resolveScenarioPath(*scenario_name));
    if (!settings.camera && !scenario.hasCamera(id)) {
      if (!capture_dir->empty())
        throw std::runtime_error("--camera-capture: aircraft " + std::to_string(id) +
                                 " has no camera (neither --camera nor in the scenario's camera observers)");
      return nullptr;
    }
    const auto& c = scenario.camera;
    SimulatedCameraConfig cfg;
    cfg.observer_id = id;
    cfg.render.frame_rate_hz = c.frame_rate_hz;
    cfg.render.mount_pitch_rad = c.mount_pitch_rad;
    cfg.render.exposure_ms = c.exposure_ms;
    cfg.render.surface = surfaceByName(c.surface);
    cfg.render.markers = markersByName(c.markers, c.marker_spacing_m, c.led_intensity_scale);
    cfg.render.seed = scenario.seed * 1000 + static_cast<std::uint64_t>(id) + 1;
    cfg.capture_dir = *capture_dir;
    agents::CameraDescription d;
    d.detector.threshold = c.threshold;
    d.detector.sigma = c.sigma;
    d.detector.mount_pitch_rad = c.mount_pitch_rad;  // the detector pairs reflections in G, as the estimator
    d.model = vision::OcamModel::fromFile(calibrationPath(c.calibration));
    d.detail = c.surface + ", " + c.markers + " markers";
    spdlog::info("simulated camera (rendered from TRUTH): {} Hz, surface {}, markers {}", c.frame_rate_hz, c.surface,
                 c.markers);
    return std::make_unique<SimulatedCamera>(std::move(d), cfg);
  };
  return f;
}

}  // namespace glint::sim
