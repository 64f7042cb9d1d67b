#include "estimator/estimator_process.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "runtime/cli_checks.hpp"
#include "runtime/process.hpp"

namespace glint::estimator {

SwarmEstimatorParams EstimatorSettings::resolvedSwarmParams() const {
  SwarmEstimatorParams p = swarm;
  p.joint.enabled = joint_mode == "on" || (joint_mode == "auto" && p.kind == EstimatorKind::kAml);
  return p;
}

CameraEstimationParams EstimatorSettings::cameraParams(int self_id) const {
  CameraEstimationParams cam;
  cam.reflection = reflection_preset == "outdoor" ? ReflectionParams::outdoor() : ReflectionParams::indoor();
  cam.reflection_covariance =
      reflection_preset == "outdoor" ? ReflectionCovarianceParams::outdoor() : ReflectionCovarianceParams::indoor();
  cam.baseline.marker_spacing_m = marker_spacing_m;
  cam.mount_pitch_rad = mount_pitch_rad;
  cam.seed = static_cast<std::uint64_t>(self_id) + 1;
  return cam;
}

void addEstimatorOptions(CLI::App& app, EstimatorSettings& s) {
  using runtime::cli::InRange;
  using runtime::cli::Positive;
  app.add_option_function<std::string>(
         "--estimator", [&s](const std::string& name) { s.swarm.kind = *parseEstimatorKind(name); },
         "UWB pose estimator: aml (paper 001) or ekf (baseline)")
      ->check(CLI::IsMember({toString(EstimatorKind::kAml), toString(EstimatorKind::kEkf)}));
  app.add_option("--tau", s.swarm.pairwise.tau_s, "forgetting time constant, s")->check(Positive(3600.0));
  app.add_option("--joint", s.joint_mode,
                 "joint refinement over the whole swarm's ranges: on, off (pairwise only, as paper 001), "
                 "or auto (on for aml, off for the ekf baseline)")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--stale-after", s.swarm.stale_after_s, "message time without data before a neighbour is stale, s")
      ->check(Positive(600.0));
  app.add_flag("--ignore-lever-arms", [&s](int64_t) { s.swarm.lever_arms = false; },
               "treat every UWB antenna as if at its body origin (ignore the broadcast tag offsets)");
  app.add_option("--calib", s.calibration_path, "camera calibration (OCamCalib): turns on the camera path (BLOBS_<id>)");
  app.add_option("--reflection", s.reflection_preset, "reflection estimator parameters, Table I: indoor or outdoor")
      ->check(CLI::IsMember({"indoor", "outdoor"}));
  app.add_option("--marker-spacing", s.marker_spacing_m, "marker baseline: spacing of the transmitters' LEDs, m")
      ->check(Positive(10.0));
  app.add_option("--camera-pitch", s.mount_pitch_rad, "camera mount pitch, rad down from body x")
      ->check(InRange(-M_PI_2, M_PI_2));
  app.add_option("--checkpoint-dir", s.checkpoint_dir, "warm restart: checkpoint into this folder and resume from it");
  app.add_option("--checkpoint-period", s.checkpoint_period_s, "message time between checkpoints, s")
      ->check(InRange(0.5, 3600.0));
  app.add_option("--checkpoint-max-age", s.checkpoint_max_age_s, "oldest checkpoint to resume from, s of message time")
      ->check(Positive(60.0));
  app.add_option("--rejoin-after", s.rejoin.silent_after_s,
                 "a neighbour silent for longer (s of its message time) starts afresh, invalid until re-acquired; 0 (default): off")
      ->check(InRange(0.0, 600.0));
  app.add_option("--restart-after-silence", s.rejoin.own_silent_after_s,
                 "own broadcasts silent for longer (s): the localizer starts over, every neighbour invalid until re-acquired; 0: off")
      ->check(InRange(0.0, 600.0));
  app.add_option("--reacquire-after", s.rejoin.reacquire_min_s,
                 "least message time after such a return before its pose is valid again, s")
      ->check(InRange(0.0, 600.0));
}

std::vector<std::string> estimatorArgs(const EstimatorSettings& s) {
  std::vector<std::string> a{"--estimator", toString(s.swarm.kind),       "--tau",         runtime::exactArg(s.swarm.pairwise.tau_s),
                             "--joint",     s.joint_mode,       "--stale-after", runtime::exactArg(s.swarm.stale_after_s)};
  if (!s.swarm.lever_arms) a.push_back("--ignore-lever-arms");
  // Only when not the defaults: the argv of existing runs stays as it was.
  const RejoinParams rejoin_default;
  if (s.rejoin.silent_after_s != rejoin_default.silent_after_s)
    a.insert(a.end(), {"--rejoin-after", runtime::exactArg(s.rejoin.silent_after_s)});
  if (s.rejoin.own_silent_after_s != rejoin_default.own_silent_after_s)
    a.insert(a.end(), {"--restart-after-silence", runtime::exactArg(s.rejoin.own_silent_after_s)});
  if (s.rejoin.reacquire_min_s != rejoin_default.reacquire_min_s)
    a.insert(a.end(), {"--reacquire-after", runtime::exactArg(s.rejoin.reacquire_min_s)});
  if (!s.calibration_path.empty()) {
    a.insert(a.end(), {"--calib", s.calibration_path, "--reflection", s.reflection_preset, "--marker-spacing",
                       runtime::exactArg(s.marker_spacing_m), "--camera-pitch", runtime::exactArg(s.mount_pitch_rad)});
  }
  return a;
}

EstimatorProcess::EstimatorProcess(runtime::Bus& bus, int self_id, const EstimatorSettings& settings,
                                   runtime::Process* process)
    : bus_(bus),
      node_(self_id, settings.resolvedSwarmParams(), settings.time_gate),
      out_channel_(runtime::channel("REL_POSE", self_id)),
      summary_channel_(runtime::channel("POSE_SUMMARY", self_id)),
      settings_(settings) {
  node_.setRejoin(settings.rejoin);
  if (!bus_.isLog()) node_.setWallClock(sanity::wallClockUs);  // used only when max_wall_skew_us > 0
  bus_.subscribe<glint::agent_state_t>(
      "AGENT_STATE_[0-9]+", [this](const glint::agent_state_t& m, const std::string& c) { onAgentState(m, c); }, 2000);
  std::string detail = std::string("estimator ") + toString(settings.swarm.kind);
  if (!settings.calibration_path.empty()) {
    node_.enableCamera(vision::OcamModel::fromFile(settings.calibration_path), settings.cameraParams(self_id));
    bus_.subscribe<glint::blob_observation_t>(
        runtime::channel("BLOBS", self_id),
        [this](const glint::blob_observation_t& msg, const std::string& channel) {
          for (const auto& why : node_.onBlobs(msg)) bus_.reject(channel, why);
        },
        600);
    detail += ", camera (" + settings.reflection_preset + ")";
  }
  process_ = process;
  detail_ = detail;
  if (process != nullptr) process->setDetail(detail);
  if (!settings_.checkpoint_dir.empty()) loadCheckpoint();
}

void EstimatorProcess::onAgentState(const glint::agent_state_t& msg, const std::string& channel) {
  if (channel != runtime::channel("AGENT_STATE", msg.sender_id))
    return bus_.reject(channel, "sender id does not match the channel");
  if (!judged_checkpoint_) resumeOrBootstrap(msg.utime);
  std::vector<glint::relative_poses_t> out;
  for (const auto& why : node_.onAgentState(msg, &out)) bus_.reject(channel, why);
  for (const auto& poses : out) {
    bus_.publish(out_channel_, poses);
    if (auto summary = summarizer_.offer(poses)) bus_.publish(summary_channel_, *summary);
  }
  if (!out.empty()) logFusedSources(msg.utime);
  if (process_ != nullptr && msg.sender_id == node_.selfId()) process_->setDetail(detail_ + "; " + robustCountsText(node_.robustCounts()));
  if (!out.empty() && !settings_.checkpoint_dir.empty()) maybeCheckpoint(msg.utime);
}

// Which sources each neighbour's fused pose used: counted per own broadcast, logged as a share per
// neighbour every 10 s of message time.
void EstimatorProcess::logFusedSources(int64_t utime) {
  for (const auto& [target, f] : node_.lastFusion())
    ++fused_sources_[target][fusionSourcesName(f.sources) + (f.gated ? " (gated)" : "")];
  if (fused_log_utime_ < 0) fused_log_utime_ = utime;
  if (utime - fused_log_utime_ < 10'000'000) return;
  for (const auto& [target, counts] : fused_sources_) {
    int total = 0;
    for (const auto& [what, n] : counts) total += n;
    std::string line;
    for (const auto& [what, n] : counts)
      line += (line.empty() ? "" : ", ") + what + " " + std::to_string(100 * n / std::max(total, 1)) + "%";
    spdlog::info("fused pose of {} over the last 10 s: {}", target, line);
  }
  fused_sources_.clear();
  fused_log_utime_ = utime;
}

}  // namespace glint::estimator
