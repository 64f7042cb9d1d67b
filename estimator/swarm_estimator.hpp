// One observer's view of the swarm from UWB and odometry: a pairwise relative pose estimator per
// neighbour, fed from the agents' state broadcasts (velocity, height, yaw, ranges). No LCM: the
// glint-estimator process and the offline replay both drive this class.
//
// Timing: each broadcast carries the mean velocity over the period that ends at its utime, so a
// range taken at t can only be integrated once both ends' broadcasts cover t. Ranges wait in a
// queue until then, which keeps the result independent of message arrival order across agents.
//
// Joint refinement (params.joint, on by default): the pairwise estimates only use the observer's
// own ranges. Every broadcast also carries the ranges between neighbours (j–k), so estimates()
// refines all neighbours together from every range in a sliding window and the heights
// (JointRefiner: positions, headings and relative odometry biases, Cauchy loss), initialised from
// the pairwise estimates and warm-started from its last solution. Once a second (message time) it
// is checked: restarted from the pairwise estimates and from its mirror image (the lowest cost
// wins: with little motion there are other minima) and compared with the pairwise estimate on the
// observer's own ranges (much worse → that neighbour falls back to pairwise, NeighbourPose::source
// says why). The pairwise solve itself only runs when its result is needed. This matters most
// when the swarm holds still and the pairwise heading is barely observable.
#pragma once

#include <Eigen/Core>

#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "estimator/joint_refiner.hpp"
#include "estimator/pose_estimator.hpp"
#include "estimator/robust_ranges.hpp"

