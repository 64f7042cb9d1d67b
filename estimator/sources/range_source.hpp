// The range source: the observer's own UWB ranges with each neighbour, taken from its own
// broadcasts, summarised as their median over a sliding window (the fusion's range term: the
// median is robust to the NLOS outliers a single range may carry). Gate: non-finite and
// non-positive ranges are dropped. Timeout: ranges older than window_s before the message time
// leave the window; an empty window gives no input.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "estimator/pose_fusion.hpp"
#include "estimator/sources/source_status.hpp"
#include "estimator/swarm_estimator.hpp"

namespace glint::estimator {

struct RangeSourceParams {
  double window_s = 0.3;  // three 10 Hz broadcasts
};

class RangeSource {
 public:
  RangeSource(int self_id, RangeSourceParams params = {});

  // The observer's own broadcast: its ranges with each neighbour.
  void addOwnState(const AgentStateSample& own);
  // Drops the ranges older than the window at message time now and returns each neighbour's
  // median over what is left (neighbours with an empty window left out).
  std::map<int, RangeInput> update(int64_t now_utime);
  // As of the last update.
  SourceStatus status(int id) const;
  int rejected() const { return rejected_; }
  const RangeSourceParams& params() const { return params_; }

 private:
  int self_id_;
  RangeSourceParams params_;
  int64_t window_us_;
  int64_t now_utime_ = 0;
  int rejected_ = 0;
  std::map<int, std::vector<std::pair<int64_t, double>>> ranges_m_;  // per neighbour, (utime, m)
  std::map<int, RangeInput> last_;
};

}  // namespace glint::estimator
