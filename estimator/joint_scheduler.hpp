// When and how the joint refinement runs, and what it publishes. Per estimates() call: picks
// the neighbours that can join the solve; between solves carries the last solution to t_N by
// the odometries; otherwise solves, warm-started from the last solution (cold from the pairwise
// estimates), at each check (once per check period of message time) also from the pairwise
// estimates and the mirror image (restarts), and compares each neighbour with its pairwise
// estimate on the observer's own ranges (much worse → that neighbour falls back to pairwise,
// NeighbourPose::origin says why). Holds the last joint solution per neighbour. No LCM.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "estimator/heading_prior_book.hpp"
#include "estimator/joint_refiner.hpp"
#include "estimator/joint_window.hpp"
#include "estimator/pairwise_bank.hpp"
#include "estimator/robust_ranges.hpp"
#include "estimator/swarm_estimator_params.hpp"
#include "estimator/swarm_types.hpp"
#include "estimator/velocity_history.hpp"

namespace glint::estimator {

// What one refinement works on: the estimator's other pieces at this call.
struct JointContext {
  const VelocityHistory& history;
  const PairwiseBank& bank;
  JointWindow& window;
  HeadingPriorBook& headings;
  RobustRangeCounts& counts;
  double window_s;  // the joint window at this call (s)
  bool resuming;    // a restarted estimator whose pairwise estimates are not trusted yet
  // Fills estimate k's pose from its pairwise estimator (run only when needed).
  const std::function<void(size_t)>& ensure_pairwise;
};

class JointScheduler {
 public:
  struct Memory {  // last joint solution of a neighbour, for the warm start
    Eigen::Vector3d p_m;    // L_self at t_utime
    double yaw_rad;
    Eigen::Vector2d bias_mps;  // odometry bias relative to the observer's, L_other
    int64_t t_utime;
    Eigen::Vector3d cum_self_m, cum_other_m;  // cumulative displacements at t_utime
    Eigen::Matrix4d cov;                      // (x, y, z, yaw) from the last solve that computed it
    double cost = 0.0;                        // observer–neighbour cost at the solve
    int num_ranges = 0;
  };

  // range_sigma_m: the ranges' noise (the pairwise estimators').
  JointScheduler(int self_id, const JointParams& params, double range_sigma_m)
      : self_id_(self_id), params_(params), range_sigma_m_(range_sigma_m) {}

  // The joint refinement on top of the pairwise poses in *out (same order as the pairs).
  void refine(const JointContext& ctx, std::vector<NeighbourPose>* out);

  const std::map<int, Memory>& memory() const { return memory_; }
  void restore(int id, const Memory& memory) { memory_[id] = memory; }
  void forget(int id) { memory_.erase(id); }

  // The memory's state carried to t_N by both odometries (and the bias).
  static JointAgentState carried(const Memory& jm, const Eigen::Vector3d& cum_self_now,
                                 const Eigen::Vector3d& cum_other_now, int64_t t_n);

 private:
  // The steps of refine, in order.
  void selectCandidates(const JointContext& ctx, std::vector<NeighbourPose>* out, JointProblem* jp);
  // Between solves: publishes the last solution carried to the current t_N; false when a solve is
  // due (period passed, a check due, the neighbour set changed).
  bool carry(const JointContext& ctx, JointProblem* jp, std::vector<NeighbourPose>* out);
  // *unplaced: the neighbours (index a + 1) with neither a memory, a pairwise estimate nor an
  // anchored start (they leave the solve).
  std::vector<JointAgentState> start(const JointContext& ctx, const JointProblem& jp, std::vector<NeighbourPose>* out,
                                     bool* cold, std::vector<int>* unplaced) const;
  bool restart(const JointContext& ctx, const JointProblem& jp, std::vector<NeighbourPose>* out,
               JointRefinerParams* rp, std::vector<JointAgentState>* solution) const;
  void publish(const JointContext& ctx, const JointProblem& jp, const JointRefiner& refiner, const JointResult& res,
               const std::vector<JointAgentState>& solution, bool compare, std::vector<NeighbourPose>* out);
  // Starts the neighbours not known yet (known[a + 1] false; known[0], the observer, true): from
  // the pairwise estimate when the observer ranged them often enough, else anchored on the agents
  // started before them (anchoredStart), the best-supported first; the pairwise estimate when
  // neither holds; the ones left without a start (no valid pairwise estimate) are returned.
  std::vector<int> startUnknown(const JointContext& ctx, const JointProblem& jp, std::vector<NeighbourPose>* out,
                    std::vector<JointAgentState>* solution, std::vector<bool>* known) const;
  // Neighbour id may join the solve without a pairwise estimate: it has anchored_start_min_ranges
  // ranges in the window, with two or more agents.
  bool anchorable(const JointContext& ctx, int id) const;
  // The pairwise estimate of neighbour index a carried to t_N.
  JointAgentState pairwiseAtTn(const JointContext& ctx, const JointProblem& jp, int a,
                               std::vector<NeighbourPose>* out) const;
  // Each neighbour's restarts (other basins) at a lower rate than the checks.
  bool restartDue(int64_t t_n, bool check);

  int self_id_;
  JointParams params_;
  double range_sigma_m_;
  std::map<int, Memory> memory_;
  int64_t last_check_utime_ = -1;    // t_N of the latest check against pairwise / other starts
  int64_t last_restart_utime_ = -1;  // t_N of the latest restart from other starting points
  int64_t first_solve_utime_ = -1;   // t_N of the first joint solve (restarts settle from there)
  int64_t last_solve_utime_ = -1;    // t_N of the latest joint solve
  std::vector<int> last_joint_ids_;  // the neighbours it published as joint
};

}  // namespace glint::estimator
