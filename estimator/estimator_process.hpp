// The estimator process of one aircraft as an object on a bus: subscribes every AGENT_STATE_<j>
// (and, with a camera, BLOBS_<id>), runs EstimatorNode, publishes REL_POSE_<id>
// (and its digest POSE_SUMMARY_<id> at 2 Hz). The same object
// runs live (glint-estimator on an LcmBus) and offline (glint-replay on a LogBus).
#pragma once

#include <CLI/CLI.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimator/estimator_node.hpp"
#include "estimator/pose_summary.hpp"
#include "runtime/bus.hpp"

namespace glint::runtime {
class Process;
}

namespace glint::estimator {

// Everything that configures one aircraft's estimator. Numbers stay numbers: the launcher turns
// them into arguments with toArgs (exact round trip), the replay uses them directly.
struct EstimatorSettings {
  SwarmEstimatorParams swarm;
  std::string joint_mode = "auto";  // on | off | auto (on for aml, off for the ekf baseline)
  // The camera path: on when calibration_path is set.
  std::string calibration_path;
  std::string reflection_preset = "indoor";  // indoor | outdoor (paper 000, Table I)
  double marker_spacing_m = 0.35;
  double mount_pitch_rad = 0.0;  // camera pitched down from body x
  // Per-sender message-time checks (sanity/time_gate.hpp); the wall-clock check applies on a live
  // bus only and is off unless max_wall_skew_us is set (simulated time is not wall time).
  sanity::TimeGateParams time_gate;
  // Warm restart (estimator/checkpoint.hpp): with a folder, the estimator checkpoints there every
  // checkpoint_period_s of message time and, when it starts, resumes from a checkpoint at most
  // checkpoint_max_age_s older than the first message it hears (else it bootstraps cold).
  std::string checkpoint_dir;
  double checkpoint_period_s = 0.5;
  double checkpoint_max_age_s = 5.0;
  // After a silence (estimator/rejoin_policy.hpp): its own, the localizer starts over; a
  // neighbour's (off by default), it starts afresh; invalid until re-acquired.
  RejoinParams rejoin;

  SwarmEstimatorParams resolvedSwarmParams() const;  // joint_mode applied
  CameraEstimationParams cameraParams(int self_id) const;
};

// The command-line options of glint-estimator, bound to settings.
void addEstimatorOptions(CLI::App& app, EstimatorSettings& settings);
// The arguments that make glint-estimator run with exactly these settings.
std::vector<std::string> estimatorArgs(const EstimatorSettings& settings);

class EstimatorProcess {
 public:
  // process (may be null): where the status detail goes.
  EstimatorProcess(runtime::Bus& bus, int self_id, const EstimatorSettings& settings,
                   runtime::Process* process = nullptr);

  const EstimatorNode& node() const { return node_; }
  // The NLOS accounting of the UWB estimators (estimator/robust_ranges.hpp).
  const RobustRangeCounts& robustCounts() const { return node_.robustCounts(); }

 private:
  void onAgentState(const glint::agent_state_t& msg, const std::string& channel);
  void logFusedSources(int64_t utime);
  // Warm restart (estimator_checkpointing.cpp).
  void loadCheckpoint();
  void resumeOrBootstrap(int64_t first_utime);
  void maybeCheckpoint(int64_t utime);
  double checkpointPeriodS() const;

  runtime::Bus& bus_;
  EstimatorNode node_;
  std::string out_channel_;
  // The ground station's digest on the swarm bus (POSE_SUMMARY_<id>; docs/buses.md).
  PoseSummarizer summarizer_;
  std::string summary_channel_;
  std::map<int, std::map<std::string, int>> fused_sources_;  // per neighbour: broadcasts per source set
  int64_t fused_log_utime_ = -1;
  runtime::Process* process_ = nullptr;
  std::string detail_;  // the heartbeat's detail, the robust counts appended
  EstimatorSettings settings_;
  std::optional<WarmState> checkpoint_;  // read at start, until the first own broadcast judges its age
  bool judged_checkpoint_ = false;
  int64_t checkpoint_utime_ = -1;  // message time of the last checkpoint written
  std::size_t checkpoint_bytes_ = 0;  // its size (the period grows with it)
  bool checkpoint_write_failed_ = false;
};

}  // namespace glint::estimator
