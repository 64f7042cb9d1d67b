// Offline evaluation of a recorded run (paper 001, Sec. IV): the relative localization error
// (Eq. 33), the relative heading error, the formation control error (Eq. 34), moving averages,
// the convergence time and per-axis mean absolute errors. Plain C++ over Eigen; no LCM here
// (glint-eval, swarm/eval_main.cpp, reads the log and fills these structs).
//
// Frames: W the simulator's world frame (gravity-aligned, z up); L_i aircraft i's odometry frame,
// gravity-aligned with heading frame_yaw_i in W, so x_W = Rz(frame_yaw_i) x_{L_i};
// F the formation frame (gravity-aligned, yaw unknown), offsets leader-relative.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/rotation.hpp"

namespace glint::eval {

// ---------------------------------------------------------------------------------------------
// Basics
// ---------------------------------------------------------------------------------------------

// Angle wrapped to (-pi, pi]; v rotated about z by yaw_rad (Rz(yaw) v): the geometry room's.
using geometry::rotZ;
using geometry::wrapAngle;

// ---------------------------------------------------------------------------------------------
// Truth
// ---------------------------------------------------------------------------------------------

struct AgentTruth {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // frame W
  double yaw_rad = 0.0;        // body heading in W (unwrapped when interpolated)
  double frame_yaw_rad = 0.0;  // heading of L_i in W (unwrapped when interpolated)
};

struct TruthSample {
  int64_t utime = 0;                 // µs, message time
  std::map<int, AgentTruth> agents;  // per agent id
};

// Per-agent truth tracks with linear interpolation in time. Angles are unwrapped along each track
// before interpolating, so a yaw crossing ±pi interpolates the short way.
class TruthTrack {
 public:
  // Samples may come in any order; duplicates of a utime keep the first. Non-finite agent
  // entries are dropped.
  explicit TruthTrack(std::vector<TruthSample> samples, double max_gap_s = 0.5);

  // The agent's truth at utime, interpolated between the two bracketing samples of that agent;
  // nullopt outside the agent's track or across a gap longer than max_gap_s.
  std::optional<AgentTruth> at(int id, int64_t utime) const;

  const std::vector<TruthSample>& samples() const { return samples_; }  // sorted, as given
  bool empty() const { return samples_.empty(); }
  int64_t firstUtime() const { return samples_.empty() ? 0 : samples_.front().utime; }
  int64_t lastUtime() const { return samples_.empty() ? 0 : samples_.back().utime; }
  std::vector<int> ids() const;  // every agent id seen, ascending

