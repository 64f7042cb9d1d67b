// A small scene for tests of the simulated camera: bodies in the world, their TRUTH and the
// observer's ODOM messages, and the simulated camera wired to the agent's detector front end
// exactly as glint-sim-agent wires them (SimulatedCamera -> DetectorFrontEnd -> CameraFrame).
#pragma once

#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>
#include <glint/truth_t.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

#include "agents/detector_front_end.hpp"
#include "sim/simulated_camera.hpp"

namespace glint::testing {

inline const char* kCalib = GLINT_SOURCE_DIR "/config/cameras/calib_results_bf_uv_fe.txt";

inline const vision::OcamModel& model() {
  static const auto m = vision::OcamModel::fromFile(kCalib);
  return m;
}

struct Body {
  Eigen::Vector3d p_m;         // world
  double yaw_rad = 0.0;        // world heading
  double frame_yaw_rad = 0.0;  // heading of its odometry frame in the world
};

inline truth_t truthAt(int64_t utime, const std::vector<Body>& bodies) {
  truth_t t{};
  t.utime = utime;
  t.sender_id = -1;
  t.num_agents = static_cast<int32_t>(bodies.size());
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    t.agent_id.push_back(static_cast<int32_t>(k));
    t.position_m.push_back({bodies[k].p_m.x(), bodies[k].p_m.y(), bodies[k].p_m.z()});
    t.vel_mps.push_back({0.0, 0.0, 0.0});
    t.yaw_rad.push_back(bodies[k].yaw_rad);
    t.frame_yaw_rad.push_back(bodies[k].frame_yaw_rad);
  }
  return t;
}

inline odometry_t odomAt(int64_t utime, const Body& b, int id) {
  odometry_t o{};
  o.utime = utime;
  o.sender_id = id;
  o.height_m = b.p_m.z();
  o.yaw_rad = b.yaw_rad - b.frame_yaw_rad;
  return o;
}

struct CameraSetup {
  agents::CameraDescription description;
  sim::SimulatedCameraConfig camera;
  bool keep_images = false;
};

// Observer 0's camera over the named surface and markers (the scenarios' settings for them).
inline CameraSetup cameraSetup(const std::string& surface, const std::string& markers, double exposure_ms) {
  CameraSetup c;
  c.description.model = model();
  c.camera.observer_id = 0;
  c.camera.render.exposure_ms = exposure_ms;
  c.camera.render.surface = sim::surfaceByName(surface);
  const bool water = surface.rfind("water", 0) == 0;  // reflection-water's settings
  c.camera.render.markers = sim::markersByName(markers, 0.35, water ? 3.0 : 1.0);
  c.camera.render.seed = 7;
  c.description.detector.threshold = water ? 20 : 40;
  c.description.detector.sigma = c.description.detector.threshold;
  return c;
}

// The simulated camera and the agent's detector front end, as glint-sim-agent runs them.
class SimulatedFrontEnd {
 public:
  explicit SimulatedFrontEnd(const CameraSetup& s)
      : camera_(s.description, s.camera), front_end_(s.camera.observer_id, camera_.description(), s.keep_images) {}

  std::string addOdometry(const odometry_t& odom) { return camera_.addOdometry(odom); }
  std::string addTruth(const truth_t& truth, std::vector<agents::CameraFrame>* out) {
    return camera_.addTruth(truth, [&](const agents::CameraImage& f) { out->push_back(front_end_.process(f)); });
  }
  const sim::SimulatedCamera& camera() const { return camera_; }

 private:
  sim::SimulatedCamera camera_;
  agents::DetectorFrontEnd front_end_;
};

// Runs the front end for duration_s of message time (truth 50 Hz, odometry 50 Hz, offset 1 µs).
inline std::vector<agents::CameraFrame> runFrontEnd(SimulatedFrontEnd& fe, const std::vector<Body>& bodies,
                                                    double duration_s, bool expect_accepted = true) {
  std::vector<agents::CameraFrame> frames;
  for (int64_t u = 0; u <= static_cast<int64_t>(duration_s * 1e6); u += 20000) {
    const auto why_odom = fe.addOdometry(odomAt(u + 1, bodies[0], 0));
    const auto why_truth = fe.addTruth(truthAt(u, bodies), &frames);
    if (expect_accepted && (!why_odom.empty() || !why_truth.empty())) {
      ADD_FAILURE() << "refused at " << u << " us: " << why_odom << why_truth;
    }
  }
  return frames;
}

}  // namespace glint::testing