namespace glint::estimator {

struct RangeSample {
  int64_t utime = 0;  // µs
  int id_a = 0, id_b = 0;
  double range_m = 0.0;
  int tag_a = -1, tag_b = -1;  // antenna at each end (AgentStateSample::tags); -1: the body origin
};

// What one agent broadcasts (agent_state_t without LCM). Frame L_id.
struct AgentStateSample {
  int64_t utime = 0;                                 // µs, end of the period the velocity covers
  int id = 0;
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();  // mean velocity over the period, L_id
  double height_m = 0.0;
  double yaw_rad = 0.0;
  double yaw_rate_radps = 0.0;
  std::vector<RangeSample> ranges;                   // ranges this agent took part in
  std::map<int, Eigen::Vector3d> tags_m;             // its antennas: tag id → lever arm, body frame (m)
};

// Where a neighbour's pose came from: the joint refinement, or why the pairwise estimate stands.
enum class PoseOrigin {
  kJoint,
  kPairwise,                   // joint on, not (yet) solved for this neighbour
  kJointOff,
  kStale,
  kNeighbourVelocityLate,
  kRestartedNoJointStart,      // a restarted estimator before its first joint solve
  kNoPairwiseStart,            // the joint solve has no pairwise estimate to start from
  kTooFewRanges,
  kJointCostWorse,             // the joint solution fits the own ranges worse than the pairwise one
  kJointNotConverged,
  kRestartedPairwiseNotTrusted,  // a restarted estimator's young pairwise estimate
};
// One name per origin, for logs, status details and tests ("joint", "too few ranges", ...).
const char* toString(PoseOrigin origin);

struct NeighbourPose {
  int id = 0;
  PoseEstimate pose;     // j relative to the observer, in L_observer; joint: at t_N, the latest time
                         // all agents in the solve have velocity for (≤ joint_max_lag_s old)
  bool stale = false;    // no fresh range or broadcast within the stale timeout
  double age_s = 0.0;    // message time since the newest range with this neighbour
  bool joint = false;    // pose from the joint refinement; false: the pairwise estimate
  int64_t utime = -1;    // µs, message time the pose refers to (joint: t_N); -1: the time asked for
  PoseOrigin origin = PoseOrigin::kPairwise;
};

// What a restarted estimator resumes from (estimator/checkpoint.hpp stores it; what is kept and
// why: swarm_estimator_warm.cpp): the joint refinement's window — every agent's broadcast
// velocity history and the swarm's ranges — and its last solution per neighbour. Frames: p_m in
// L_self; the bias and each track's velocities in the agent's own frame.
struct WarmNeighbour {
  int id = 0;
  int64_t utime = 0;                                   // µs, the time p_m refers to (t_N of its solve)
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();       // L_self
  double yaw_rad = 0.0;                                // heading of L_other in L_self
  Eigen::Vector2d bias_mps = Eigen::Vector2d::Zero();  // odometry bias relative to the observer's, L_other
  // Its heading prior (SwarmEstimatorParams::joint_heading_prior): heading of L_other in L_self,
  // information (rad⁻², 0: none) and the time of its last update (µs).
  double heading_prior_yaw_rad = 0.0, heading_prior_info_per_rad2 = 0.0;
  int64_t heading_prior_utime = 0;
};
struct WarmSegment {
  int64_t start_utime = 0, end_utime = 0;              // µs, the period (start, end] the velocity covers
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();   // mean velocity, L_id
  double height_m = 0.0;
};
struct WarmTrack {
  int id = 0;
  std::vector<WarmSegment> segments;  // contiguous, in time order
};
struct WarmRange {
  int64_t utime = 0;
  int id_lo = 0, id_hi = 0;  // id_lo < id_hi
  int tag_lo = -1, tag_hi = -1;  // the antenna at each end (-1: the body origin)
  double range_m = 0.0;
};
struct WarmState {
  int self_id = 0;
  int64_t utime = -1;  // µs, latest message time the estimator had heard
  std::vector<WarmNeighbour> neighbours;
  std::vector<WarmTrack> tracks;
  std::vector<WarmRange> ranges;  // in (utime, lo, hi) order
};

struct SwarmEstimatorParams {
  std::string kind = "aml";      // "aml" | "ekf"
  PairwiseParams pairwise;
  double stale_after_s = 2.0;    // message time without ranges / broadcasts → stale
  bool use_heights = true;       // pin Δz from both heights (poor vertical motion)
  // Antennas off the body origin (estimator/lever_arm.hpp): each range is taken between the two
  // tags it names, placed by the broadcast lever arms and headings. false: every antenna is
  // assumed at its body origin (the switch that shows what ignoring the offsets costs).
  bool lever_arms = true;
  // Joint refinement over the whole swarm's ranges (see the file comment).
  bool joint = true;
  // Ranges and heights older than this (before t_N) are dropped. What the window says of each
  // heading is kept when its data leave it (joint_heading_prior), so the window only has to be
  // as long as one constant odometry bias per neighbour fits: the bias wanders (a Gauss–Markov
  // process of 30 s in the simulator), and a longer window traded that misfit for heading. Three
  // recorded five-aircraft formation-converge runs (seeds 7, 3, 11), heading after convergence
  // with the prior: 20 s: 8.3/4.3/4.3°, 18 s: 10.0/3.7/4.9°, 15 s: 7.1/3.3/3.9°, 12 s: 5.5/3.2/3.9°,
  // 10 s: 8.2/5.2/3.8° (±1.5° between neighbouring values: one weakly observed leader heading).
  // Not shorter: a restarted estimator bridges the broadcasts it missed by a guess of the
  // odometry, which weighs more in a short window (test_warm_start at 12 s: back 5.4 s after
  // the kill, 1.2 s at 15 s).
  double joint_window_s = 15.0;
  // ... times (neighbours heard / this) when more: a large swarm ranges each pair seldom (the
  // radio's budget is shared by ~N²/2 pairs), and once its take-off and gathering left a 20 s
  // window a twenty-aircraft swarm lost its observability (a recorded run: relative error 0.3 m
  // at 16-28 s, 1.0 m at 36 s; with 40 s, 0.3-0.4 m throughout). Five aircraft do better with 20 s
  // (odometry drift over a longer window: 0.355 m against 0.318 m after convergence). With the
  // heading prior and a 15 s base (28.5 s for twenty), see docs/scale.md. ≤ 0: fixed.
  double joint_window_neighbours = 10.0;
  double joint_tau_s = 30.0;          // forgetting weight exp(−(t_N − t)/τ); ≤ 0: pairwise.tau_s
                                      // (the bias unknowns let it be longer than the pairwise τ)
  double joint_robust_k_sigma = 3.0;  // Cauchy scale in range σ (pairwise.range_sigma_m)
  double joint_height_sigma_m = 0.05; // noise of h_j − h_i; ≤ 0 ignores the heights
  // Forgetting of the heights (s; ≤ 0: the ranges' joint_tau_s). A height is measured, not
  // integrated: the vertical odometry has a bias the model has no unknown for, so the latest
  // heights must weigh most, or the window fits a drifting relative height (docs/fusion.md: the
  // measurements behind 2 s).
  double joint_height_tau_s = 2.0;
  // Heading memory beyond the window: a hovering swarm's headings are observed mostly while it
  // moves (take-off, gathering), and that information left a sliding window for good; the
  // estimates then wandered by 20-30° (the odometry biases absorb most of a hover's motion).
  // At every check each neighbour's prior ψ̄ ~ N(ψ̄, 1/I) takes in the share of the window's
  // heading information that leaves it (weight at the window's edge over the sum of the
  // weights, times the elapsed time), at the current solution; it fades like the ranges
  // (exp(−Δt/τ)) and by a random walk for the odometry's heading drift; the solve adds
  // ½·I·(ψ − ψ̄)². Reset when a restart moves the solution to another basin, on a fallback to
  // pairwise and when the neighbour is forgotten or stale.
  bool joint_heading_prior = true;
  double joint_heading_drift_rad_per_sqrt_s = 0.003;  // √(rad²/s): 1° in 30 s
  double joint_bias_sigma_mps = 0.02; // prior of each neighbour's odometry bias relative to the
                                      // observer's (x, y unknowns); ≤ 0: no bias unknowns
  int joint_max_iterations = 4;       // per estimates() call when warm-started (it tracks over calls)
  // Solves per second bounded as the swarm grows: with more than this many neighbours in the
  // solve, it runs every (neighbours / this) × 100 ms of message time (and at every check); in
  // between the last solution is carried to t_N by the odometries (its CPU per second stays flat
  // in the swarm's size). 2: five aircraft solve every 200 ms, twenty at the checks. Against 4 on
  // a recorded five-aircraft formation-converge log: CPU 4.2 s against 6.0 s, convergence 4.3 s
  // against 4.7 s, relative error after it 0.318 m against 0.313 m, heading 12.2° against 12.0°.
  int joint_neighbours_per_solve = 2;
  int joint_cold_iterations = 30;     // when (re)initialised from the pairwise estimates
  double joint_tracking_step = 0.02;  // not converged (→ pairwise) if the last step exceeds this (m, rad)
  int joint_min_ranges = 40;          // ranges involving a neighbour in the window, else pairwise
  // The working set of one solve, bounded whatever the swarm's size: every observer–neighbour
  // pair, at most joint_max_pair_ranges_own ranges each; neighbour–neighbour pairs with at least
  // joint_min_pair_ranges in the window (fewer carry little and would make the normal equations
  // dense), all of them while the total stays within joint_max_ranges, else at most
  // joint_max_pair_ranges each, fewer if the total would still pass it. A 250 ranges/s radio
  // gives about 5 000 in the window, but both ends report each exchange, and with clocks apart
  // (the faults scenario's 25-50 ms offsets) the two reports do not deduplicate: about 9 000 for
  // five aircraft. Thinning those cost the formation 10 s after a leader's silence.
  // A pair over its cap is thinned to every k-th range by a fixed hash of each range, k a power
  // of two that changes only when the pair's count leaves [cap / 2.5, 1.25 cap] (thinningStride):
  // a range stays in or out from call to call, and when k changes the kept sets are nested. The
  // kept ranges weigh k more. (A stride recomputed from the sliding count at every call swapped
  // the kept set several times a second: the warm-started solve chased a moving optimum.)
  int joint_max_pair_ranges_own = 600;
  int joint_max_pair_ranges = 150;
  int joint_min_pair_ranges = 8;
  int joint_max_ranges = 12000;
  int joint_max_heights = 200;        // height pairs per neighbour in a solve (thinned the same way)
  double joint_max_lag_s = 0.5;       // neighbour's velocity must cover t_N − this, else pairwise
  // Fallback when the joint solution fits the observer–j ranges much worse than the pairwise one:
  // cost_joint > ratio·cost_pairwise + slack (σ-normalised robust costs).
  double joint_fallback_cost_ratio = 1.5;
  double joint_fallback_cost_slack = 10.0;
  // The fallback is judged only for a neighbour the observer ranged this often in the window: a
  // pairwise estimate from a handful of ranges fits them better than any joint solution does.
  int joint_fallback_min_own_ranges = 30;
  double joint_check_period_s = 1.0;  // message time between checks against pairwise / restarts
  bool joint_restarts = true;         // at each check, also solve from the pairwise estimates and
                                      // the mirror image; keep the lowest cost
  double joint_restart_period_s = 5.0;  // message time between restarts (at a check)
  // For the first joint_restart_settle_s of message time after the first joint solve, a restart
  // at every check: the swarm has barely moved, the basins are close, and the first solves pick
  // a wrong one often (at 5 s only, the five-aircraft swarm converged 1.2 s later than with 1 s).
  double joint_restart_settle_s = 10.0;
  int joint_restart_thinning = 8;     // the restarts use every n-th range (time budget)
  int joint_restart_iterations = 15;
  double joint_restart_margin = 2.0;  // σ-normalised cost a restart must gain to be taken
};

class SwarmEstimator {
 public:
  SwarmEstimator(int self_id, SwarmEstimatorParams params);

