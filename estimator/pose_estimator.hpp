// glint (BSD-3-Clause): pairwise range-only relative pose estimation between agents i and j.
//
// Conventions (glint-pose contract): p is j relative to i in i's gravity-aligned odometry frame at the
// time of the latest step; yaw ∈ [0, 2π) is the heading of j's frame in i's frame, so v_j expressed in
// i's frame is R_z(yaw)·v_j, and p_k = p_{k−1} + (R_z(yaw) v_j − v_i)·Δt.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <string>

#include "estimator/pose_recursion.hpp"
#include "estimator/range_qcqp.hpp"

namespace glint::estimator {

struct RangeStep {            // one range between i and j
  double t_s = 0.0;           // time of the range (s), strictly increasing
  Eigen::Vector3d v_i_mps = Eigen::Vector3d::Zero();  // i's velocity in i's odometry frame, held over (t_prev, t]
  Eigen::Vector3d v_j_mps = Eigen::Vector3d::Zero();  // j's velocity in j's own frame, same interval
  double range_m = 0.0;
  std::optional<double> z_i_m, z_j_m;                      // heights, if known (same vertical datum)
  std::optional<double> yaw_rate_i_radps, yaw_rate_j_radps;  // rates of the frames v is given in (EKF)
};

struct PoseEstimate {
  bool valid = false;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();  // j rel. to i in i's frame
  double yaw_rad = 0.0;                           // heading of j's frame in i's frame, [0, 2π)
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity();  // of (x, y, z, yaw), m² and rad²
  double cost = 0.0;            // objective at the optimum (m², forgetting-weighted squared residuals)
  double heading_margin = 0.0;  // cost gap to the best local minimum in another heading basin (m²)
  int num_ranges = 0;           // ranges used so far (gated outliers excluded)
};

struct PairwiseParams {
  double tau_s = 15.0;               // forgetting time constant, α = exp(−Δt/τ)
  double range_sigma_m = 0.10;       // range noise (covariance scale, outlier gate)
  double velocity_sigma_mps = 0.05;  // velocity noise (outlier gate, EKF process noise)
  double height_sigma_m = 0.10;      // noise of z_j − z_i; ≤ 0 ignores the heights
  int heading_grid = 72;             // headings on the full circle searched before refinement (5°)
  bool refine_heading = true;        // refine below the grid to the continuous optimum
  // Heading tracking (AML): once a full search has found the heading, estimate() refines it
  // locally from the last one (successive parabolic interpolation, a few inner solves) and runs
  // the full search again only when the track looks lost — the local minimum walked farther
  // than heading_track_max_rad, or the cost per range grew by more than
  // heading_lost_margin_fraction of the last full search's margin to the next basin — and at a
  // low fixed rate of message time (faster while that margin is small: an ambiguous heading).
  bool heading_track = true;
  double heading_full_period_s = 5.0;
  double heading_ambiguous_period_s = 1.0;
  double heading_ambiguous_margin_m2 = 0.01;  // margin per range below this: ambiguous
  double heading_track_step_rad = 0.01;       // probe step of the local search (0.6°)
  double heading_track_max_rad = 0.25;
  double heading_lost_margin_fraction = 0.5;
  double heading_cov_period_s = 0.5;  // tracking: the covariance's Hessian refreshed this often
  // Outlier gate, heading-free: |d_k − d_last| ≤ Σ(|v_i| + |v_j|)Δt + gate·√2·σ_d (triangle inequality).
  double outlier_gate_sigma = 3.0;   // ≤ 0 disables
  int outlier_max_consecutive = 3;   // accept after this many gated in a row (re-anchor)
  // EKF baseline only.
  std::optional<Eigen::Vector3d> ekf_initial_p_m;  // default (d₀, 0, Δz or 0)
  std::optional<double> ekf_initial_yaw_rad;       // default 0
  double ekf_initial_sigma_p_m = 3.0;
  double ekf_initial_sigma_yaw_rad = 1.8;
  double ekf_yaw_random_walk_rad_per_sqrt_s = 0.005;
  double ekf_gate_sigma = 4.0;                     // innovation gate; ≤ 0 disables
};

class PairwiseEstimator {
 public:
  virtual ~PairwiseEstimator() = default;
  // false = rejected (d ≤ 0, NaN/inf, non-increasing time), state unchanged, *reject_reason says why.
  // true with a non-empty *reject_reason: the odometry was used but the range was gated as an outlier.
  virtual bool update(const RangeStep& s, std::string* reject_reason) = 0;
  virtual PoseEstimate estimate() = 0;  // may be costly (full heading solve for AML)
};

// The pairwise estimator's kind: the paper's recursive approximate ML (001) or the range-only EKF
// baseline.
enum class EstimatorKind { kAml, kEkf };
// "aml" | "ekf": the command-line value, and the name in logs and status details.
const char* toString(EstimatorKind kind);
// The kind named by toString's value; nullopt for any other.
std::optional<EstimatorKind> parseEstimatorKind(const std::string& name);

std::unique_ptr<PairwiseEstimator> makePairwiseEstimator(EstimatorKind kind, const PairwiseParams& params);

// Shared input check of both estimators: empty string when usable.
std::string checkRangeStep(const RangeStep& s, std::optional<double> t_last_s);

// The paper's estimator. The heading dependence is kept in closed form: every entry of Q(ψ), c(ψ), e(ψ) is
// a trigonometric polynomial of degree ≤ 2 in ψ (u is affine in (cos ψ, sin ψ) and rotation invariance
// caps the products, docs/math.md), so the exact recursion is run at 5 equispaced headings only and any
// other heading is interpolated exactly. One update costs 5 heading recursions whatever the grid.
class AmlPoseEstimator final : public PairwiseEstimator {
 public:
  static constexpr int kSamples = 5;
  explicit AmlPoseEstimator(const PairwiseParams& params = {});
  bool update(const RangeStep& s, std::string* reject_reason) override;
  PoseEstimate estimate() override;

