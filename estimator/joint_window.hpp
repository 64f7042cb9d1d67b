// The joint refinement's window: every range between any two agents (deduplicated: both ends
// report each one), kept per pair in time order, and what one solve gathers from it — the
// ranges of its candidates within the window, thinned to the working-set budget with stable
// strides, and the heights of each neighbour's broadcasts. No LCM.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "estimator/joint_refiner.hpp"
#include "estimator/robust_ranges.hpp"
#include "estimator/swarm_estimator_params.hpp"
#include "estimator/swarm_types.hpp"
#include "estimator/velocity_history.hpp"

namespace glint::estimator {

// One joint solve: its neighbours, t_N, everyone's displacement at t_N, the heights (the ranges
// stay in the window's working set).
struct JointProblem {
  std::vector<int> ids;             // the neighbours in the solve, ascending (index a + 1)
  std::map<int, size_t> out_index;  // neighbour id -> index in the estimates
  int64_t t_n = 0;
  std::vector<Eigen::Vector3d> cum_now;  // cumulative displacement at t_N by index, 0 = observer
  std::vector<int> counts;               // ranges per index
  std::vector<JointHeight> heights;
};

class JointWindow {
 public:
  using PairKey = std::pair<int, int>;  // (lower id, higher id)
  struct RangeRecord {
    int64_t utime;
    double range_m;
    int tag_lo = -1, tag_hi = -1;  // the antenna at each end (-1: the body origin)
    bool have_cum = false;         // cumulative ends known
    Eigen::Vector3d cum_lo_m = Eigen::Vector3d::Zero(), cum_hi_m = Eigen::Vector3d::Zero();
    bool counted = false, downweighted = false;  // in the robust counts already
  };

  // tau_s: the ranges' forgetting time; min_ranges: ranges a neighbour needs in a solve.
  JointWindow(int self_id, const JointParams& params, double tau_s);

  // Keeps one range (per time and pair of antennas; of two copies that disagree, the smaller).
  void store(const RangeSample& r);
  // Drops the ranges older than latest_utime − keep_us, at most once per 100 ms of message time
  // (a walk over every pair of the swarm).
  void prune(int64_t latest_utime, int64_t keep_us);
  // Every range of agent id.
  void forget(int id);
  bool empty() const { return pair_ranges_.empty(); }
  const std::map<PairKey, std::deque<RangeRecord>>& pairRanges() const { return pair_ranges_; }
  // Ranges of agent id since from_utime, and with how many agents (in *partners).
  int rangesWith(int id, int64_t from_utime, int* partners) const;

  // The window's ranges among jp's candidates into the working set; t_N, cum_now and counts of
  // jp. Neighbours with fewer than min_ranges drop out of jp->ids (origin kTooFewRanges in *out).
  void gatherRanges(const VelocityHistory& history, int64_t window_us, std::vector<NeighbourPose>* out,
                    JointProblem* jp);
  // The heights at each neighbour broadcast of the window into jp->heights.
  void gatherHeights(const VelocityHistory& history, int64_t window_us, JointProblem* jp);
  // The working set of the last gatherRanges.
  const std::vector<JointRange>& ranges() const { return scratch_; }
  // Counts the working set's ranges once each, and those whose residual at the solution exceeds
  // scale_m as down-weighted.
  void countDownweighted(const std::vector<JointAgentState>& solution, double scale_m, RobustRangeCounts* counts);

  // The thinning stride (a power of two) of a set of `count` samples held to about `cap`; the
  // stride last used for that set (in *stride, 0 when none) is kept while count / stride stays
  // within [cap / 2.5, 1.25 cap].
  static int thinningStride(int count, int cap, int* stride);

 private:
  // Appends the window's ranges of one pair (agent indices a, b) to the working set, thinned to cap.
  void appendPairRanges(const VelocityHistory& history, const PairKey& key, std::deque<RangeRecord>& q, size_t first,
                        size_t last, int a, int b, int cap, const JointProblem& jp, int64_t t_n);

  int self_id_;
  JointBudgetParams budget_;
  JointHeightParams heights_;
  int min_ranges_;
  double tau_s_;
  std::map<PairKey, std::deque<RangeRecord>> pair_ranges_;  // ordered: sums do not depend on arrival order
  std::map<PairKey, int> range_stride_;  // thinning stride last used per pair (thinningStride)
  std::map<int, int> height_stride_;     // the same for each neighbour's heights
  int64_t next_prune_utime_ = std::numeric_limits<int64_t>::min();
  std::vector<JointRange> scratch_;            // the ranges of one solve (reused: no reallocation at 10 Hz)
  std::vector<RangeRecord*> scratch_records_;  // their records (valid during one solve)
};

}  // namespace glint::estimator
