#include "estimator/joint_window.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <tuple>

#include "geometry/rotation.hpp"

namespace glint::estimator {

JointWindow::JointWindow(int self_id, const JointParams& params, double tau_s)
    : self_id_(self_id), budget_(params.budget), heights_(params.heights), min_ranges_(params.min_ranges), tau_s_(tau_s) {}

void JointWindow::store(const RangeSample& r) {
  // Both ends report a range: keep one (per time and pair of antennas). The copies should agree;
  // if not, the smaller wins whichever arrives first (NLOS errors are positive), so arrival order
  // still does not matter. A pair's records are in (utime, tag_lo, tag_hi) order.
  const bool a_lo = r.id_a < r.id_b;
  std::deque<RangeRecord>& q = pair_ranges_[PairKey{a_lo ? r.id_a : r.id_b, a_lo ? r.id_b : r.id_a}];
  RangeRecord rec{r.utime, r.range_m};
  rec.tag_lo = a_lo ? r.tag_a : r.tag_b;
  rec.tag_hi = a_lo ? r.tag_b : r.tag_a;
  const auto order = [](const RangeRecord& x) { return std::make_tuple(x.utime, x.tag_lo, x.tag_hi); };
  if (q.empty() || order(q.back()) < order(rec)) {
    q.push_back(rec);
    return;
  }
  const auto pos = std::lower_bound(q.begin(), q.end(), rec,
                                    [&](const RangeRecord& x, const RangeRecord& y) { return order(x) < order(y); });
  if (pos != q.end() && order(*pos) == order(rec)) {
    if (r.range_m < pos->range_m) *pos = rec;
  } else {
    q.insert(pos, rec);
  }
}

void JointWindow::prune(int64_t latest_utime, int64_t keep_us) {
  if (latest_utime < next_prune_utime_) return;
  next_prune_utime_ = latest_utime + 100000;
  for (auto it = pair_ranges_.begin(); it != pair_ranges_.end();) {
    auto& q = it->second;
    while (!q.empty() && q.front().utime < latest_utime - keep_us) q.pop_front();
    if (q.empty()) range_stride_.erase(it->first);
    it = q.empty() ? pair_ranges_.erase(it) : std::next(it);
  }
}

void JointWindow::forget(int id) {
  height_stride_.erase(id);
  for (auto it = pair_ranges_.begin(); it != pair_ranges_.end();) {
    if (it->first.first != id && it->first.second != id) {
      ++it;
      continue;
    }
    range_stride_.erase(it->first);
    it = pair_ranges_.erase(it);
  }
}

int JointWindow::rangesWith(int id, int64_t from_utime, int* partners) const {
  int total = 0;
  *partners = 0;
  for (const auto& [key, q] : pair_ranges_) {
    if (key.first != id && key.second != id) continue;
    const auto by_time = [](const RangeRecord& x, int64_t t) { return x.utime < t; };
    const int c = static_cast<int>(q.end() - std::lower_bound(q.begin(), q.end(), from_utime, by_time));
    total += c;
    *partners += c > 0;
  }
  return total;
}

void JointWindow::gatherRanges(const VelocityHistory& history, int64_t window_us, std::vector<NeighbourPose>* out,
                               JointProblem* jp) {
  const AgentTrack& self_track = history.at(self_id_);
  std::vector<int>& ids = jp->ids;
  // The ranges of the window among the candidates; neighbours with too few drop out (which can
  // thin the others, hence the loop).
  std::vector<JointRange>& ranges = scratch_;
  jp->t_n = self_track.covered_utime;
  for (int attempt = 0; attempt < 4 && !ids.empty(); ++attempt) {
    std::map<int, int> index;  // agent id → index
    index[self_id_] = 0;
    int64_t& t_n = jp->t_n;
    t_n = self_track.covered_utime;
    for (size_t k = 0; k < ids.size(); ++k) {
      index[ids[k]] = static_cast<int>(k) + 1;
      t_n = std::min(t_n, history.at(ids[k]).covered_utime);
    }
    jp->cum_now.assign(ids.size() + 1, Eigen::Vector3d::Zero());
    bool ok = true;
    for (const auto& [id, a] : index) ok = ok && VelocityHistory::cumulativeAt(history.at(id), t_n, &jp->cum_now[a]);
    if (!ok) {
      ids.clear();
      break;
    }
    ranges.clear();
    scratch_records_.clear();
    jp->counts.assign(ids.size() + 1, 0);
    // The pairs among the candidates with ranges in (t_N − window, t_N]: observer pairs always,
    // neighbour pairs with enough of them; then the per-pair caps within the total budget.
    struct Use {
      const PairKey* key;
      std::deque<RangeRecord>* q;
      size_t first, last;
      int a, b;
    };
    std::vector<Use> own, others;
    for (auto& [key, q] : pair_ranges_) {
      const auto ia = index.find(key.first), ib = index.find(key.second);
      if (ia == index.end() || ib == index.end()) continue;
      const auto by_time = [](const RangeRecord& x, int64_t t) { return x.utime < t; };
      const size_t first = std::lower_bound(q.begin(), q.end(), t_n - window_us + 1, by_time) - q.begin();
      const size_t last = std::lower_bound(q.begin(), q.end(), t_n + 1, by_time) - q.begin();
      if (last <= first) continue;
      const int c = static_cast<int>(last - first);
      jp->counts[ia->second] += c;
      jp->counts[ib->second] += c;
      const Use u{&key, &q, first, last, ia->second, ib->second};
      if (u.a == 0 || u.b == 0) own.push_back(u);
      else if (c >= budget_.min_pair_ranges) others.push_back(u);
    }
    // Thinned only over budget: every neighbour-pair range weakens the mistakes of the others (a
    // restarted estimator's bridged gap washes out faster with them all).
    int own_total = 0, others_total = 0, others_all = 0;
    for (const auto& u : own) own_total += std::min<int>(static_cast<int>(u.last - u.first), budget_.max_pair_ranges_own);
    for (const auto& u : others) others_total += std::min<int>(static_cast<int>(u.last - u.first), budget_.max_pair_ranges);
    for (const auto& u : others) others_all += static_cast<int>(u.last - u.first);
    int cap_others = std::numeric_limits<int>::max();
    if (own_total + others_all > budget_.max_ranges) cap_others = budget_.max_pair_ranges;
    if (!others.empty() && own_total + others_total > budget_.max_ranges)
      cap_others = std::max(4, (budget_.max_ranges - own_total) / static_cast<int>(others.size()));
    for (const auto& u : own)
      appendPairRanges(history, *u.key, *u.q, u.first, u.last, u.a, u.b, budget_.max_pair_ranges_own, *jp, t_n);
    for (const auto& u : others) appendPairRanges(history, *u.key, *u.q, u.first, u.last, u.a, u.b, cap_others, *jp, t_n);
    std::vector<int> kept;
    for (size_t k = 0; k < ids.size(); ++k) {
      if (jp->counts[k + 1] >= min_ranges_) kept.push_back(ids[k]);
      else (*out)[jp->out_index[ids[k]]].origin = PoseOrigin::kTooFewRanges;
    }
    const bool stable = kept.size() == ids.size();
    ids = kept;
    if (stable) break;
    if (attempt == 3) ids.clear();
  }
}

int JointWindow::thinningStride(int count, int cap, int* stride) {
  cap = std::max(cap, 1);
  const auto within = [&](int k) { return k >= 1 && count <= 1.25 * cap * k && (k == 1 || count >= cap * k / 2.5); };
  if (!within(*stride)) {
    int k = 1;
    while (count > static_cast<int64_t>(cap) * k && k < (1 << 20)) k *= 2;
    *stride = k;
  }
  return *stride;
}

void JointWindow::appendPairRanges(const VelocityHistory& history, const PairKey& key, std::deque<RangeRecord>& q,
                                   size_t first, size_t last, int a, int b, int cap, const JointProblem& jp, int64_t t_n) {
  const auto k = static_cast<uint64_t>(thinningStride(static_cast<int>(last - first), cap, &range_stride_[key]));
  for (size_t i = first; i < last; ++i) {
    RangeRecord& rec = q[i];
    if (k > 1) {  // thinning by a hash of the range itself: stable from call to call, nested in k
      const uint64_t h = geometry::splitmix64(static_cast<uint64_t>(rec.utime) ^ (static_cast<uint64_t>(key.first) << 40) ^
                                              (static_cast<uint64_t>(key.second) << 52));
      if ((h & (k - 1)) != 0) continue;
    }
    if (!rec.have_cum) {
      const AgentTrack& lo = history.at(key.first);
      const AgentTrack& hi = history.at(key.second);
      rec.have_cum = VelocityHistory::cumulativeAt(lo, rec.utime, &rec.cum_lo_m) &&
                     VelocityHistory::cumulativeAt(hi, rec.utime, &rec.cum_hi_m);
      if (!rec.have_cum) continue;
      // The antennas' positions instead of the bodies' (the unknowns stay the bodies at t_N).
      rec.cum_lo_m += history.leverAt(lo, rec.utime, rec.tag_lo);
      rec.cum_hi_m += history.leverAt(hi, rec.utime, rec.tag_hi);
    }
    JointRange r;
    r.a = a;
    r.b = b;
    r.range_m = rec.range_m;
    r.dt_s = (t_n - rec.utime) * 1e-6;
    r.weight = std::exp(-r.dt_s / tau_s_) * static_cast<double>(k);
    r.disp_a_m = jp.cum_now[r.a] - rec.cum_lo_m;
    r.disp_b_m = jp.cum_now[r.b] - rec.cum_hi_m;
    scratch_.push_back(r);
    scratch_records_.push_back(&rec);
  }
}

void JointWindow::gatherHeights(const VelocityHistory& history, int64_t window_us, JointProblem* jp) {
  // Heights at each neighbour broadcast of the window, the observer's interpolated to that time.
  if (!(heights_.sigma_m > 0)) return;
  const AgentTrack& self_track = history.at(self_id_);
  const double height_tau_s = heights_.tau_s > 0 ? heights_.tau_s : tau_s_;
  // Heights older than five of their time constants weigh under 1 %: left out.
  const int64_t span_us = std::min(window_us, static_cast<int64_t>(5.0 * height_tau_s * 1e6));
  const int64_t t_n = jp->t_n;
  const int m = static_cast<int>(jp->ids.size());
  const auto by_end = [](const VelocitySegment& s, int64_t t) { return s.end_utime < t; };
  for (int a = 1; a <= m; ++a) {
    const AgentTrack& track = history.at(jp->ids[a - 1]);
    // The broadcasts ending in (t_N − span, t_N], found by binary search.
    const auto first = std::lower_bound(track.segments.begin(), track.segments.end(), t_n - span_us + 1, by_end);
    const auto last = std::lower_bound(first, track.segments.end(), t_n + 1, by_end);
    // At most max_heights per neighbour: thinned by a hash of the broadcast time (stable from
    // call to call), the kept ones weigh the factor more.
    const int in_window = static_cast<int>(last - first);
    const auto k = static_cast<uint64_t>(thinningStride(in_window, budget_.max_heights, &height_stride_[jp->ids[a - 1]]));
    // The observer's broadcast covering each time: moves forward with it.
    auto own = self_track.segments.begin();
    for (auto seg = first; seg != last; ++seg) {
      if (k > 1 && (geometry::splitmix64(static_cast<uint64_t>(seg->end_utime) ^ 0x4e1647ull) & (k - 1)) != 0) continue;
      own = std::lower_bound(own, self_track.segments.end(), seg->end_utime, by_end);
      if (own == self_track.segments.end() || seg->end_utime <= own->start_utime) continue;
      // cumulativeAt(self_track, seg->end_utime) of the covering broadcast.
      const Eigen::Vector3d cum_0 = own->cum_start_m + own->vel_mps * ((seg->end_utime - own->start_utime) * 1e-6);
      const double h_0 = own->height_m - own->vel_mps.z() * ((own->end_utime - seg->end_utime) * 1e-6);
      const Eigen::Vector3d cum_a = seg->cum_start_m + seg->vel_mps * ((seg->end_utime - seg->start_utime) * 1e-6);
      JointHeight h;
      h.a = a;
      h.dz_m = seg->height_m - h_0;
      h.weight = std::exp(-(t_n - seg->end_utime) * 1e-6 / height_tau_s) * static_cast<double>(std::max<uint64_t>(k, 1));
      h.disp_a_z_m = (jp->cum_now[a] - cum_a).z();
      h.disp_0_z_m = (jp->cum_now[0] - cum_0).z();
      jp->heights.push_back(h);
    }
  }
}

void JointWindow::countDownweighted(const std::vector<JointAgentState>& solution, double scale_m,
                                    RobustRangeCounts* counts) {
  // Each agent's cos/sin once, not twice per range.
  std::vector<double> c(solution.size()), s(solution.size());
  for (size_t a = 0; a < solution.size(); ++a) {
    c[a] = std::cos(solution[a].yaw_rad);
    s[a] = std::sin(solution[a].yaw_rad);
  }
  for (size_t k = 0; k < scratch_.size() && k < scratch_records_.size(); ++k) {
    RangeRecord& rec = *scratch_records_[k];
    if (!rec.counted) {
      rec.counted = true;
      ++counts->joint_ranges;
    }
    if (!rec.downweighted && std::abs(jointRangeResidual(scratch_[k], solution, c, s)) > scale_m) {
      rec.downweighted = true;
      ++counts->joint_downweighted;
    }
  }
}

}  // namespace glint::estimator
