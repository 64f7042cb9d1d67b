// glint (BSD-3-Clause): range-only relative EKF baseline in the style of van der Helm et al. 2019 and
// Li et al. 2020. State x = (p, ψ): p j relative to i in i's frame (m), ψ the heading of j's frame in
// i's frame (rad). Driven by both velocities (each in its own frame) and, when given, the yaw rates of
// those frames; updated by the range (and by z_j − z_i when both heights are known). Needs an initial
// value (PairwiseParams::ekf_initial_*), which is exactly its weakness against the AML estimator.
#pragma once

#include "estimator/pose_estimator.hpp"

namespace glint::estimator {

class EkfPoseEstimator final : public PairwiseEstimator {
 public:
  explicit EkfPoseEstimator(const PairwiseParams& params = {});
  bool update(const RangeStep& s, std::string* reject_reason) override;
  PoseEstimate estimate() override;
  int numGated() const { return num_gated_; }

 private:
  PairwiseParams params_;
  bool started_ = false;
  double t_last_s_ = 0.0;
  Eigen::Vector4d x_ = Eigen::Vector4d::Zero();
  Eigen::Matrix4d P_ = Eigen::Matrix4d::Identity();
  double cost_ = 0.0;  // forgetting-weighted sum of squared range innovations (m²), like the AML cost
  int num_ranges_ = 0;
  int num_gated_ = 0;
  int consecutive_gated_ = 0;
};

}  // namespace glint::estimator
