// glint-agent --id I: the onboard front end. Gathers the aircraft's odometry (ODOM_<id>) and the
// UWB ranges it takes part in (UWB_RANGE), and broadcasts its state (AGENT_STATE_<id>) at 10 Hz
// on message time, as the paper's aircraft do.
//
// Camera back end (--camera, or a scenario whose camera.observers lists this id): renders the
// aircraft's UV camera at 60 Hz of message time, runs the detector and publishes BLOBS_<id>
// (blob_observation_t). SIMULATION ONLY: the frames are rendered from the simulator's TRUTH
// channel (world poses of every aircraft), which no real aircraft has; a real one would take its
// frames from the camera driver. Raw images stay inside this process unless --publish-images
// (IMAGE_<id>, image_t, ~360 kB each).
#include <glint/truth_t.hpp>

#include "agents/agent_state_builder.hpp"
#include "agents/camera_front_end.hpp"
#include "runtime/process.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"

using glint::runtime::Process;

int main(int argc, char** argv) {
  double rate_hz = 10.0;
  bool camera = false, publish_images = false;
  std::string scenario_name;
  std::unique_ptr<glint::agents::AgentStateBuilder> builder;
  std::unique_ptr<glint::agents::CameraFrontEnd> front_end;
  return glint::runtime::processMain(
      "glint-agent", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--rate", rate_hz, "agent-state broadcast rate, Hz")->check(CLI::Range(0.5, 100.0));
        app.add_flag("--camera", camera, "run the (simulated) camera back end: render from TRUTH, detect, publish BLOBS_<id>");
        app.add_option("--scenario", scenario_name,
                       "scenario (name or path) whose camera section sets the camera and scene; a camera "
                       "listed there for this id turns the back end on");
        app.add_flag("--publish-images", publish_images, "also publish the rendered frames on IMAGE_<id>");
      },
      [&](Process& process) {
        const int id = process.id();
        builder = std::make_unique<glint::agents::AgentStateBuilder>(id, static_cast<int64_t>(1e6 / rate_hz));
        auto& bus = process.bus();
        glint::sim::Scenario scenario;
        if (!scenario_name.empty()) {
          scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath(scenario_name));
          camera = camera || scenario.hasCamera(id);
        }
        if (camera) {
          const auto& c = scenario.camera;
          glint::agents::CameraFrontEndConfig cfg;
          cfg.observer_id = id;
          cfg.render.frame_rate_hz = c.frame_rate_hz;
          cfg.render.mount_pitch_rad = c.mount_pitch_rad;
          cfg.render.exposure_ms = c.exposure_ms;
          cfg.render.surface = glint::agents::surfaceByName(c.surface);
          cfg.render.markers = glint::agents::markersByName(c.markers, c.marker_spacing_m, c.led_intensity_scale);
          cfg.render.seed = scenario.seed * 1000 + static_cast<std::uint64_t>(id) + 1;
          cfg.detector.threshold = c.threshold;
          cfg.detector.sigma = c.sigma;
          cfg.keep_images = publish_images;
          const std::string calib = c.calibration.front() == '/' ? c.calibration : glint::sim::configDir() + "/" + c.calibration;
          const auto model = glint::vision::OcamModel::fromFile(calib);
          front_end = std::make_unique<glint::agents::CameraFrontEnd>(model, cfg);
          const std::string blobs_channel = glint::runtime::channel("BLOBS", id);
          const std::string image_channel = glint::runtime::channel("IMAGE", id);
          // TRUTH: simulation only (the renderer's world poses).
          bus.subscribe<glint::truth_t>("TRUTH", [&, blobs_channel, image_channel](const glint::truth_t& truth, const std::string& channel) {
            std::vector<glint::agents::CameraFrame> frames;
            if (auto why = front_end->addTruth(truth, &frames); !why.empty()) return bus.reject(channel, why);
            for (const auto& f : frames) {
              bus.publish(blobs_channel, f.blobs);
              if (f.image) bus.publish(image_channel, *f.image);
            }
          }, 200);
          process.setDetail("camera " + c.surface + ", " + c.markers + " markers");
          spdlog::info("camera back end on (simulated from TRUTH): {} Hz, surface {}, markers {}", c.frame_rate_hz,
                       c.surface, c.markers);
        }
        const std::string out_channel = glint::runtime::channel("AGENT_STATE", id);
        bus.subscribe<glint::odometry_t>(glint::runtime::channel("ODOM", id), [&, out_channel](const glint::odometry_t& odom, const std::string& channel) {
          if (front_end) {
            if (auto why = front_end->addOdometry(odom); !why.empty()) return bus.reject(channel, why);
          }
          if (auto why = builder->addOdometry(odom); !why.empty()) return bus.reject(channel, why);
          if (auto state = builder->takeDue()) bus.publish(out_channel, *state);
        }, 500);
        bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& range, const std::string& channel) {
          if (auto why = builder->addRange(range); !why.empty()) bus.reject(channel, why);
        }, 5000);
      });
}
