// The UWB pose's height variance from what the observer measures: the range-finder heights.
// The pose's z (frame L_i, up) rests on the heights h_j - h_i the agents broadcast; a fixed floor
// says nothing of how good it is at a given time, and one large enough to be safe makes the
// fusion under-weight the UWB height against the camera's (figures: docs/estimator-tuning.md).
// Here, per neighbour, the pose's z is compared with the direct height difference at the pose's
// time, d(t) = h_j(t) - h_i(t) (each agent's latest broadcast height at or before t, moved to t
// along its vertical velocity). The mean of the squared residual r = z - d over the recent poses
// (an exponential window of time constant window_s) estimates E[e_z^2] + var(d) when the two
// errors are independent. var(d) is the two range finders' noise, each measured from its own
// series: consecutive heights less the motion between them (the broadcast vertical velocity)
// have a mean square of 2 sigma_h^2. Their difference, E[r^2] - sigma_hi^2 - sigma_hj^2, is the
// pose's z variance (floored at min_var_m2); it (or the solver's z variance, when larger)
// replaces the fixed floor once min_samples residuals are in; until then, or
// without heights of both agents, the floor stays. The variance only scales the z row and column
// of the covariance (the correlations stay, the matrix stays positive semi-definite); the pose
// itself is unchanged.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <map>

namespace glint::estimator {

struct UwbHeightParams {
  bool enabled = true;
  double window_s = 5.0;               // time constant of the running mean of r^2
  double max_height_age_s = 0.5;       // a height broadcast older than this at the pose's time: not used
  double max_extrapolation_mps = 5.0;  // vertical speeds above this are not physical: the height is not moved
  double max_residual_m = 20.0;        // a residual beyond this is a wrong height: not counted
  int min_samples = 10;                // residuals before the estimate replaces the floor
  double fallback_var_m2 = 0.1 * 0.1;  // the floor until then
  double min_var_m2 = 0.01 * 0.01;     // the smallest z variance given (1 cm)
  int noise_window = 100;              // consecutive-height steps in the range finder's noise mean
  bool subtract_height_noise = true;   // false: E[r^2] itself (an upper estimate)
};

class UwbHeightCheck {
 public:
  explicit UwbHeightCheck(UwbHeightParams params = {}) : params_(params) {}
  // A broadcast height of agent id at utime (the observer's own or a neighbour's); vz_mps its
  // vertical velocity (up). Non-finite or out-of-order samples are skipped.
  void addHeight(int id, int64_t utime, double height_m, double vz_mps);
  // The covariance (x, y, z, yaw; frame L_i) of observer self's pose of neighbour id, relative
  // height z_m at utime, with its z variance from the residuals (see above).
  Eigen::Matrix4d check(int self, int id, int64_t utime, double z_m, const Eigen::Matrix4d& cov);
  // The current z variance of observer self's pose of neighbour id (the floor until enough residuals).
  double zVariance(int self, int id) const;
  // Agent id's range-finder noise variance, from its consecutive heights (0 until enough).
  double noiseVariance(int id) const;
  void forget(int id);

 private:
  struct Height {
    int64_t utime;
    double h_m, vz_mps;
  };
  struct Noise {
    double mean_step2_m2 = 0.0;
    int n = 0;
  };
  struct Residuals {
    int64_t utime = 0;
    double mean_r2_m2 = 0.0;
    int n = 0;
  };
  bool heightAt(int id, int64_t utime, double* h_m) const;
  UwbHeightParams params_;
  std::map<int, std::deque<Height>> heights_;
  std::map<int, Residuals> residuals_;
  std::map<int, Noise> noise_;
};

}  // namespace glint::estimator
