#include "sim/ranging_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace glint::sim {

namespace {

// Formation neighbours: each aircraft's k nearest by formation offset (ties by id), made symmetric,
// plus every pair with the leader. pairs are (i < j).
std::vector<bool> priorityPairs(const Scenario& s, const std::vector<std::pair<int, int>>& pairs, int k) {
  const int n = s.numAgents();
  std::vector<std::vector<bool>> near(n, std::vector<bool>(n, false));
  for (int a = 0; a < n; ++a) {
    std::vector<std::pair<double, int>> by_distance;
    for (int b = 0; b < n; ++b) {
      if (b == a) continue;
      const Eigen::Vector3d d = s.formation_offsets_m[b] - s.formation_offsets_m[a];
      by_distance.emplace_back(d.head<2>().norm(), b);
    }
    std::sort(by_distance.begin(), by_distance.end());
    for (int m = 0; m < std::min<int>(k, static_cast<int>(by_distance.size())); ++m) {
      near[a][by_distance[m].second] = true;
      near[by_distance[m].second][a] = true;
    }
  }
  std::vector<bool> out;
  for (const auto& [i, j] : pairs) out.push_back(near[i][j] || i == s.leader_id || j == s.leader_id);
  return out;
}

}  // namespace

RangingSchedule::RangingSchedule(const Scenario& scenario, std::vector<std::pair<int, int>> pairs)
    : pairs_(std::move(pairs)), params_(scenario.ranging) {
  const std::size_t m = pairs_.size();
  const double budget_hz = scenario.rates.ranging_hz;
  successes_.assign(m, 0);
  last_success_utime_.assign(m, std::numeric_limits<int64_t>::min());
  const bool rr_enough = m == 0 || budget_hz / static_cast<double>(m) >= params_.round_robin_min_pair_hz;
  round_robin_ = params_.policy == "round-robin" || (params_.policy == "auto" && rr_enough);
  priority_ = priorityPairs(scenario, pairs_, params_.neighbours);
  if (round_robin_) {
    rate_hz_.assign(m, m > 0 ? budget_hz / static_cast<double>(m) : 0.0);
    return;
  }
  if (params_.reserved_fraction > 0) reserve_every_ = std::max<uint64_t>(2, std::llround(1.0 / params_.reserved_fraction));
  const double planned_hz = reserve_every_ > 0 ? budget_hz * (1.0 - 1.0 / static_cast<double>(reserve_every_)) : budget_hz;
  const auto n_priority = static_cast<double>(std::count(priority_.begin(), priority_.end(), true));
  const double n_background = static_cast<double>(m) - n_priority;
  double background_hz = n_background > 0 ? params_.background_pair_hz : 0.0;
  if (n_background > 0) background_hz = std::min(background_hz, params_.background_share * planned_hz / n_background);
  if (n_priority == 0) background_hz = planned_hz / static_cast<double>(m);
  const double priority_hz = n_priority > 0 ? (planned_hz - background_hz * n_background) / n_priority : 0.0;
  rate_hz_.resize(m);
  due_of_.resize(m);
  period_slots_.resize(m);
  for (std::size_t p = 0; p < m; ++p) {
    rate_hz_[p] = priority_[p] ? priority_hz : background_hz;
    // Due times in planned slots; staggered by index so equal rates interleave.
    period_slots_[p] = planned_hz / std::max(rate_hz_[p], 1e-9);
    due_of_[p] = period_slots_[p] * static_cast<double>(p) / static_cast<double>(m);
    due_.emplace(due_of_[p], p);
  }
}

std::size_t RangingSchedule::nextPlanned() {
  const auto first = due_.begin();
  const std::size_t p = first->second;
  due_.erase(first);
  due_of_[p] += period_slots_[p];
  due_.emplace(due_of_[p], p);
  return p;
}

std::size_t RangingSchedule::neediest(int64_t slot_utime) const {
  std::size_t best = pairs_.size();
  int64_t best_last = std::numeric_limits<int64_t>::max();
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    const bool is_new = successes_[p] < params_.new_pair_ranges;
    const double period_s = rate_hz_[p] > 0 ? 1.0 / rate_hz_[p] : 1e9;
    const double lost_s = std::max(params_.lost_after_s, params_.lost_periods * period_s);
    const bool lost = !is_new && (slot_utime - last_success_utime_[p]) * 1e-6 > lost_s;
    if ((is_new || lost) && last_success_utime_[p] < best_last) {
      best_last = last_success_utime_[p];
      best = p;
    }
  }
  return best;
}

std::size_t RangingSchedule::next(int64_t slot_utime) {
  if (pairs_.empty()) return 0;
  if (start_utime_ < 0) start_utime_ = slot_utime;
  if (round_robin_) {
    const std::size_t k = next_rr_;
    next_rr_ = (next_rr_ + 1) % pairs_.size();
    return k;
  }
  ++slot_count_;
  if (reserve_every_ > 0 && slot_count_ % reserve_every_ == 0) {
    const std::size_t p = neediest(slot_utime);
    if (p < pairs_.size()) return p;
  }
  return nextPlanned();
}

void RangingSchedule::report(std::size_t pair_index, bool success, int64_t slot_utime) {
  if (pair_index >= pairs_.size() || !success) return;
  ++successes_[pair_index];
  last_success_utime_[pair_index] = slot_utime;
}

}  // namespace glint::sim