  // Adds one broadcast (own or a neighbour's). Returns the reasons of anything refused
  // (empty: all accepted). The pairwise estimators take ranges from the observer's own broadcasts
  // only; the joint refinement keeps every agent's, deduplicated by (utime, pair) since both ends
  // report each range.
  std::vector<std::string> addAgentState(const AgentStateSample& state);

  // Estimates of every neighbour heard so far, at message time now_utime.
  std::vector<NeighbourPose> estimates(int64_t now_utime);

  int selfId() const { return self_id_; }
  // How many ranges were refused or down-weighted as outliers (NLOS), since the start.
  const RobustRangeCounts& robustCounts() const { return robust_counts_; }
  int64_t latestUtime() const { return latest_utime_; }
  // Velocity segments held over all tracks (their history is bounded: 60 s or the joint window's, see
  // pairwiseHistoryUs()).
  size_t velocitySegmentsHeld() const {
    size_t n = 0;
    for (const auto& [id, t] : tracks_) n += t.segments.size();
    return n;
  }
  // Forgets neighbour id (its clock jumped: what was kept of it is on the old time): its
  // broadcasts, its pairwise estimator and queued ranges, its joint memory and every range of
  // it in the joint window. Nothing of any other neighbour changes; the next broadcast of id
  // starts it afresh. Not for the observer itself (its clock is everyone's reference).
  void forgetAgent(int id);

