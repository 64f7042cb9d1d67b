// The fusion against its sources at the same instants: the (observer, target) estimates that one
// REL_POSE message carried from the UWB source, the reflection source and the fusion together.
// Comparing each source's MAE over its own estimates mixes in the periods the others are
// missing (the fused pose is the UWB's whenever the camera does not see the target); here every
// source is judged on the same samples.
//
// Beside the MAE, the covariance diagnostics per axis: the mean of e_a^2 / P_aa (1 when the
// variance of axis a is consistent; > 1 over-confident, < 1 over-cautious), in the observer frame
// L_i (x, y, z) and in the line-of-sight frame (depth along the true line of sight, lateral
// horizontal, and the third axis, up-ish), where the camera's weak axis (depth) shows.
// Plain C++ over Eigen; no LCM.
#pragma once

#include <Eigen/Core>

#include <map>
#include <vector>

#include "swarm/consistency.hpp"
#include "swarm/eval.hpp"

namespace glint::eval {

// Per-axis normalized errors, mean of e_a^2 / P_aa, in L_i and in the line-of-sight frame.
class AxisConsistency {
 public:
  void add(const EstimateError& e);
  int n() const { return n_; }
  Eigen::Vector3d local() const { return n_ > 0 ? Eigen::Vector3d(local_ / n_) : Eigen::Vector3d::Zero(); }
  Eigen::Vector3d lineOfSight() const { return n_ > 0 ? Eigen::Vector3d(los_ / n_) : Eigen::Vector3d::Zero(); }

 private:
  int n_ = 0;
  Eigen::Vector3d local_ = Eigen::Vector3d::Zero(), los_ = Eigen::Vector3d::Zero();
};

struct MatchedSource {
  Eigen::Vector3d mae_m = Eigen::Vector3d::Zero();  // per axis, frame L_i
  double mae_norm_m = 0.0;                          // |mae_m|
  NeesStats nees;
  AxisConsistency axes;
};

struct MatchedComparison {
  int samples = 0;  // (message, observer, target) with UWB, reflection and fused estimates
  std::map<Source, MatchedSource> sources;
};

MatchedComparison compareMatched(const std::vector<EstimateError>& errors);

}  // namespace glint::eval