  // Q, c, e of the latest step at heading yaw_rad, from the closed form.
  HeadingObjective objectiveAt(double yaw_rad) const;
  // Inner minimum over (p, w) at one heading (p at the latest range's time).
  RangeQcqpSolution solveAt(double yaw_rad) const;
  // Minimum cost at each of n equispaced headings (for plots and tests).
  std::vector<double> costProfile(int n) const;
  int numRanges() const { return num_ranges_; }
  int fullSolves() const { return full_solves_; }  // full heading searches so far
  int numGated() const { return num_gated_; }
  double latestRange() const { return d_prev_m_; }

 private:
  struct Fourier {  // X(ψ) = X0 + X1c cosψ + X1s sinψ + X2c cos2ψ + X2s sin2ψ
    HeadingObjective h[kSamples];
  };
  void buildFourier() const;
  HeadingObjective evalFourier(double yaw_rad) const;
  double costAt(double yaw_rad) const;  // inner minimum at one heading, inf when it fails
  // The full search over the circle (grid, margin, golden-section refinement); false: no minimum.
  bool fullSearch(double* yaw_rad, double* margin_m2);
  // The local refinement from the tracked heading; false: the track is lost.
  bool trackHeading(double* yaw_rad);
  PoseEstimate finishEstimate(double yaw_rad, double margin_m2);
  // Covariance of (p at the latest range, ψ): 2σ²(∇²F)⁻¹ at the optimum (see estimate()).
  Eigen::Matrix4d headingCovariance(const RangeQcqpSolution& sol, double yaw_rad) const;

  PairwiseParams params_;
  HeadingObjective samples_[kSamples];  // exact recursion at ψ_m = 2πm/5
  mutable Fourier fourier_;
  mutable bool fourier_valid_ = false;
  bool started_ = false;
  double t_last_s_ = 0.0;     // latest accepted update
  double t_step_s_ = 0.0;     // latest range used in the recursion
  double d_prev_m_ = 0.0;
  Eigen::Vector3d disp_i_m_ = Eigen::Vector3d::Zero();  // odometry since t_step, i's frame
  Eigen::Vector3d disp_j_m_ = Eigen::Vector3d::Zero();  // same, j's frame
  double disp_bound_m_ = 0.0;  // Σ(|v_i| + |v_j|)Δt since t_step
  double weight_sum_ = 0.0;    // Σ forgetting weights of the ranges used
  int num_ranges_ = 0;
  int num_gated_ = 0;
  int consecutive_gated_ = 0;
  // Heading track: the last heading, and the last full search's time, cost and margin per range.
  bool track_valid_ = false;
  double track_yaw_rad_ = 0.0;
  double t_full_s_ = 0.0;
  double full_cost_per_w_ = 0.0, full_margin_per_w_ = 0.0;
  int full_solves_ = 0;
  bool cov_valid_ = false;
  double t_cov_s_ = 0.0;
  Eigen::Matrix4d cov_core_ = Eigen::Matrix4d::Identity();
};

}  // namespace glint::estimator