  // Warm restart (swarm_estimator_warm.cpp). warmState: what is worth resuming from now (nothing
  // without the joint refinement: the pairwise estimators restart cold). warmStart, on a fresh
  // estimator before its first broadcast: the joint window and solutions come back as they were;
  // the broadcasts missed while the process was down are bridged as any late broadcast is (the
  // first one after the gap holds its velocity over it). false and *why when refused (another
  // aircraft's, or not fresh).
  WarmState warmState() const;
  bool warmStart(const WarmState& state, std::string* why = nullptr);
  int warmStartsApplied() const { return warm_applied_; }
  // A restarted estimator (with or without a usable checkpoint): for the first trust_after_s of
  // message time its pairwise estimates, which rest on the few ranges heard since the restart,
  // are published valid = false ("restarted: pairwise not yet trusted") and are no starting
  // point for the joint refinement, so only a neighbour resumed from the checkpoint is published
  // valid meanwhile. Without it (a process's first start) nothing changes.
  void markRestarted(double trust_after_s = 10.0);
  bool resuming() const { return resume_trust_us_ > 0; }

 private:
  struct Segment {
    int64_t start_utime, end_utime;
    Eigen::Vector3d vel_mps;
    double height_m;
    Eigen::Vector3d cum_start_m;  // displacement from the first broadcast's start to start_utime, own frame
    double yaw_start_rad = 0.0, yaw_end_rad = 0.0;  // body heading in the own frame at both ends
  };
  struct AgentTrack {
    std::deque<Segment> segments;
    int64_t covered_utime = -1;  // velocity known up to here
    std::map<int, Eigen::Vector3d> tags_m;  // the latest broadcast's antennas
    bool bridge_gap = false;     // restored from a checkpoint: the next broadcast follows a gap
  };
  struct Pair {
    std::unique_ptr<PairwiseEstimator> estimator;
    int64_t last_range_utime = -1;    // latest range fed to the estimator
    int64_t newest_range_utime = -1;  // latest range seen (queued or used)
    std::deque<RangeSample> queue;    // ranges waiting for both ends' velocity, by utime
    // Lever arms (own frames) of the antennas of the latest range fed: the pairwise estimator
    // tracks the antenna-to-antenna vector, moved to the bodies when it is read.
    Eigen::Vector3d lever_self_m = Eigen::Vector3d::Zero(), lever_other_m = Eigen::Vector3d::Zero();
  };

