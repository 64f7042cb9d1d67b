// glint-estimator --id I [--estimator aml|ekf] [--tau S] [--calib FILE ...]: the relative poses
// of every neighbour of aircraft I. Subscribes every AGENT_STATE_<j> (velocity, height, yaw,
// ranges) and publishes REL_POSE_<I> (source uwb) each time its own broadcast arrives (10 Hz,
// message time). A neighbour that falls silent is reported stale.
//
// With --calib (the camera's OCamCalib file) it also subscribes BLOBS_<I> (the aircraft's own
// camera) and adds, per identified transmitter, the reflection estimate (paper 000) and the
// UVDAR-like marker-spacing baseline to REL_POSE_<I> (sources reflection, marker_baseline; frame
// L_I, rotated from the camera's gravity-aligned frame by I's odometry yaw). The logic is
// EstimatorNode's.
//
// Every REL_POSE_<I> also carries one pose of source fused per neighbour (the UWB pose and the
// reflection estimate fused, estimator/pose_fusion.hpp); without a camera it is the UWB pose. The
// sources a neighbour's fused pose rests on are logged (info) every 10 s as shares, e.g.
// "fused pose of 2 over the last 10 s: reflection+range (gated) 12%, uwb+reflection+range 88%".
#include "estimator/estimator_node.hpp"
#include "runtime/process.hpp"

#include <map>
#include <string>

using glint::runtime::Process;

int main(int argc, char** argv) {
  glint::estimator::SwarmEstimatorParams params;
  std::string joint_mode = "auto";
  std::unique_ptr<glint::estimator::EstimatorNode> node;
  std::map<int, std::map<std::string, int>> fused_sources;  // per neighbour: broadcasts per source set
  int64_t fused_log_utime = -1;
  std::string calib, reflection_preset = "indoor";
  double marker_spacing_m = 0.35, mount_pitch_deg = 0.0;
  return glint::runtime::processMain(
      "glint-estimator", argc, argv,
      [&](CLI::App& app) {
        app.add_option("--estimator", params.kind, "UWB pose estimator: aml (paper 001) or ekf (baseline)")
            ->check(CLI::IsMember({"aml", "ekf"}));
        app.add_option("--tau", params.pairwise.tau_s, "forgetting time constant, s")->check(CLI::PositiveNumber);
        app.add_option("--joint", joint_mode,
                       "joint refinement over the whole swarm's ranges: on, off (pairwise only, as paper 001), "
                       "or auto (on for aml, off for the ekf baseline)")
            ->check(CLI::IsMember({"auto", "on", "off"}));
        app.add_option("--stale-after", params.stale_after_s, "message time without data before a neighbour is stale, s");
        app.add_option("--calib", calib, "camera calibration (OCamCalib): turns on the camera path (BLOBS_<id>)");
        app.add_option("--reflection", reflection_preset, "reflection estimator parameters, Table I: indoor or outdoor")
            ->check(CLI::IsMember({"indoor", "outdoor"}));
        app.add_option("--marker-spacing", marker_spacing_m, "marker baseline: spacing of the transmitters' LEDs, m")
            ->check(CLI::PositiveNumber);
        app.add_option("--camera-pitch-deg", mount_pitch_deg, "camera mount pitch, degrees down from body x");
      },
      [&](Process& process) {
        params.joint = joint_mode == "on" || (joint_mode == "auto" && params.kind == "aml");
        const int self_id = process.id();
        node = std::make_unique<glint::estimator::EstimatorNode>(self_id, params);
        auto& bus = process.bus();
        const std::string out_channel = glint::runtime::channel("REL_POSE", self_id);
        bus.subscribe<glint::agent_state_t>("AGENT_STATE_[0-9]+", [&, out_channel](const glint::agent_state_t& msg, const std::string& channel) {
          if (channel != glint::runtime::channel("AGENT_STATE", msg.sender_id))
            return bus.reject(channel, "sender id does not match the channel");
          std::vector<glint::relative_poses_t> out;
          for (const auto& why : node->onAgentState(msg, &out)) bus.reject(channel, why);
          for (const auto& poses : out) bus.publish(out_channel, poses);
          if (out.empty()) return;
          // Which sources each neighbour's fused pose used: counted per broadcast, logged as a
          // share per neighbour every 10 s of message time.
          for (const auto& [target, f] : node->lastFusion())
            ++fused_sources[target][glint::estimator::fusionSourcesName(f.sources) + (f.gated ? " (gated)" : "")];
          if (fused_log_utime < 0) fused_log_utime = msg.utime;
          if (msg.utime - fused_log_utime >= 10'000'000) {
            for (const auto& [target, counts] : fused_sources) {
              int total = 0;
              for (const auto& [what, n] : counts) total += n;
              std::string line;
              for (const auto& [what, n] : counts)
                line += (line.empty() ? "" : ", ") + what + " " + std::to_string(100 * n / std::max(total, 1)) + "%";
              spdlog::info("fused pose of {} over the last 10 s: {}", target, line);
            }
            fused_sources.clear();
            fused_log_utime = msg.utime;
          }
        }, 2000);
        std::string detail = "estimator " + params.kind;
        if (!calib.empty()) {
          glint::estimator::CameraEstimationParams cam;
          cam.reflection = reflection_preset == "outdoor" ? glint::estimator::ReflectionParams::outdoor()
                                                          : glint::estimator::ReflectionParams::indoor();
          cam.baseline.marker_spacing_m = marker_spacing_m;
          cam.mount_pitch_rad = mount_pitch_deg * M_PI / 180.0;
          cam.seed = static_cast<std::uint64_t>(self_id) + 1;
          node->enableCamera(glint::vision::OcamModel::fromFile(calib), cam);
          bus.subscribe<glint::blob_observation_t>(glint::runtime::channel("BLOBS", self_id), [&](const glint::blob_observation_t& msg, const std::string& channel) {
            for (const auto& why : node->onBlobs(msg)) bus.reject(channel, why);
          }, 600);
          detail += ", camera (" + reflection_preset + ")";
        }
        process.setDetail(detail);
      });
}
