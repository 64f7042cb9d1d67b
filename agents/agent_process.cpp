#include "agents/blob_publishing.hpp"
#include "agents/agent_process.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "agents/onboard_camera.hpp"
#include "runtime/cli_checks.hpp"
#include "runtime/data_dir.hpp"
#include "runtime/process.hpp"
#include "sanity/message_checks.hpp"

namespace glint::agents {

void addAgentOptions(CLI::App& app, AgentSettings& s) {
  app.add_option("--rate", s.rate_hz, "agent-state broadcast rate, Hz")->check(runtime::cli::InRange(0.5, 100.0));
  app.add_flag("--camera", s.camera, "run the camera back end: detect blobs in every frame, publish BLOBS_<id>");
  app.add_flag("--publish-images", s.publish_images, "also publish the camera's frames on IMAGE_<id>");
  app.add_option_function<std::vector<std::string>>(
      "--tag",
      [&s](const std::vector<std::string>& tags) {
        s.tag_offsets_m.clear();
        for (const auto& t : tags) {
          std::array<double, 3> l{};
          char tail = 0;
          if (std::sscanf(t.c_str(), "%lf,%lf,%lf%c", &l[0], &l[1], &l[2], &tail) != 3)
            throw CLI::ValidationError("--tag", "'" + t + "' is not X,Y,Z (m)");
          for (double x : l)
            if (!(std::abs(x) <= 5.0)) throw CLI::ValidationError("--tag", "'" + t + "': each |x| must be <= 5 m");
          s.tag_offsets_m.push_back(l);
        }
        if (s.tag_offsets_m.size() > 16) throw CLI::ValidationError("--tag", "at most 16 tags");
      },
      "a UWB antenna's lever arm X,Y,Z on the body (m, x forward, y left, z up); repeat per tag, id = order");
}

std::vector<std::string> agentArgs(const AgentSettings& s) {
  std::vector<std::string> a{"--rate", runtime::exactArg(s.rate_hz)};
  if (s.camera) a.push_back("--camera");
  if (s.publish_images) a.push_back("--publish-images");
  for (const auto& l : s.tag_offsets_m)
    a.insert(a.end(), {"--tag", runtime::exactArg(l[0]) + "," + runtime::exactArg(l[1]) + "," + runtime::exactArg(l[2])});
  return a;
}

AgentProcess::AgentProcess(runtime::Bus& bus, AgentSettings settings, std::unique_ptr<CameraSource> camera)
    : bus_(bus),
      settings_(settings),
      builder_(settings.id, static_cast<int64_t>(1e6 / settings.rate_hz), settings.tag_offsets_m),
      camera_(std::move(camera)),
      time_gate_(settings.time_gate),
      state_channel_(runtime::channel("AGENT_STATE", settings.id)),
      blobs_channel_(runtime::channel("BLOBS", settings.id)),
      image_channel_(runtime::channel("IMAGE", settings.id)) {
  if (camera_) {
    front_end_ = std::make_unique<DetectorFrontEnd>(settings_.id, camera_->description(), settings_.publish_images);
    camera_->subscribe(bus_, [this](const CameraImage& frame) { onFrame(frame); });
  }
  bus_.subscribe<odometry_t>(runtime::channel("ODOM", settings_.id),
                             [this](const odometry_t& odom, const std::string& channel) { onOdometry(odom, channel); },
                             500);
  bus_.subscribe<uwb_range_t>(
      "UWB_RANGE", [this](const uwb_range_t& range, const std::string& channel) { onRange(range, channel); }, 5000,
      [this](const uwb_range_t& range) { return isOurs(range); });
}

bool AgentProcess::timeOk(const std::string& channel, int sender_id, int64_t utime, bool* rebased) {
  std::optional<int64_t> wall;
  if (time_gate_.params().max_wall_skew_us > 0 && !bus_.isLog()) wall = sanity::wallClockUs();
  const auto c = time_gate_.check(channel + "/" + std::to_string(sender_id), utime, wall);
  if (!c.ok()) bus_.reject(channel, c.reason);
  if (c.rebased()) spdlog::warn("{} from {}: message time jumped and stayed; taken as the new time", channel, sender_id);
  *rebased = c.rebased();
  return c.ok();
}

bool AgentProcess::isOurs(const uwb_range_t& range) const {
  if (range.initiator_id != settings_.id && range.responder_id != settings_.id) return false;
  // Our own radio's report (or the simulator's, sender -1): the other end's driver reports the
  // same exchange for its own aircraft.
  return range.sender_id < 0 || range.sender_id == settings_.id;
}

void AgentProcess::onRange(const uwb_range_t& range, const std::string& channel) {
  if (const char* why = sanity::check(range); *why) return bus_.reject(channel, why);
  bool rebased = false;
  if (!timeOk(channel, range.sender_id, range.utime, &rebased)) return;
  if (rebased) builder_.restartRanges();
  if (auto why = builder_.addRange(range); !why.empty()) bus_.reject(channel, why);
}

void AgentProcess::onOdometry(const odometry_t& odom, const std::string& channel) {
  if (const char* why = sanity::check(odom); *why) return bus_.reject(channel, why);
  if (odom.sender_id != settings_.id) return bus_.reject(channel, "odometry of another aircraft");
  bool rebased = false;
  if (!timeOk(channel, odom.sender_id, odom.utime, &rebased)) return;
  if (rebased) builder_.restartOdometry();
  // The camera sees it first: a sample it refuses (non-finite attitude) is no good for the
  // broadcast either.
  if (camera_) {
    if (auto why = camera_->addOdometry(odom); !why.empty()) return bus_.reject(channel, why);
  }
  if (auto why = builder_.addOdometry(odom); !why.empty()) return bus_.reject(channel, why);
  if (auto state = builder_.takeDue()) {
    bus_.publish(state_channel_, *state);
    ++states_published_;
  }
  bus_.countDropped(builder_.takeRangesNotCarried());
}

void AgentProcess::onFrame(const CameraImage& frame) {
  const CameraFrame f = front_end_->process(frame);
  publishBlobs(bus_, blobs_channel_, f);
  ++blob_frames_published_;
  if (f.image) bus_.publish(image_channel_, *f.image);
}

CameraSourceFactory onboardCameraFactory() {
  struct Options {
    std::string calib = runtime::dataDir("GLINT_CONFIG_DIR", "config", GLINT_BUILD_TREE_CONFIG_DIR) +
                        "/cameras/calib_results_bf_uv_fe.txt";
    OnboardCameraConfig camera;
    vision::DetectorConfig detector;
    int camera_id = 0;
  };
  auto opt = std::make_shared<Options>();
  CameraSourceFactory f;
  f.add_options = [opt](CLI::App& app) {
    app.add_option("--calib", opt->calib, "the camera's OCamCalib calibration file")->capture_default_str();
    app.add_option("--frame-rate", opt->camera.frame_rate_hz, "the camera driver's frame rate, Hz")
        ->check(runtime::cli::InRange(1.0, 1000.0))
        ->capture_default_str();
    app.add_option("--threshold", opt->detector.threshold, "detector binarization threshold (pixel value)")
        ->check(runtime::cli::InRange(0, 254))
        ->capture_default_str();
    app.add_option("--sigma", opt->detector.sigma, "reflection extent threshold (pixel value)")
        ->check(runtime::cli::InRange(0, 254))
        ->capture_default_str();
    app.add_option("--camera-id", opt->camera_id, "the camera's id on this aircraft")
        ->check(runtime::cli::InRange(0, 255))
        ->capture_default_str();
    app.add_option("--camera-pitch", opt->detector.mount_pitch_rad, "camera mount pitch, rad down from body x")
        ->check(runtime::cli::InRange(-M_PI_2, M_PI_2))
        ->capture_default_str();
  };
  f.make = [opt](const AgentSettings& settings) -> std::unique_ptr<CameraSource> {
    if (!settings.camera) return nullptr;
    CameraDescription d;
    d.model = vision::OcamModel::fromFile(opt->calib);
    d.detector = opt->detector;
    d.camera_id = opt->camera_id;
    d.detail = "driver on " + OnboardCamera::channelFor(settings.id);
    OnboardCameraConfig c = opt->camera;
    c.observer_id = settings.id;
    return std::make_unique<OnboardCamera>(std::move(d), c);
  };
  return f;
}

int agentMain(int argc, char** argv, const CameraSourceFactory& camera_factory) {
  AgentSettings settings;
  std::unique_ptr<AgentProcess> agent;
  return runtime::processMain(
      "glint-agent", argc, argv,
      [&](CLI::App& app) {
        addAgentOptions(app, settings);
        if (camera_factory.add_options) camera_factory.add_options(app);
      },
      [&](runtime::Process& process) {
        settings.id = process.id();
        std::unique_ptr<CameraSource> camera = camera_factory.make ? camera_factory.make(settings) : nullptr;
        agent = std::make_unique<AgentProcess>(process.bus(), settings, std::move(camera));
        if (const auto* c = agent->camera()) {
          process.setDetail("camera " + c->description().detail);
          spdlog::info("camera back end on: {}", c->description().detail);
        }
      });
}

}  // namespace glint::agents
