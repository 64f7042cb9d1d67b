// SwarmEstimator's parameters, in groups: the pairwise estimators', the staleness and antennas
// shared by all, and the joint refinement's (its window, heights, heading priors, working-set
// budget, fallback and restarts). Plain data.
#pragma once

#include "estimator/pose_estimator.hpp"

namespace glint::estimator {

// The joint refinement's parameter groups (see the file comment; figures behind the defaults:
// docs/estimator-tuning.md).
// Heights h_j − h_i as measurements of Δz.
struct JointHeightParams {
  double sigma_m = 0.05;  // noise of h_j − h_i; ≤ 0 ignores the heights
  // Forgetting of the heights (s; ≤ 0: the ranges' tau_s). A height is measured, not
  // integrated: the vertical odometry has a bias the model has no unknown for, so the latest
  // heights must weigh most, or the window fits a drifting relative height (docs/fusion.md: the
  // measurements behind 2 s).
  double tau_s = 2.0;
};
// Heading memory beyond the window: a hovering swarm's headings are observed mostly while it
// moves (take-off, gathering), and that information left a sliding window for good (the
// odometry biases absorb most of a hover's motion). At every check each neighbour's prior
// ψ̄ ~ N(ψ̄, 1/I) takes in the share of the window's heading information that leaves it (weight
// at the window's edge over the sum of the weights, times the elapsed time), at the current
// solution; it fades like the ranges (exp(−Δt/τ)) and by a random walk for the odometry's
// heading drift; the solve adds ½·I·(ψ − ψ̄)². Reset when a restart moves the solution to another
// basin, on a fallback to pairwise and when the neighbour is forgotten or stale.
struct HeadingPriorParams {
  bool enabled = true;
  double drift_rad_per_sqrt_s = 0.003;  // √(rad²/s): 1° in 30 s
};
// The working set of one solve, bounded whatever the swarm's size: every observer–neighbour
// pair, at most max_pair_ranges_own ranges each; neighbour–neighbour pairs with at least
// min_pair_ranges in the window (fewer carry little and would make the normal equations dense),
// all of them while the total stays within max_ranges, else at most max_pair_ranges each, fewer
// if the total would still pass it. Both ends report each exchange, and with clocks apart the two
// reports do not deduplicate, so a five-aircraft window holds about twice the radio's rate; the
// caps are set high enough not to thin a small swarm, which costs accuracy after a silence.
// A pair over its cap is thinned to every k-th range by a fixed hash of each range, k a power
// of two that changes only when the pair's count leaves [cap / 2.5, 1.25 cap] (thinningStride):
// a range stays in or out from call to call, and when k changes the kept sets are nested. The
// kept ranges weigh k more. (A stride recomputed from the sliding count at every call swaps the
// kept set several times a second, and the warm-started solve chases a moving optimum.)
struct JointBudgetParams {
  int max_pair_ranges_own = 600;
  int max_pair_ranges = 150;
  int min_pair_ranges = 8;
  int max_ranges = 12000;
  int max_heights = 200;  // height pairs per neighbour in a solve (thinned the same way)
};
// Fallback when the joint solution fits the observer–j ranges much worse than the pairwise one:
// cost_joint > cost_ratio·cost_pairwise + cost_slack (σ-normalised robust costs).
struct JointFallbackParams {
  double cost_ratio = 1.5;
  double cost_slack = 10.0;
  // Judged only for a neighbour the observer ranged this often in the window: a pairwise
  // estimate from a handful of ranges fits them better than any joint solution does.
  int min_own_ranges = 30;
};
// At each check, also a solve from the pairwise estimates and from the mirror image; the lowest
// cost is kept.
struct JointRestartParams {
  bool enabled = true;
  double period_s = 5.0;  // message time between restarts (at a check)
  // For the first settle_s of message time after the first joint solve, a restart at every
  // check: the swarm has barely moved, the basins are close, and the first solves pick a wrong
  // one often.
  double settle_s = 10.0;
  int thinning = 8;  // the restarts use every n-th range (time budget)
  int iterations = 15;
  double margin = 2.0;  // σ-normalised cost a restart must gain to be taken
};
// Joint refinement over the whole swarm's ranges.
struct JointParams {
  bool enabled = true;
  // Ranges and heights older than this (before t_N) are dropped. What the window says of each
  // heading is kept when its data leave it (heading_prior), so the window only has to be as long
  // as one constant odometry bias per neighbour fits: the bias wanders, and a longer window
  // trades that misfit for heading. Not shorter: a restarted estimator bridges the broadcasts it
  // missed by a guess of the odometry, which weighs more in a short window.
  double window_s = 15.0;
  // ... times (neighbours heard / this) when more: a large swarm ranges each pair seldom (the
  // radio's budget is shared by ~N²/2 pairs), and once its take-off and gathering left a fixed
  // window a large swarm loses its observability; a small one does better with a short window
  // (odometry drift over a longer one). docs/scale.md. ≤ 0: fixed.
  double window_neighbours = 10.0;
  double tau_s = 30.0;          // forgetting weight exp(−(t_N − t)/τ); ≤ 0: pairwise.tau_s
                                // (the bias unknowns let it be longer than the pairwise τ)
  double robust_k_sigma = 3.0;  // Cauchy scale in range σ (pairwise.range_sigma_m)
  double bias_sigma_mps = 0.02; // prior of each neighbour's odometry bias relative to the
                                // observer's (x, y unknowns); ≤ 0: no bias unknowns
  int max_iterations = 4;       // per estimates() call when warm-started (it tracks over calls)
  // Solves per second bounded as the swarm grows: with more than this many neighbours in the
  // solve, it runs every (neighbours / this) × 100 ms of message time (and at every check); in
  // between the last solution is carried to t_N by the odometries (its CPU per second stays flat
  // in the swarm's size). 2: five aircraft solve every 200 ms, twenty at the checks.
  int neighbours_per_solve = 2;
  int cold_iterations = 30;     // when (re)initialised from the pairwise estimates
  double tracking_step = 0.02;  // not converged (→ pairwise) if the last step exceeds this (m, rad)
  int min_ranges = 40;          // ranges involving a neighbour in the window, else pairwise
  // A neighbour started cold whose pairwise estimate rests on fewer than fallback.min_own_ranges
  // of the observer's ranges is started from its ranges with the agents already started when it
  // has at least this many with two or more of them, and twice its own (JointScheduler::startUnknown).
  // ≤ 0: every neighbour from its pairwise estimate (the switch that shows what it is for).
  int anchored_start_min_ranges = 10;
  double max_lag_s = 0.5;       // neighbour's velocity must cover t_N − this, else pairwise
  double check_period_s = 1.0;  // message time between checks against pairwise / restarts
  JointHeightParams heights;
  HeadingPriorParams heading_prior;
  JointBudgetParams budget;
  JointFallbackParams fallback;
  JointRestartParams restarts;
};

struct SwarmEstimatorParams {
  EstimatorKind kind = EstimatorKind::kAml;
  PairwiseParams pairwise;
  double stale_after_s = 2.0;    // message time without ranges / broadcasts → stale
  bool use_heights = true;       // pin Δz from both heights (poor vertical motion)
  // Antennas off the body origin (estimator/lever_arm.hpp): each range is taken between the two
  // tags it names, placed by the broadcast lever arms and headings. false: every antenna is
  // assumed at its body origin (the switch that shows what ignoring the offsets costs).
  bool lever_arms = true;
  JointParams joint;
  // The forgetting time of the joint ranges (joint.tau_s, else the pairwise one).
  double jointTauS() const { return joint.tau_s > 0 ? joint.tau_s : pairwise.tau_s; }
};

}  // namespace glint::estimator
