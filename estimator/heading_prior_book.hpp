// What the joint window said of each neighbour's heading once its data left the window
// (JointParams::heading_prior): a prior N(ψ̄, 1/I) per neighbour that the solve adds, updated at
// every solve with the share of the window's information that leaves it, fading with the
// forgetting time and the odometry's heading drift. No LCM.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "estimator/joint_refiner.hpp"
#include "estimator/joint_window.hpp"
#include "estimator/swarm_estimator_params.hpp"
#include "estimator/swarm_types.hpp"

namespace glint::estimator {

class HeadingPriorBook {
 public:
  struct Entry {  // the heading information that left the joint window (L_id in L_self)
    JointHeadingPrior prior;
    int64_t utime = -1;  // t_N of its last update
  };

  // tau_s: the ranges' forgetting time.
  HeadingPriorBook(HeadingPriorParams params, double tau_s) : params_(params), tau_s_(tau_s) {}

  // The prior of each neighbour of the solve (none when off or not known).
  std::vector<JointHeadingPrior> priors(const std::vector<int>& ids) const;
  // After a solve over a window of window_s: a neighbour published joint takes in what leaves
  // the window at its solution; one that fell back to pairwise loses its prior (unless its solve
  // has not converged yet: the prior stays as it was).
  void update(const JointProblem& jp, const JointResult& res, const std::vector<JointAgentState>& solution,
              const std::vector<NeighbourPose>& out, double window_s);
  void forget(int id) { entries_.erase(id); }
  const std::map<int, Entry>& entries() const { return entries_; }
  void restore(int id, const Entry& entry) { entries_[id] = entry; }

 private:
  HeadingPriorParams params_;
  double tau_s_;
  std::map<int, Entry> entries_;
};

}  // namespace glint::estimator