 private:
  struct Track {
    std::vector<int64_t> utime;
    std::vector<AgentTruth> truth;  // angles unwrapped along the track
  };
  std::vector<TruthSample> samples_;
  std::map<int, Track> tracks_;
  int64_t max_gap_us_;
};

// ---------------------------------------------------------------------------------------------
// Relative pose estimates, Eq. 33 and the heading error
// ---------------------------------------------------------------------------------------------

// Matches relative_pose_t::SOURCE_* (1..4); anything else is kOther.
enum class Source { kUwb = 1, kReflection = 2, kMarkerBaseline = 3, kFused = 4, kOther = 0 };
Source sourceFromCode(int code);
const char* sourceName(Source source);  // "uwb", "reflection", "marker_baseline", "fused", "other"

struct Estimate {
  int64_t utime = 0;  // µs, the time the estimate refers to
  int64_t msg_utime = 0;  // µs, the REL_POSE message that carried it (matches one observer's sources)
  int observer = -1;
  int target = -1;
  Source source = Source::kUwb;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // target relative to observer, frame L_obs
  double yaw_rad = 0.0;                                  // heading of L_tgt in L_obs
  bool has_cov = false;                                  // the published position covariance, frame L_obs, m^2
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Zero();
};

struct EstimateError {
  double t_s = 0.0;  // estimate utime minus the run's t0, s
  int64_t msg_utime = 0;  // µs, the carrying REL_POSE message (Estimate::msg_utime)
  int observer = -1;
  int target = -1;
  Source source = Source::kUwb;
  Eigen::Vector3d err_world_m = Eigen::Vector3d::Zero();  // Rz(fy_i) p̂_ij - (p_j - p_i), frame W
  Eigen::Vector3d err_local_m = Eigen::Vector3d::Zero();  // p̂_ij - Rz(-fy_i)(p_j - p_i), frame L_i
  Eigen::Vector3d true_local_m = Eigen::Vector3d::Zero();  // Rz(-fy_i)(p_j - p_i): the line of sight, frame L_i
  double err_norm_m = 0.0;       // Eq. 33: |err_world_m| (= |err_local_m|)
  double heading_err_deg = 0.0;  // |wrap(ψ̂_ij - (fy_j - fy_i))|, degrees, in [0, 180]
  bool has_cov = false;          // the estimate's position covariance, frame L_i (for the NEES, consistency.hpp)
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Zero();
};

// Eq. 33 and the heading error of one estimate against truth interpolated at est.utime;
// nullopt when either agent has no truth there or the estimate is not finite.
std::optional<EstimateError> estimateError(const Estimate& est, const TruthTrack& truth, int64_t t0_utime);

// ---------------------------------------------------------------------------------------------
// Time series
// ---------------------------------------------------------------------------------------------

struct TimeBin {
  double t_s = 0.0;              // bin centre (a multiple of the bin width), s
  double rel_err_m = 0.0;        // mean over the (observer, target) pairs present in the bin
  double heading_err_deg = 0.0;  // same for the heading error
  int num_pairs = 0;
};

// Bins the errors to bin_s (rounded to the nearest multiple); within a bin each pair's estimates
// are averaged first, then the pairs are averaged (each pair counts once). Sorted by time.
std::vector<TimeBin> binByTime(const std::vector<EstimateError>& errors, double bin_s = 0.1);

// Trailing moving average over time: out[k] = mean of values[j] with t[j] in (t[k] - window, t[k]].
// t must be ascending; the first samples average over what exists so far.
std::vector<double> movingAverage(const std::vector<double>& t_s, const std::vector<double>& values,
                                  double window_s);

// The earliest t[k] such that values[j] < threshold for every j >= k (to the end of the series);
// nullopt if the last value is not below the threshold or the series is empty.
std::optional<double> convergenceTime(const std::vector<double>& t_s, const std::vector<double>& values,
                                      double threshold);

// Mean of values with t >= from_s (all of them when from_s is nullopt); nullopt if none.
std::optional<double> meanFrom(const std::vector<double>& t_s, const std::vector<double>& values,
                               std::optional<double> from_s = std::nullopt);

// ---------------------------------------------------------------------------------------------
// Formation error, Eq. 34
// ---------------------------------------------------------------------------------------------

struct FormationShape {
  int64_t utime = 0;  // µs, message time it was set
  int leader_id = 0;
  std::map<int, Eigen::Vector3d> offsets_m;  // per agent id, frame F, leader-relative
};

struct FormationError {
  double mean_err_m = 0.0;          // mean over the followers of |residual| (3-D)
  double yaw_rad = 0.0;             // best-fitting yaw of F in W (Rz(yaw) maps F into W)
  std::map<int, double> err_m;      // per follower
  std::map<int, Eigen::Vector3d> target_world_m;  // p_leader + Rz(yaw) f_i, frame W (leader too)
};

// Eq. 34 from truth: residual_i = (p_i - p_leader) - Rz(yaw) f_i for every follower of the shape
// present in positions_world_m, with the yaw of F about the leader free: the closed-form 2-D
// Procrustes fit (controller::fitFormationYaw) of the leader-anchored horizontal offsets, i.e. the
// yaw minimising the sum of the squared residuals. nullopt without the leader or any follower.
std::optional<FormationError> formationError(const std::map<int, Eigen::Vector3d>& positions_world_m,
                                             const FormationShape& shape);

// The run's mean formation error exactly as glint-eval's summary computes it (Eq. 34 per TRUTH
// sample, summed in arrival order), kept sample by sample so that glint-launch's live progress
// line shows the same number as summary.json.
class FormationErrorMean {
 public:
  // The sample's error (nullopt without the leader or any follower); the mean takes it in.
  std::optional<FormationError> add(const std::map<int, Eigen::Vector3d>& positions_world_m, const FormationShape& shape);
  std::optional<double> mean() const;
  std::optional<double> last() const { return last_; }
  std::size_t count() const { return count_; }  // TRUTH samples taken in

