// NLOS accounting: how many ranges the UWB estimators refused or down-weighted as biased,
// heavy-tailed outliers (ranges through obstacles are long). The joint refinement's Cauchy loss
// (joint_refiner.hpp) down-weights a range continuously; a range counts as down-weighted when its
// residual at a solution exceeds the Cauchy scale c = k·σ_d (its weight below one half), once per
// range however many solves see it. The pairwise estimators' heading-free gate
// (pose_estimator.hpp, outlier_gate_sigma) refuses a range outright; each refusal counts.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "estimator/joint_refiner.hpp"
#include "geometry/rotation.hpp"

namespace glint::estimator {

struct RobustRangeCounts {
  int64_t joint_ranges = 0;        // distinct ranges the joint refinement used
  int64_t joint_downweighted = 0;  // of these, residual beyond the Cauchy scale at some solution
  int64_t pairwise_ranges = 0;     // the observer's own ranges fed to the pairwise estimators
  int64_t pairwise_gated = 0;      // of these, refused by the outlier gate
};

// "ranges down-weighted 12/3400 (joint), gated 5/1700 (pairwise)": the form the status detail and
// glint-eval share (parseRobustCounts reads it back).
inline std::string robustCountsText(const RobustRangeCounts& c) {
  return "ranges down-weighted " + std::to_string(c.joint_downweighted) + "/" + std::to_string(c.joint_ranges) +
         " (joint), gated " + std::to_string(c.pairwise_gated) + "/" + std::to_string(c.pairwise_ranges) + " (pairwise)";
}

// The range residual of the joint model at states (index a − 1 for agent a ≥ 1; 0 the observer):
// ‖p_a(t_k) − p_b(t_k)‖ − d_k with p_a(t) = p_a − Rz(ψ_a)(D_a(t) − b_a·(t_N − t)). cos_yaw / sin_yaw:
// of each state's ψ, computed once for all the ranges of a solution.
inline double jointRangeResidual(const JointRange& r, const std::vector<JointAgentState>& states,
                                 const std::vector<double>& cos_yaw, const std::vector<double>& sin_yaw) {
  const auto at = [&](int a, const Eigen::Vector3d& disp) -> Eigen::Vector3d {
    if (a == 0) return -disp;
    const size_t i = static_cast<size_t>(a - 1);
    const JointAgentState& st = states[i];
    const Eigen::Vector3d v = disp - Eigen::Vector3d(st.bias_mps.x(), st.bias_mps.y(), 0.0) * r.dt_s;
    return st.p_m - Eigen::Vector3d(cos_yaw[i] * v.x() - sin_yaw[i] * v.y(), sin_yaw[i] * v.x() + cos_yaw[i] * v.y(), v.z());
  };
  return (at(r.a, r.disp_a_m) - at(r.b, r.disp_b_m)).norm() - r.range_m;
}

}  // namespace glint::estimator
