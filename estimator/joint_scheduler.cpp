#include "estimator/joint_scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/rotation.hpp"

namespace glint::estimator {

namespace {
// A neighbour's pose from the joint solve (solved or carried), stamped utime; origin is the caller's.
void setJointPose(const JointAgentState& st, int64_t utime, const Eigen::Matrix4d& cov, double cost, int num_ranges,
                  NeighbourPose* n) {
  n->joint = true;
  n->utime = utime;
  n->pose.valid = true;
  n->pose.p_m = st.p_m;
  n->pose.yaw_rad = std::fmod(st.yaw_rad + 2 * M_PI, 2 * M_PI);
  n->pose.cov = cov;
  n->pose.cost = cost;
  n->pose.num_ranges = num_ranges;
  n->pose.heading_margin = 0.0;  // not computed by the joint solve
}

// A restart that turns a heading by more than this has found another basin (the mirror image, a
// neighbour turned round): its heading prior goes. Smaller moves are the same basin's optimum.
constexpr double kHeadingBasinRad = 0.2;
}  // namespace

void JointScheduler::refine(const JointContext& ctx, std::vector<NeighbourPose>* out) {
  if (ctx.history.find(self_id_) == nullptr) return;
  JointProblem jp;
  selectCandidates(ctx, out, &jp);
  if (carry(ctx, &jp, out)) return;
  const int64_t window_us = static_cast<int64_t>(ctx.window_s * 1e6);
  bool cold = false;
  std::vector<JointAgentState> solution;
  for (int attempt = 0;; ++attempt) {
    ctx.window.gatherRanges(ctx.history, window_us, out, &jp);
    if (jp.ids.empty()) return;
    jp.heights.clear();
    ctx.window.gatherHeights(ctx.history, window_us, &jp);
    // A neighbour let in without a pairwise estimate (to be anchored) that found no anchors
    // leaves the solve, which is gathered again without it.
    std::vector<int> unplaced;
    solution = start(ctx, jp, out, &cold, &unplaced);
    if (unplaced.empty()) break;
    if (attempt == 2) return;
    std::vector<int> ids;
    for (int a = 0; a < static_cast<int>(jp.ids.size()); ++a) {
      if (std::find(unplaced.begin(), unplaced.end(), a + 1) == unplaced.end()) ids.push_back(jp.ids[a]);
      else (*out)[jp.out_index.at(jp.ids[a])].origin = PoseOrigin::kNoPairwiseStart;
    }
    jp.ids = ids;
  }

  // Once per check period (message time) the solution is compared with the pairwise estimates
  // and with other starting points; in between it is only warm-started.
  const int64_t period_us = std::max<int64_t>(1, static_cast<int64_t>(params_.check_period_s * 1e6));
  const bool check = jp.t_n / period_us != last_check_utime_ / period_us || last_check_utime_ < 0;
  if (check) last_check_utime_ = jp.t_n;

  JointRefinerParams rp;
  rp.range_sigma_m = range_sigma_m_;
  rp.height_sigma_m = params_.heights.sigma_m > 0 ? params_.heights.sigma_m : 1.0;
  rp.robust_k_sigma = params_.robust_k_sigma;
  rp.bias_sigma_mps = params_.bias_sigma_mps;
  rp.max_iterations = cold ? params_.cold_iterations : params_.max_iterations;
  if (restartDue(jp.t_n, check) && !cold && params_.restarts.enabled) {
    const std::vector<JointAgentState> before = solution;
    // Another basin: what the old one said of a heading it moved no longer holds.
    if (restart(ctx, jp, out, &rp, &solution))
      for (size_t a = 0; a < solution.size(); ++a)
        if (std::abs(std::remainder(solution[a].yaw_rad - before[a].yaw_rad, 2 * M_PI)) > kHeadingBasinRad)
          ctx.headings.forget(jp.ids[a]);
  }
  bool need_cov = check || cold;
  for (int id : jp.ids) need_cov = need_cov || !memory_.count(id);
  rp.covariance = need_cov;

  const JointRefiner refiner(rp);
  const JointResult res = refiner.solve(ctx.window.ranges(), jp.heights, &solution, ctx.headings.priors(jp.ids));
  ctx.window.countDownweighted(solution, rp.robust_k_sigma * rp.range_sigma_m, &ctx.counts);
  last_solve_utime_ = jp.t_n;
  last_joint_ids_.clear();
  publish(ctx, jp, refiner, res, solution, check || cold, out);
  ctx.headings.update(jp, res, solution, *out, ctx.window_s);
}

bool JointScheduler::restartDue(int64_t t_n, bool check) {
  // The restarts (other basins) at a lower rate than the checks: each is a few full solves.
  const int64_t restart_us = std::max<int64_t>(1, static_cast<int64_t>(params_.restarts.period_s * 1e6));
  if (first_solve_utime_ < 0) first_solve_utime_ = t_n;
  // Early on, a restart at every check (the first solves often start in a wrong basin).
  const bool settling = t_n - first_solve_utime_ < static_cast<int64_t>(params_.restarts.settle_s * 1e6);
  const bool restart =
      check && (settling || t_n / restart_us != last_restart_utime_ / restart_us || last_restart_utime_ < 0);
  if (restart) last_restart_utime_ = t_n;
  return restart;
}

void JointScheduler::selectCandidates(const JointContext& ctx, std::vector<NeighbourPose>* out, JointProblem* jp) {
  const AgentTrack& self_track = ctx.history.at(self_id_);
  const int64_t max_lag_us = static_cast<int64_t>(params_.max_lag_s * 1e6);
  // Candidates: fresh neighbours with velocity up to near the observer's and a starting point
  // (the last joint solution or a valid pairwise estimate).
  for (size_t k = 0; k < out->size(); ++k) {
    NeighbourPose& n = (*out)[k];
    jp->out_index[n.id] = k;
    if (n.stale) {
      n.origin = PoseOrigin::kStale;
      // A restarted estimator's resumed solution waits for the pair's first range after the restart.
      if (!(ctx.resuming && ctx.bank.lastRangeUtime(n.id) < 0)) {
        memory_.erase(n.id);
        ctx.headings.forget(n.id);
      }
      continue;
    }
    if (ctx.history.at(n.id).covered_utime < self_track.covered_utime - max_lag_us) {
      n.origin = PoseOrigin::kNeighbourVelocityLate;
      // Its last joint solution carried to the latest time its velocity covers (the pose's utime
      // says when), rather than its pairwise estimate: at forty aircraft most pairwise estimates
      // rest on a handful of ranges (bench_scale with late broadcasts: those poses were 5.2 m off,
      // 6 % of all; the swarm's mean 0.60 m).
      const auto mem = memory_.find(n.id);
      const int64_t t = ctx.history.at(n.id).covered_utime;
      Eigen::Vector3d cum_self, cum_other;
      if (mem != memory_.end() && mem->second.t_utime <= t &&
          t - mem->second.t_utime <= static_cast<int64_t>(ctx.window_s * 1e6) &&
          VelocityHistory::cumulativeAt(self_track, t, &cum_self) &&
          VelocityHistory::cumulativeAt(ctx.history.at(n.id), t, &cum_other)) {
        const Memory& jm = mem->second;
        setJointPose(carried(jm, cum_self, cum_other, t), t, jm.cov, jm.cost, jm.num_ranges, &n);
      }
      continue;
    }
    if (!memory_.count(n.id)) {
      if (ctx.resuming) {  // a restarted estimator's young pairwise estimate is no start
        n.origin = PoseOrigin::kRestartedNoJointStart;
        continue;
      }
      ctx.ensure_pairwise(k);
      // Without a pairwise estimate (the observer ranged it too seldom yet) a neighbour still joins
      // when it may be anchored on others (startUnknown): forty aircraft, 28 of a rim follower's
      // 39 neighbours had no pairwise estimate 15 s into the flight.
      if (!n.pose.valid && !anchorable(ctx, n.id)) {
        n.origin = PoseOrigin::kNoPairwiseStart;
        continue;
      }
    }
    jp->ids.push_back(n.id);
  }
}

bool JointScheduler::carry(const JointContext& ctx, JointProblem* jp, std::vector<NeighbourPose>* out) {
  const int m = static_cast<int>(jp->ids.size());
  // Not when a neighbour left the solve's set for a while (its velocity late): the others are
  // carried (with broadcasts late, the set changed at nearly every call and so forced a solve).
  if (m == 0 || last_solve_utime_ < 0 ||
      !std::includes(last_joint_ids_.begin(), last_joint_ids_.end(), jp->ids.begin(), jp->ids.end()))
    return false;
  int64_t t_n = ctx.history.at(self_id_).covered_utime;
  for (int id : jp->ids) t_n = std::min(t_n, ctx.history.at(id).covered_utime);
  const double period_s = 0.1 * std::max(1.0, static_cast<double>(m) / std::max(1, params_.neighbours_per_solve));
  const int64_t check_us = std::max<int64_t>(1, static_cast<int64_t>(params_.check_period_s * 1e6));
  // 5 ms of slack: broadcasts are 100 ms apart but not exactly.
  if (t_n - last_solve_utime_ >= static_cast<int64_t>(period_s * 1e6) - 5000 || t_n < last_solve_utime_ ||
      t_n / check_us != last_check_utime_ / check_us)
    return false;
  Eigen::Vector3d cum_self;
  if (!VelocityHistory::cumulativeAt(ctx.history.at(self_id_), t_n, &cum_self)) return false;
  std::vector<JointAgentState> states(m);
  for (int a = 0; a < m; ++a) {
    Eigen::Vector3d cum_other;
    const auto mem = memory_.find(jp->ids[a]);
    if (mem == memory_.end() || !VelocityHistory::cumulativeAt(ctx.history.at(jp->ids[a]), t_n, &cum_other))
      return false;
    states[a] = carried(mem->second, cum_self, cum_other, t_n);
  }
  for (int a = 0; a < m; ++a) {
    const Memory& jm = memory_.at(jp->ids[a]);
    NeighbourPose& n = (*out)[jp->out_index.at(jp->ids[a])];
    n.origin = PoseOrigin::kJoint;
    setJointPose(states[a], t_n, jm.cov, jm.cost, jm.num_ranges, &n);
  }
  return true;
}

std::vector<JointAgentState> JointScheduler::start(const JointContext& ctx, const JointProblem& jp,
                                                   std::vector<NeighbourPose>* out, bool* cold,
                                                   std::vector<int>* unplaced) const {
  // Starting point: the last joint solution carried to t_N (with its bias), else pairwise or
  // anchored on the others (startUnknown).
  const int64_t window_us = static_cast<int64_t>(ctx.window_s * 1e6);
  const int64_t t_n = jp.t_n;
  const int m = static_cast<int>(jp.ids.size());
  std::vector<JointAgentState> solution(m);
  std::vector<bool> known(m + 1, false);
  known[0] = true;
  *cold = false;
  for (int a = 0; a < m; ++a) {
    const auto mem = memory_.find(jp.ids[a]);
    if (mem != memory_.end() && mem->second.t_utime <= t_n && mem->second.t_utime > t_n - window_us) {
      solution[a] = carried(mem->second, jp.cum_now[0], jp.cum_now[a + 1], t_n);
      known[a + 1] = true;
    } else {
      *cold = true;
    }
  }
  unplaced->clear();
  if (*cold) *unplaced = startUnknown(ctx, jp, out, &solution, &known);
  return solution;
}

bool JointScheduler::anchorable(const JointContext& ctx, int id) const {
  if (params_.anchored_start_min_ranges <= 0) return false;
  int partners = 0;
  const int64_t from = ctx.history.at(self_id_).covered_utime - static_cast<int64_t>(ctx.window_s * 1e6);
  return ctx.window.rangesWith(id, from, &partners) >= params_.anchored_start_min_ranges && partners >= 2;
}

std::vector<int> JointScheduler::startUnknown(const JointContext& ctx, const JointProblem& jp,
                                              std::vector<NeighbourPose>* out, std::vector<JointAgentState>* solution,
                                              std::vector<bool>* known) const {
  // A large swarm's schedule ranges most of an observer's pairs at a fraction of a hertz (forty
  // aircraft: 34 of 39 neighbours at ~0.13 Hz, a handful of ranges in the window), so their
  // pairwise estimates are guesses; started from them the solve settled in wrong basins (forty
  // aircraft, the followers' two-hop neighbours 3.6 m and 47° off after 20 s, the leader's
  // own estimates of the same aircraft 0.17 m: docs/estimator-tuning.md). Those neighbours are
  // ranged often with their formation neighbours and the leader: placed against the agents
  // already started, they start near the right basin.
  const int m = static_cast<int>(jp.ids.size());
  const std::vector<JointRange>& ranges = ctx.window.ranges();
  // Ranges per pair of agents in the working set, (m + 1)².
  std::vector<int> pair_count((m + 1) * (m + 1), 0);
  for (const auto& r : ranges) {
    if (r.a == r.b) continue;
    ++pair_count[r.a * (m + 1) + r.b];
    ++pair_count[r.b * (m + 1) + r.a];
  }
  const auto own = [&](int i) { return pair_count[i]; };  // with the observer (index 0)
  const auto pairwiseValid = [&](int i) {
    const size_t k = jp.out_index.at(jp.ids[i - 1]);
    ctx.ensure_pairwise(k);
    return (*out)[k].pose.valid;
  };
  const auto setPairwise = [&](int i) {
    (*solution)[i - 1] = pairwiseAtTn(ctx, jp, i - 1, out);
    (*known)[i] = true;
  };
  std::vector<int> unplaced;
  if (params_.anchored_start_min_ranges <= 0) {  // off: every one from its pairwise estimate
    for (int i = 1; i <= m; ++i)
      if (!(*known)[i]) setPairwise(i);
    return unplaced;
  }
  for (int i = 1; i <= m; ++i)
    if (!(*known)[i] && own(i) >= params_.fallback.min_own_ranges && pairwiseValid(i)) setPairwise(i);
  // Each neighbour's height relative to the observer at t_N: its newest height pair.
  std::vector<double> z(m + 1, std::numeric_limits<double>::quiet_NaN()), z_weight(m + 1, -1.0);
  for (const auto& h : jp.heights)
    if (h.weight > z_weight[h.a]) {
      z_weight[h.a] = h.weight;
      z[h.a] = h.dz_m + h.disp_a_z_m - h.disp_0_z_m;
    }
  AnchoredStartParams ap;
  ap.range_sigma_m = range_sigma_m_;
  ap.robust_k_sigma = params_.robust_k_sigma;
  ap.min_ranges = params_.anchored_start_min_ranges;
  std::vector<bool> tried(m + 1, false);
  for (;;) {
    // The unknown neighbour best supported by the known agents (at least two of them).
    int best = -1, best_support = 0;
    for (int i = 1; i <= m; ++i) {
      if ((*known)[i] || tried[i]) continue;
      int support = 0, anchors = 0;
      for (int k = 0; k <= m; ++k) {
        const int c = (*known)[k] ? pair_count[i * (m + 1) + k] : 0;
        support += c;
        anchors += c > 0;
      }
      // Anchored only where it has clearly more to go on than the pairwise estimate.
      if (anchors >= 2 && support >= ap.min_ranges && support >= 2 * own(i) && support > best_support) {
        best = i;
        best_support = support;
      }
    }
    if (best < 0) {
      // None: the unknown neighbour the observer ranged most starts pairwise (if it has an
      // estimate), and may anchor others.
      int most = -1;
      for (int i = 1; i <= m; ++i)
        if (!(*known)[i] && (most < 0 || own(i) > own(most)) && pairwiseValid(i)) most = i;
      if (most < 0) break;
      setPairwise(most);
      std::fill(tried.begin(), tried.end(), false);  // a new anchor: the failed ones may succeed now
      continue;
    }
    tried[best] = true;
    JointAgentState st;
    const double z_m = std::isfinite(z[best]) ? z[best] : pairwiseValid(best) ? pairwiseAtTn(ctx, jp, best - 1, out).p_m.z() : 0.0;
    if (anchoredStart(ranges, *solution, *known, best, z_m, ap, &st)) {
      (*solution)[best - 1] = st;
      (*known)[best] = true;
    }
  }
  for (int i = 1; i <= m; ++i)
    if (!(*known)[i]) unplaced.push_back(i);
  return unplaced;
}

bool JointScheduler::restart(const JointContext& ctx, const JointProblem& jp, std::vector<NeighbourPose>* out,
                             JointRefinerParams* rp, std::vector<JointAgentState>* solution) const {
  // Basin check: with little motion the cost has other minima (a mirrored swarm, a neighbour
  // turned round). Solve from the pairwise estimates and from the mirror image of the current
  // solution on a thinned set of ranges and move there if its cost is clearly lower.
  const std::vector<JointRange>& ranges = ctx.window.ranges();
  const int m = static_cast<int>(jp.ids.size());
  std::vector<JointRange> thin;
  for (size_t k = 0; k < ranges.size(); k += static_cast<size_t>(std::max(1, params_.restarts.thinning)))
    thin.push_back(ranges[k]);
  JointRefinerParams tp = *rp;
  tp.max_iterations = params_.restarts.iterations;
  const JointRefiner thin_refiner(tp);
  std::vector<std::vector<JointAgentState>> starts;
  // From the pairwise estimates (the seldom-ranged neighbours anchored on the others: startUnknown).
  std::vector<JointAgentState> pw(m), mirror = *solution;
  std::vector<bool> known(m + 1, false);
  known[0] = true;
  for (int i : startUnknown(ctx, jp, out, &pw, &known)) pw[i - 1] = (*solution)[i - 1];  // none: as it is
  for (int a = 0; a < m; ++a) {
    mirror[a].p_m.y() = -mirror[a].p_m.y();
    mirror[a].yaw_rad = -mirror[a].yaw_rad;
    mirror[a].bias_mps.y() = -mirror[a].bias_mps.y();
  }
  starts.push_back(pw);
  starts.push_back(mirror);
  // The current solution gets the same treatment on the thinned set: a fair comparison.
  std::vector<JointAgentState> current = *solution;
  const double current_cost = thin_refiner.solve(thin, jp.heights, &current).cost;
  double best_cost = current_cost - params_.restarts.margin;
  bool moved = false;
  for (auto& s : starts) {
    const double c = thin_refiner.solve(thin, jp.heights, &s).cost;
    if (c < best_cost) {
      best_cost = c;
      *solution = s;
      rp->max_iterations = params_.cold_iterations;
      moved = true;
    }
  }
  return moved;
}

void JointScheduler::publish(const JointContext& ctx, const JointProblem& jp, const JointRefiner& refiner,
                             const JointResult& res, const std::vector<JointAgentState>& solution, bool compare,
                             std::vector<NeighbourPose>* out) {
  const int m = static_cast<int>(jp.ids.size());
  // The observer's own ranges per neighbour (what the pairwise estimate saw).
  std::vector<std::vector<JointRange>> own(m + 1);
  for (const auto& r : ctx.window.ranges()) {
    if (r.a == 0) own[r.b].push_back(r);
    else if (r.b == 0) own[r.a].push_back(r);
  }
  for (int a = 0; a < m; ++a) {
    const int id = jp.ids[a];
    NeighbourPose& n = (*out)[jp.out_index.at(id)];
    const std::vector<JointRange>& ranges = own[a + 1];
    const double cost_joint = refiner.observerPairCost(ranges, solution, a + 1);
    if (compare && static_cast<int>(ranges.size()) >= params_.fallback.min_own_ranges) {
      std::vector<JointAgentState> pw = solution;
      pw[a] = pairwiseAtTn(ctx, jp, a, out);
      const double cost_pairwise = n.pose.valid ? refiner.observerPairCost(ranges, pw, a + 1)
                                                : std::numeric_limits<double>::infinity();
      if (cost_joint > params_.fallback.cost_ratio * cost_pairwise + params_.fallback.cost_slack) {
        n.origin = PoseOrigin::kJointCostWorse;
        // The next solve starts this neighbour from its pairwise estimate and the others from
        // their solution (dropping its memory would make the next solve cold for the whole swarm).
        memory_[id] = Memory{pw[a].p_m, pw[a].yaw_rad, Eigen::Vector2d::Zero(), jp.t_n, jp.cum_now[0],
                             jp.cum_now[a + 1], n.pose.cov, cost_pairwise, jp.counts[a + 1]};
        continue;
      }
    }
    // The covariance is computed at checks and for new neighbours (sparse solves of H⁻¹'s
    // columns), kept in between: the information changes slowly.
    const auto old_mem = memory_.find(id);
    const Eigen::Matrix4d cov = !res.cov.empty()           ? res.cov[a]
                                : old_mem != memory_.end() ? old_mem->second.cov
                                                           : Eigen::Matrix4d::Identity();
    memory_[id] = Memory{solution[a].p_m, solution[a].yaw_rad, solution[a].bias_mps, jp.t_n,
                         jp.cum_now[0],   jp.cum_now[a + 1],   cov,                  cost_joint, jp.counts[a + 1]};
    // A warm-started solve runs a few iterations per call and so tracks the optimum over calls:
    // only a large last step means it is still far from it.
    if (!res.converged && res.last_step > params_.tracking_step) {
      n.origin = PoseOrigin::kJointNotConverged;
      continue;
    }
    last_joint_ids_.push_back(id);
    n.origin = PoseOrigin::kJoint;
    setJointPose(solution[a], jp.t_n, cov, cost_joint, jp.counts[a + 1], &n);
  }
}

JointAgentState JointScheduler::pairwiseAtTn(const JointContext& ctx, const JointProblem& jp, int a,
                                             std::vector<NeighbourPose>* out) const {
  // The pairwise estimate of a neighbour carried from its latest range to t_N by both odometries.
  const int id = jp.ids[a];
  NeighbourPose& n = (*out)[jp.out_index.at(id)];
  ctx.ensure_pairwise(jp.out_index.at(id));
  JointAgentState st;
  st.p_m = n.pose.p_m;
  st.yaw_rad = n.pose.yaw_rad;
  Eigen::Vector3d cum_self_then, cum_then;
  const int64_t t_pw = ctx.bank.lastRangeUtime(id);
  if (VelocityHistory::cumulativeAt(ctx.history.at(self_id_), t_pw, &cum_self_then) &&
      VelocityHistory::cumulativeAt(ctx.history.at(id), t_pw, &cum_then))
    st.p_m += geometry::rotZ(n.pose.yaw_rad, jp.cum_now[a + 1] - cum_then) - (jp.cum_now[0] - cum_self_then);
  return st;
}

JointAgentState JointScheduler::carried(const Memory& jm, const Eigen::Vector3d& cum_self_now,
                                        const Eigen::Vector3d& cum_other_now, int64_t t_n) {
  JointAgentState st;
  const Eigen::Vector3d bias(jm.bias_mps.x(), jm.bias_mps.y(), 0.0);
  const Eigen::Vector3d d = cum_other_now - jm.cum_other_m - bias * ((t_n - jm.t_utime) * 1e-6);
  st.p_m = jm.p_m + geometry::rotZ(jm.yaw_rad, d) - (cum_self_now - jm.cum_self_m);
  st.yaw_rad = jm.yaw_rad;
  st.bias_mps = jm.bias_mps;
  return st;
}

}  // namespace glint::estimator
