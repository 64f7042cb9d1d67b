#include "estimator/heading_prior_book.hpp"

#include <algorithm>
#include <cmath>

namespace glint::estimator {

std::vector<JointHeadingPrior> HeadingPriorBook::priors(const std::vector<int>& ids) const {
  std::vector<JointHeadingPrior> priors(ids.size());
  if (!params_.enabled) return priors;
  for (size_t a = 0; a < ids.size(); ++a) {
    const auto it = entries_.find(ids[a]);
    if (it != entries_.end()) priors[a] = it->second.prior;
  }
  return priors;
}

void HeadingPriorBook::update(const JointProblem& jp, const JointResult& res, const std::vector<JointAgentState>& solution,
                              const std::vector<NeighbourPose>& out, double window_s) {
  if (!params_.enabled || res.cov.empty()) return;
  const double tau_s = tau_s_;
  // The share of the window's information that leaves it per second: the weight at its edge over
  // the sum of the weights.
  const double edge_weight = std::exp(-window_s / tau_s);
  const double leave_per_s = edge_weight / (tau_s * (1.0 - edge_weight));
  const double q = params_.drift_rad_per_sqrt_s * params_.drift_rad_per_sqrt_s;
  for (size_t a = 0; a < jp.ids.size(); ++a) {
    const int id = jp.ids[a];
    const NeighbourPose& n = out[jp.out_index.at(id)];
    // A fallback to pairwise replaced the neighbour's solution: what the old one said of its
    // heading goes. A solve that has not converged yet (a large last step) keeps the prior as it
    // was: a window whose ranges turn inconsistent for a few seconds must not lose every heading
    // at once (the solution then jumps to another basin).
    if (!n.joint) {
      if (n.origin != PoseOrigin::kJointNotConverged) entries_.erase(id);
      continue;
    }
    Entry& hm = entries_[id];
    if (hm.utime < 0 || jp.t_n <= hm.utime) {
      if (hm.utime < 0) hm = Entry{JointHeadingPrior{solution[a].yaw_rad, 0.0}, jp.t_n};
      continue;
    }
    const double dt_s = (jp.t_n - hm.utime) * 1e-6;
    hm.utime = jp.t_n;
    const double var = res.cov[a](3, 3);
    if (!(var > 0) || !std::isfinite(var)) continue;
    const double post_info = 1.0 / var, data_info = std::max(0.0, post_info - hm.prior.info_per_rad2);
    double info = hm.prior.info_per_rad2 * std::exp(-dt_s / tau_s);
    if (info > 0) info = 1.0 / (1.0 / info + q * dt_s);
    const double share = std::min(1.0, dt_s * leave_per_s);
    const double total = info + share * data_info;
    // Taken in at the solution, not at the data's own optimum ((I_p + J)·ψ_post − I_p·ψ̄ over J),
    // which did no better (docs/estimator-tuning.md).
    const double pull = std::remainder(solution[a].yaw_rad - hm.prior.yaw_rad, 2 * M_PI);
    if (total > 0) hm.prior.yaw_rad += share * data_info * pull / total;
    hm.prior.info_per_rad2 = total;
  }
}

}  // namespace glint::estimator