  // Mean velocity of agent id over (from, to], from its piecewise-constant broadcasts.
  bool meanVelocity(const AgentTrack& track, int64_t from_utime, int64_t to_utime, Eigen::Vector3d* vel_mps,
                    double* height_m) const;
  // Cumulative own-frame displacement of the track at t (within its segments); false outside.
  static bool cumulativeAt(const AgentTrack& track, int64_t utime, Eigen::Vector3d* cum_m);
  // Where antenna tag of the track sits relative to its body origin at utime, own frame (zero
  // without lever arms, for -1 or an unknown tag).
  Eigen::Vector3d leverAt(const AgentTrack& track, int64_t utime, int tag) const;
  void processQueue(std::vector<std::string>* reasons);
  Pair& pair(int neighbour_id);
  // Runs the joint refinement on top of the pairwise poses in *out (same order as pairs_).
  // ensure_pairwise(k) fills (*out)[k].pose from the pairwise estimator (run only when needed).
  void refineJointly(const std::function<void(size_t)>& ensure_pairwise, std::vector<NeighbourPose>* out);

  // One joint solve: its neighbours, t_N, everyone's displacement at t_N, the heights (the
  // ranges go to joint_scratch_).
  struct JointProblem {
    std::vector<int> ids;             // the neighbours in the solve, ascending (index a + 1)
    std::map<int, size_t> out_index;  // neighbour id -> index in the estimates
    int64_t t_n = 0;
    std::vector<Eigen::Vector3d> cum_now;  // cumulative displacement at t_N by index, 0 = observer
    std::vector<int> counts;               // ranges per index
    std::vector<JointHeight> heights;
  };
  // The steps of refineJointly, in order.
  void selectJointCandidates(const std::function<void(size_t)>& ensure_pairwise, std::vector<NeighbourPose>* out,
                             JointProblem* jp);
  void gatherJointRanges(std::vector<NeighbourPose>* out, JointProblem* jp);
  void gatherJointHeights(JointProblem* jp);
  std::vector<JointAgentState> jointStart(const JointProblem& jp, const std::function<void(size_t)>& ensure_pairwise,
                                          std::vector<NeighbourPose>* out, bool* cold) const;
  bool restartJoint(const JointProblem& jp, const std::function<void(size_t)>& ensure_pairwise,
                    std::vector<NeighbourPose>* out, JointRefinerParams* rp,
                    std::vector<JointAgentState>* solution) const;
  // The heading prior of each neighbour of the solve (joint_heading_prior), and its update.
  std::vector<JointHeadingPrior> headingPriors(const JointProblem& jp) const;
  void updateHeadingPriors(const JointProblem& jp, const JointResult& res, const std::vector<JointAgentState>& solution,
                           const std::vector<NeighbourPose>& out);
  void publishJoint(const JointProblem& jp, const JointRefiner& refiner, const JointResult& res,
                    const std::vector<JointAgentState>& solution, bool compare,
                    const std::function<void(size_t)>& ensure_pairwise, std::vector<NeighbourPose>* out);
  // The pairwise estimate of neighbour index a carried to t_N.
  JointAgentState pairwiseAtTn(const JointProblem& jp, int a, const std::function<void(size_t)>& ensure_pairwise,
                               std::vector<NeighbourPose>* out) const;
  // The joint window (s): joint_window_s, longer for a large swarm (joint_window_neighbours). It
  // counts the neighbours heard within the stale timeout: a dead one's track stays until it is
  // forgotten, and would keep a shrunk swarm's window (and CPU) long.
  double jointWindowS() const {
    const auto self = tracks_.find(self_id_);
    const int64_t fresh_from = (self != tracks_.end() ? self->second.covered_utime : latest_utime_) -
                               static_cast<int64_t>(params_.stale_after_s * 1e6);
    int fresh = 0;
    for (const auto& [id, track] : tracks_) fresh += id != self_id_ && track.covered_utime >= fresh_from;
    const double neighbours = static_cast<double>(fresh);
    const double per = params_.joint_window_neighbours;
    return params_.joint_window_s * (per > 0 ? std::max(1.0, neighbours / per) : 1.0);
  }
  // The longest gap between two ranges of a pair over which its pairwise estimator integrates
  // the odometry (µs): 60 s, or the joint window's history when longer; after a longer gap the
  // pair restarts.
  int64_t pairwiseHistoryUs() const {
    const double joint_keep_s = params_.joint ? jointWindowS() + params_.stale_after_s + 1.0 : 0.0;
    return static_cast<int64_t>(std::max(60.0, joint_keep_s) * 1e6);
  }
  double jointTau() const { return params_.joint_tau_s > 0 ? params_.joint_tau_s : params_.pairwise.tau_s; }

