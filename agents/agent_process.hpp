// The onboard agent's process logic, apart from main(): it gathers the aircraft's odometry
// (ODOM_<id>) and the UWB ranges it takes part in (UWB_RANGE), and broadcasts its state
// (AGENT_STATE_<id>) at 10 Hz of message time, as the paper's aircraft do. With a camera source
// it also runs the detector on every frame and publishes BLOBS_<id> (blob_observation_t), and the
// raw frames on IMAGE_<id> (image_t, ~360 kB each) only when asked to.
//
// Executables differ only in their camera: glint-agent takes frames from the camera driver
// (agents/onboard_camera.hpp), glint-sim-agent renders them in the simulator
// (sim/simulated_camera.hpp). Both run agentMain() and report as "glint-agent".
#pragma once

#include <array>

#include <glint/odometry_t.hpp>

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "agents/agent_state_builder.hpp"
#include "agents/camera_source.hpp"
#include "agents/detector_front_end.hpp"
#include "runtime/bus.hpp"
#include "sanity/time_gate.hpp"

namespace glint::agents {

struct AgentSettings {
  int id = 0;                   // from the process's --id
  double rate_hz = 10.0;        // AGENT_STATE broadcast rate
  bool camera = false;          // --camera: the camera back end was asked for
  bool publish_images = false;  // also publish every frame on IMAGE_<id>
  // Per-source message-time checks on ODOM_<id> and UWB_RANGE (sanity/time_gate.hpp); the wall
  // clock check (max_wall_skew_us) applies on a live bus only, and is off unless set.
  sanity::TimeGateParams time_gate;
  // --tag X,Y,Z (repeated): the UWB antennas on the body (tag id = position in the list), lever
  // arms in m, body frame; broadcast in every AGENT_STATE. None: one antenna at the body origin.
  std::vector<std::array<double, 3>> tag_offsets_m;
};

// The agent's own command-line options (--rate, --camera, --publish-images), bound to settings;
// the camera source's come from its factory.
void addAgentOptions(CLI::App& app, AgentSettings& settings);
// The arguments that give an agent exactly these settings (not --id: the process's own option).
std::vector<std::string> agentArgs(const AgentSettings& settings);

class AgentProcess {
 public:
  // Subscribes on bus at once; camera may be null (no camera back end). bus must outlive this.
  AgentProcess(runtime::Bus& bus, AgentSettings settings, std::unique_ptr<CameraSource> camera = nullptr);
  AgentProcess(const AgentProcess&) = delete;
  AgentProcess& operator=(const AgentProcess&) = delete;

  const AgentSettings& settings() const { return settings_; }
  const CameraSource* camera() const { return camera_.get(); }
  std::int64_t statesPublished() const { return states_published_; }
  std::int64_t blobFramesPublished() const { return blob_frames_published_; }
  const sanity::TimeGate<std::string>& timeGate() const { return time_gate_; }

 private:
  void onOdometry(const odometry_t& odom, const std::string& channel);
  // A range of this aircraft's exchanges, as its own radio (or the simulator) reported it: the
  // rest of UWB_RANGE is dropped before its signature is checked.
  bool isOurs(const uwb_range_t& range) const;
  void onRange(const uwb_range_t& range, const std::string& channel);
  void onFrame(const CameraImage& frame);
  // Checks msg's time against its source's (channel + sender); false: refused and counted.
  // *rebased: the source's clock jumped and is taken afresh.
  bool timeOk(const std::string& channel, int sender_id, int64_t utime, bool* rebased);

  runtime::Bus& bus_;
  AgentSettings settings_;
  AgentStateBuilder builder_;
  std::unique_ptr<CameraSource> camera_;
  std::unique_ptr<DetectorFrontEnd> front_end_;
  sanity::TimeGate<std::string> time_gate_;
  std::string state_channel_, blobs_channel_, image_channel_;
  std::int64_t states_published_ = 0, blob_frames_published_ = 0;
};

// How an executable gets its camera: its own command-line options, then (after parsing) the
// source for the aircraft, or null for none. make may throw; the process then stops with the
// message and exit code 2.
struct CameraSourceFactory {
  std::function<void(CLI::App& app)> add_options;
  std::function<std::unique_ptr<CameraSource>(const AgentSettings& settings)> make;
};

// The camera driver's frames (CAMERA_<id>) with --camera, and options --calib, --frame-rate,
// --threshold, --sigma, --camera-id.
CameraSourceFactory onboardCameraFactory();

// main() of an agent executable: the common process options plus --rate, --camera and
// --publish-images, then the factory's options; runs an AgentProcess until stopped.
int agentMain(int argc, char** argv, const CameraSourceFactory& camera_factory);

}  // namespace glint::agents