 private:
  double sum_m_ = 0.0;
  std::size_t count_ = 0;
  std::optional<double> last_;
};

// The shape in force at utime: the latest with shape.utime <= utime, else the first one;
// nullptr if there is none. shapes must be sorted by utime.
const FormationShape* shapeAt(const std::vector<FormationShape>& shapes, int64_t utime);

// ---------------------------------------------------------------------------------------------
// The whole run
// ---------------------------------------------------------------------------------------------

struct EvalParams {
  double bin_s = 0.1;                     // per-time means
  double moving_average_window_s = 2.0;   // convergence: the trailing moving average stays below the threshold
  double convergence_threshold_m = 0.75;  // convergence: the trailing moving average stays below the threshold
};

struct SourceReport {
  Source source = Source::kUwb;
  int num_estimates = 0;
  std::vector<TimeBin> bins;          // per-time means over the pairs
  std::vector<double> rel_err_ma_m;   // moving average of bins[k].rel_err_m
  std::optional<double> convergence_time_s;  // this source's own (after_* figures start there)
  std::optional<double> rel_err_mean_m, rel_err_after_m;              // time averages of the bins
  std::optional<double> heading_err_mean_deg, heading_err_after_deg;
  Eigen::Vector3d mae_m = Eigen::Vector3d::Zero();  // mean |err_local| per axis, frame L_i
  std::optional<Eigen::Vector3d> mae_after_m;       // same, from convergence_time_s on
  std::map<std::pair<int, int>, double> pair_mean_err_m;  // (observer, target) -> mean |err|
};

struct FormationSeries {
  std::vector<double> t_s;          // TRUTH sample times
  std::vector<double> mean_err_m;   // Eq. 34, mean over the followers
  std::vector<std::map<int, double>> err_m;  // per follower
  std::optional<FormationError> last;        // at the last evaluable TRUTH sample
};

struct RunReport {
  std::vector<EstimateError> errors;       // every evaluated estimate (all sources), by input order
  std::map<Source, SourceReport> sources;  // per source present
  Source primary = Source::kUwb;           // drives convergence: fused if present, else uwb, else the largest
  bool has_primary = false;
  std::optional<double> convergence_time_s;  // of the primary source
  FormationSeries formation;
  std::optional<double> formation_err_mean_m, formation_err_after_m;
  std::size_t formation_err_samples = 0;  // TRUTH samples in the mean
  int estimates_without_truth = 0;  // valid estimates with no truth for observer or target there
};

// Evaluates everything. estimates: valid, non-stale ones only (the caller filters); t0_utime is
// the run's time origin (the first TRUTH utime).
RunReport evaluateRun(const TruthTrack& truth, const std::vector<Estimate>& estimates,
                      const std::vector<FormationShape>& shapes, int64_t t0_utime,
                      const EvalParams& params = EvalParams{});

// ---------------------------------------------------------------------------------------------
// Reflection vs marker baseline (paper 000, Table III)
// ---------------------------------------------------------------------------------------------

// Wilcoxon signed-rank test of paired differences d_k = a_k - b_k against "median 0": zero
// differences dropped, ties given mid-ranks, the normal approximation with the tie correction
// and a continuity correction (fine for n >~ 20). p_less: one-sided, H1 "a tends to be smaller".
struct SignedRankTest {
  int n = 0;            // non-zero differences used
  int zeros = 0;        // dropped
  double w_plus = 0.0;  // rank sum of the positive differences
  double w_minus = 0.0;
  double z = 0.0;       // (w_plus - n(n+1)/4 -+ 0.5) / sigma
  double p_two_sided = 1.0;
  double p_less = 1.0;
};
SignedRankTest wilcoxonSignedRank(const std::vector<double>& differences);

// Estimates of source a paired with those of source b of the same (observer, target) nearest in
// time (within max_dt_s, each b used once): per-axis absolute errors (frame L_i) side by side.
struct PairedSources {
  Source a = Source::kReflection, b = Source::kMarkerBaseline;
  int pairs = 0;
  Eigen::Vector3d mae_a_m = Eigen::Vector3d::Zero();  // over the pairs only
  Eigen::Vector3d mae_b_m = Eigen::Vector3d::Zero();
  SignedRankTest axis[3];  // on |err_a| - |err_b| per axis
};
PairedSources compareSources(const std::vector<EstimateError>& errors, Source a, Source b, double max_dt_s = 0.075);

// Largest true observer-target distance at which `source` produced an estimate (0 if none).
double maxTrackedRange(const TruthTrack& truth, const std::vector<Estimate>& estimates, Source source);

}  // namespace glint::eval