  // The ranges of any two agents, per pair (lower id, higher id), by utime, deduplicated by utime.
  using PairKey = std::pair<int, int>;
  struct JointRangeRecord {
    int64_t utime;
    double range_m;
    int tag_lo = -1, tag_hi = -1;  // the antenna at each end (-1: the body origin)
    bool have_cum = false;                                        // cumulative ends known
    Eigen::Vector3d cum_lo_m = Eigen::Vector3d::Zero(), cum_hi_m = Eigen::Vector3d::Zero();
    bool counted = false, downweighted = false;  // in robust_counts_ already
  };
  void storeJointRange(const RangeSample& r);
  // The thinning stride (a power of two) of a set of `count` samples held to about `cap`; the
  // stride last used for that set (in *stride, 0 when none) is kept while count / stride stays
  // within [cap / 2.5, 1.25 cap].
  static int thinningStride(int count, int cap, int* stride);
  // Appends the window's ranges of one pair (agent indices a, b) to joint_scratch_, thinned to cap.
  void appendPairRanges(const PairKey& key, std::deque<JointRangeRecord>& q, size_t first, size_t last, int a,
                        int b, int cap, const JointProblem& jp, int64_t t_n);
  struct JointMemory {  // last joint solution of a neighbour, for the warm start
    Eigen::Vector3d p_m;    // L_self at t_utime
    double yaw_rad;
    Eigen::Vector2d bias_mps;  // odometry bias relative to the observer's, L_other
    int64_t t_utime;
    Eigen::Vector3d cum_self_m, cum_other_m;  // cumulative displacements at t_utime
    Eigen::Matrix4d cov;                      // (x, y, z, yaw) from the last solve that computed it
    double cost = 0.0;                        // observer–neighbour cost at the solve
    int num_ranges = 0;
  };
  // The memory's state carried to t_N by both odometries (and the bias).
  static JointAgentState carried(const JointMemory& jm, const Eigen::Vector3d& cum_self_now,
                                 const Eigen::Vector3d& cum_other_now, int64_t t_n);
  // Between solves: publishes the last solution carried to the current t_N; false when a solve is
  // due (period passed, a check due, the neighbour set changed).
  bool carryJoint(JointProblem* jp, std::vector<NeighbourPose>* out);

  int self_id_;
  SwarmEstimatorParams params_;
  std::map<int, AgentTrack> tracks_;
  std::map<int, Pair> pairs_;
  std::map<PairKey, std::deque<JointRangeRecord>> pair_ranges_;  // ordered: sums do not depend on arrival order
  std::map<int, int64_t> newest_range_utime_;  // per agent: its newest range with anyone (heard)
  std::map<PairKey, int> range_stride_;  // thinning stride last used per pair (thinningStride)
  std::map<int, int> height_stride_;     // the same for each neighbour's heights
  std::map<int, JointMemory> joint_memory_;
  struct HeadingMemory {  // the heading information that left the joint window (L_id in L_self)
    JointHeadingPrior prior;
    int64_t utime = -1;   // t_N of its last update
  };
  std::map<int, HeadingMemory> heading_memory_;
  int64_t last_check_utime_ = -1;  // t_N of the latest check against pairwise / other starts
  int64_t last_restart_utime_ = -1;  // t_N of the latest restart from other starting points
  int64_t first_solve_utime_ = -1;   // t_N of the first joint solve (restarts settle from there)
  int64_t last_solve_utime_ = -1;    // t_N of the latest joint solve
  std::vector<int> last_joint_ids_;  // the neighbours it published as joint
  std::vector<JointRange> joint_scratch_;  // the ranges of one solve
  std::vector<JointRangeRecord*> joint_scratch_records_;  // their records (valid during one solve)
  RobustRangeCounts robust_counts_;
  void countDownweighted(const std::vector<JointAgentState>& solution, double scale_m);
  int64_t latest_utime_ = -1;
  int64_t next_joint_prune_utime_ = std::numeric_limits<int64_t>::min();  // processQueue
  void gateWhileResuming(std::vector<NeighbourPose>* out);
  // The broadcasts missed while a restarted estimator was down: the velocity ramps linearly from
  // the last restored one to the first new one (a held velocity would shift every range before
  // the gap by the error of that guess).
  void bridgeGap(AgentTrack& track, const AgentStateSample& state);
  int64_t resume_trust_us_ = 0, resume_start_utime_ = -1;
  int warm_applied_ = 0;
};

}  // namespace glint::estimator
