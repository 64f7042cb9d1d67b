// Joint refinement of one observer's view of the whole swarm: every range between any two agents
// (observer–neighbour and neighbour–neighbour) and every pair of heights in a window, solved
// together by Levenberg–Marquardt with a robust (Cauchy) loss. No LCM, no storage: the caller
// (SwarmEstimator) builds the problem from the broadcasts.
//
// Model, all at the latest time t_N: agent 0 is the observer (p = 0, ψ = 0, frame L_0); agent a ≥ 1
// has unknown position p_a (L_0) and heading ψ_a (L_a in L_0). With D_a(t) = ∫_t^{t_N} v_a in L_a,
//   p_a(t) = p_a − R_z(ψ_a)·(D_a(t) − b_a·(t_N − t)),
// b_a an unknown constant odometry bias (x, y, L_a) of a relative to the observer's, whose own is
// the gauge (a common velocity of all agents changes no range), with a zero-mean prior σ_b.
//   range residual     ‖p_a(t_k) − p_b(t_k)‖ − d_k                         (σ_d, Cauchy)
//   height residual    (h_a − h_0)(t) − (p_a(t) − p_0(t))_z                  (σ_h, quadratic)
//   heading prior      ψ_a − ψ̄_a                                            (optional, per neighbour)
// Each residual carries a forgetting weight exp(−(t_N − t)/τ).
#pragma once

#include <Eigen/Dense>

#include <vector>

namespace glint::estimator {

struct JointRange {
  int a = 0, b = 0;                               // agent indices (0 = observer)
  double range_m = 0.0;
  double weight = 1.0;                            // forgetting weight
  double dt_s = 0.0;                              // t_N − t_k
  Eigen::Vector3d disp_a_m = Eigen::Vector3d::Zero();  // D_a(t_k): a's displacement t_k → t_N, L_a
  Eigen::Vector3d disp_b_m = Eigen::Vector3d::Zero();  // same for b, L_b
};

struct JointHeight {
  int a = 1;                                      // neighbour index (≥ 1)
  double dz_m = 0.0;                              // h_a(t) − h_0(t)
  double weight = 1.0;
  double disp_a_z_m = 0.0, disp_0_z_m = 0.0;      // z of D_a(t), D_0(t)
};

struct JointRefinerParams {
  double range_sigma_m = 0.10;
  double height_sigma_m = 0.05;
  double robust_k_sigma = 3.0;    // Cauchy scale c = k·σ_d (NLOS outliers are +0.5..3 m)
  double bias_sigma_mps = 0.02;   // prior of each neighbour's relative odometry bias; ≤ 0: no bias unknowns
  int max_iterations = 5;
  // Levenberg–Marquardt damping at the first iteration (× the diagonal), small: a hovering
  // swarm's headings and odometry biases lie along a long narrow valley of the cost, and with
  // heavier damping the few warm-started iterations per call crawl along it without reaching the
  // optimum (figures: docs/estimator-tuning.md).
  double initial_damping = 1e-5;
  double converged_step = 1e-3;   // max |Δx| (m, rad) of the last accepted step, or
  double converged_cost_decrease = 1e-6;  // its cost decrease relative to the cost
  bool covariance = true;         // compute JointResult::cov (one sparse solve per unknown kept)
};

struct JointAgentState {
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();  // L_0, at t_N
  double yaw_rad = 0.0;                           // L_a in L_0
  Eigen::Vector2d bias_mps = Eigen::Vector2d::Zero();  // odometry bias relative to the observer's, L_a
};

// What earlier windows said of a neighbour's heading (ψ_a ~ N(yaw_rad, 1/info_per_rad2)); info 0: none.
struct JointHeadingPrior {
  double yaw_rad = 0.0;
  double info_per_rad2 = 0.0;
};

struct JointResult {
  bool converged = false;
  int iterations = 0;
  double last_step = 0.0;                         // max |Δx| of the last accepted step (m, rad)
  double cost = 0.0;                              // robust cost at the solution (σ-normalised)
  std::vector<Eigen::Matrix4d> cov;               // per neighbour (x, y, z, yaw), index a−1; empty
                                                  // when not asked for (params.covariance)
};

// A starting point for one neighbour (agent index `agent` ≥ 1) that the solve knows nothing good
// of, from its ranges with agents whose state is known (known[b], index 0 = the observer, whose
// state is the origin): at each heading of a grid the position that fits those ranges (the
// neighbour's displacement to t_N turned by the heading, its bias taken as 0; the known agents
// where their states put them at each range's time), robust least squares in x, y with z = z_m;
// the heading of the lowest cost. A large swarm's schedule ranges most pairs seldom, so most of an
// observer's neighbours have a pairwise estimate from a handful of ranges; they are ranged often
// with others (the leader, their formation neighbours), whose states the solve knows. false when
// the ranges with known agents are fewer than min_ranges or involve fewer than two of them (one
// anchor is the pairwise problem again).
struct AnchoredStartParams {
  double range_sigma_m = 0.10;
  double robust_k_sigma = 3.0;
  int min_ranges = 10;
  int heading_grid = 36;  // headings on the full circle (10°), then halved steps around the best
  int iterations = 4;     // Gauss–Newton steps in (x, y) per heading
  int max_rows = 80;      // ranges used at most (every k-th)
};
bool anchoredStart(const std::vector<JointRange>& ranges, const std::vector<JointAgentState>& states,
                   const std::vector<bool>& known, int agent, double z_m, const AnchoredStartParams& params,
                   JointAgentState* start, double* cost = nullptr);

class JointRefiner {
 public:
  explicit JointRefiner(JointRefinerParams params) : params_(params) {}

  // Refines states[0..M−1] (neighbours 1..M) in place from the given initial values.
  // priors: none, or one per neighbour (index a − 1).
  JointResult solve(const std::vector<JointRange>& ranges, const std::vector<JointHeight>& heights,
                    std::vector<JointAgentState>* states,
                    const std::vector<JointHeadingPrior>& priors = {}) const;

  // Robust cost (σ-normalised) of the ranges between the observer and neighbour `with` only, at
  // states: compares a joint solution with the pairwise one on the data the pairwise one saw.
  double observerPairCost(const std::vector<JointRange>& ranges, const std::vector<JointAgentState>& states,
                          int with) const;

 private:
  JointRefinerParams params_;
};

}  // namespace glint::estimator
