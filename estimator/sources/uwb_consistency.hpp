// Failures of the UWB pose that the observer can see without a camera, turned into an honest
// covariance. The solver's covariance (scaled, uwb_covariance.hpp) describes the solution's
// spread near its optimum, not a wrong optimum: before convergence and after a heading flip the
// pose sits metres off with a covariance of decimetres (NEES in the thousands, measured).
// Two checks, both on what the observer measures itself:
//  - range: the pose's distance against the observer's own UWB range (the median of its latest
//    ranges, RangeSource). A distance the range contradicts (beyond gate_sigma combined sigmas)
//    means a wrong solution; its error is then mostly lateral (the solution is fitted to the
//    ranges along the whole window, and misses in bearing far more than in distance), so the
//    horizontal covariance grows by (lateral_factor * miss)^2 both ways and the line of sight's
//    by miss^2;
//  - track: consecutive poses that jump farther than the relative motion allows (max relative
//    speed times the time between them) mean the solution is unstable (alternating optima); the
//    squared excess, held with a decay over hold_s, grows the horizontal covariance.
// The height (z) apart: it rests on the range finders, whose error the scaling of the solver's z
// variance does not capture alone. With the observer's id given (and the agents' heights fed
// through addHeight) its variance comes from the residuals against the direct height differences
// (uwb_height.hpp); without, it is floored at min_height_var_m2.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>

#include "estimator/pose_fusion.hpp"
#include "estimator/sources/uwb_height.hpp"

namespace glint::estimator {

struct UwbConsistencyParams {
  bool enabled = true;
  double range_sigma_m = 0.1;       // the median range's error (ranging noise and bias)
  double gate_sigma = 3.0;          // a distance miss beyond this many combined sigmas is a failure
  double lateral_factor = 3.0;      // the failed pose's lateral error per metre of distance miss
  double max_relative_speed_mps = 3.0;
  double hold_s = 3.0;              // decay time of a jump's variance
  double min_height_var_m2 = 0.1 * 0.1;
  double max_range_age_s = 0.5;
};

class UwbConsistency {
 public:
  explicit UwbConsistency(UwbConsistencyParams params = {}, int self_id = -1, UwbHeightParams height = {})
      : params_(params), self_id_(self_id), heights_(height) {}
  // Any agent's broadcast height (the observer's own or a neighbour's), up, m; vz_mps up.
  void addHeight(int id, int64_t utime, double height_m, double vz_mps) { heights_.addHeight(id, utime, height_m, vz_mps); }
  const UwbHeightCheck& heights() const { return heights_; }
  // The checked covariance (x, y, z, yaw; frame L_i) of neighbour id's pose p_m at utime.
  Eigen::Matrix4d check(int id, int64_t utime, const Eigen::Vector3d& p_m, const Eigen::Matrix4d& cov,
                        const std::optional<RangeInput>& range);
  void forget(int id) {
    tracks_.erase(id);
    heights_.forget(id);
  }

 private:
  struct Track {
    int64_t utime = 0;
    Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
    double jump_var_m2 = 0.0;
  };
  UwbConsistencyParams params_;
  int self_id_ = -1;  // < 0: the height variance floored, not measured
  UwbHeightCheck heights_;
  std::map<int, Track> tracks_;
};

}  // namespace glint::estimator
