// The UWB network's ranging schedule: which pair of aircraft ranges in each slot.
//
// A real UWB network has one channel and a total exchange rate (≈ 250 two-way ranges/s for
// DW1000-class radios; Scenario::rates.ranging_hz), shared TDMA-like: slots of fixed length
// 1/ranging_hz, each given to one pair. With five aircraft (10 pairs) plain round robin gives
// every pair 25 Hz; with 20 (190 pairs) it would give ~1.3 Hz each, so large swarms spend the
// budget where it matters (policy "priority"):
//  - formation neighbours (each aircraft's k nearest in the formation, made symmetric) and every
//    pair with the leader share the planned slots equally;
//  - every other pair gets a low background rate (at most a fixed share of the plan);
//  - a fraction of the slots is reserved for new pairs (fewer than new_pair_ranges successful
//    exchanges) and lost pairs (their last success older than lost_after_s, e.g. dropped
//    exchanges): the neediest (oldest success) takes it; with none needy the plan continues.
// The planned slots follow stride scheduling (each pair due every 1/rate, the earliest due pair
// takes the slot; ties by pair index), so the plan is a deterministic repeating slot table.
// Policy "auto" (default) keeps round robin while it gives every pair at least
// round_robin_min_pair_hz (the five-aircraft scenarios: unchanged), else "priority".
// No clock, no randomness: the world calls next() once per slot and report() with its outcome.
#pragma once

#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "sim/scenario.hpp"

namespace glint::sim {

class RangingSchedule {
 public:
  // pairs: every unordered pair (i < j) in the world's order; the rates come from the scenario.
  RangingSchedule(const Scenario& scenario, std::vector<std::pair<int, int>> pairs);

  // Index (into pairs()) of the pair that ranges in the slot at slot_utime (µs, increasing).
  std::size_t next(int64_t slot_utime);
  // The exchange of that slot succeeded (a range) or failed (dropped).
  void report(std::size_t pair_index, bool success, int64_t slot_utime);

  bool roundRobin() const { return round_robin_; }
  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }
  // Planned rate of each pair (Hz; round robin: the budget over the pairs), reserved slots apart.
  const std::vector<double>& plannedRates() const { return rate_hz_; }
  bool isPriorityPair(std::size_t pair_index) const { return priority_[pair_index]; }

 private:
  std::size_t nextPlanned();
  std::size_t neediest(int64_t slot_utime) const;

  std::vector<std::pair<int, int>> pairs_;
  RangingParams params_;
  bool round_robin_ = true;
  std::size_t next_rr_ = 0;
  std::vector<double> rate_hz_;
  std::vector<bool> priority_;
  // Stride scheduling: (due, pair index), earliest first; due in slots of the plan.
  std::set<std::pair<double, std::size_t>> due_;
  std::vector<double> due_of_, period_slots_;
  uint64_t slot_count_ = 0;
  uint64_t reserve_every_ = 0;  // every n-th slot is reserved (0: none)
  std::vector<int> successes_;
  std::vector<int64_t> last_success_utime_;
  int64_t start_utime_ = -1;
};

}  // namespace glint::sim
