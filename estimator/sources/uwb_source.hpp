// The UWB source: the pairwise and joint relative pose estimates of SwarmEstimator (paper 001 and
// the joint refinement), one per neighbour heard so far. Gate: an estimate that is not valid is
// neither fused nor published with figures. Timeout: SwarmEstimatorParams::stale_after_s without
// a range or a broadcast of the neighbour marks it stale (published, flagged, not fused).
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "estimator/pose_fusion.hpp"
#include "estimator/sources/source_status.hpp"
#include "estimator/sources/uwb_covariance.hpp"
#include "estimator/swarm_estimator.hpp"

namespace glint::estimator {

class UwbSource {
 public:
  UwbSource(int self_id, SwarmEstimatorParams params) : swarm_(self_id, std::move(params)) {}

  // Any agent's broadcast. Returns the reasons of anything refused.
  std::vector<std::string> addAgentState(const AgentStateSample& state);
  // Solves for every neighbour at message time now; the estimates stay until the next call.
  const std::vector<NeighbourPose>& update(int64_t now_utime);
  const std::vector<NeighbourPose>& estimates() const { return estimates_; }

  // The fusion input of neighbour `id` from the last update, stamped now (nullopt: gated or stale).
  std::optional<UwbInput> input(const NeighbourPose& n) const;
  static SourceStatus status(const NeighbourPose& n);
  // The covariance published and fused for n (uwb_covariance.hpp: the solver's, made consistent).
  Eigen::Matrix4d covariance(const NeighbourPose& n) const;

  const SwarmEstimator& swarm() const { return swarm_; }
  // Neighbour id's clock jumped: its estimate starts over (SwarmEstimator::forgetAgent).
  void forgetAgent(int id) {
    swarm_.forgetAgent(id);
    estimates_.erase(std::remove_if(estimates_.begin(), estimates_.end(), [id](const NeighbourPose& n) { return n.id == id; }),
                     estimates_.end());
  }
  SwarmEstimator& swarm() { return swarm_; }  // warm restart
  int selfId() const { return swarm_.selfId(); }

 private:
  SwarmEstimator swarm_;
  int64_t now_utime_ = 0;
  UwbCovarianceParams cov_params_;
  RangeRateCounter range_rate_{cov_params_.rate_window_s};
  std::vector<NeighbourPose> estimates_;
};

}  // namespace glint::estimator
