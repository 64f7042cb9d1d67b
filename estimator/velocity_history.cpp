#include "estimator/velocity_history.hpp"

#include <algorithm>

#include "estimator/lever_arm.hpp"

namespace glint::estimator {

namespace {
const auto by_end = [](const VelocitySegment& s, int64_t t) { return s.end_utime < t; };
}  // namespace

bool VelocityHistory::add(const AgentStateSample& state) {
  AgentTrack& track = tracks_[state.id];
  if (state.utime <= track.covered_utime) return false;
  if (track.bridge_gap) bridgeGap(track, state);
  // The first broadcast covers one nominal period (its velocity is the mean over it).
  const int64_t start = track.covered_utime >= 0 ? track.covered_utime : state.utime - 100000;
  Eigen::Vector3d cum_start_m = Eigen::Vector3d::Zero();
  if (!track.segments.empty()) {
    const VelocitySegment& last = track.segments.back();
    cum_start_m = last.cum_start_m + last.vel_mps * ((last.end_utime - last.start_utime) * 1e-6);
  }
  const double yaw_start = track.segments.empty() ? state.yaw_rad : track.segments.back().yaw_end_rad;
  track.segments.push_back(
      VelocitySegment{start, state.utime, state.vel_mps, state.height_m, cum_start_m, yaw_start, state.yaw_rad});
  track.covered_utime = state.utime;
  track.tags_m = state.tags_m;
  return true;
}

void VelocityHistory::restore(const WarmTrack& t) {
  AgentTrack& track = tracks_[t.id];
  Eigen::Vector3d cum = Eigen::Vector3d::Zero();  // from the first restored segment's start
  for (const auto& s : t.segments) {
    if (!track.segments.empty() && s.start_utime != track.covered_utime) break;  // contiguous only
    if (s.end_utime <= s.start_utime) break;
    track.segments.push_back(VelocitySegment{s.start_utime, s.end_utime, s.vel_mps, s.height_m, cum});
    cum += s.vel_mps * ((s.end_utime - s.start_utime) * 1e-6);
    track.covered_utime = s.end_utime;
  }
  track.bridge_gap = true;
  if (track.segments.empty()) tracks_.erase(t.id);
}

size_t VelocityHistory::segmentsHeld() const {
  size_t n = 0;
  for (const auto& [id, t] : tracks_) n += t.segments.size();
  return n;
}

bool VelocityHistory::meanVelocity(const AgentTrack& track, int64_t from_utime, int64_t to_utime,
                                   Eigen::Vector3d* vel_mps, double* height_m) {
  if (track.segments.empty() || to_utime > track.covered_utime) return false;
  // The segments are contiguous and in time order: binary searches, then only those overlapping
  // (from, to] (the window holds hundreds of them for a large swarm).
  // The broadcast covering to_utime (start < to ≤ end), if any: its height, and its velocity for
  // an empty interval.
  const auto cover = std::lower_bound(track.segments.begin(), track.segments.end(), to_utime, by_end);
  const bool covered = cover != track.segments.end() && cover->start_utime < to_utime;
  Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();
  // First segment ending after from_utime: the ones before it end before the interval.
  for (auto s = std::upper_bound(track.segments.begin(), track.segments.end(), from_utime,
                                 [](int64_t t, const VelocitySegment& x) { return t < x.end_utime; });
       s != track.segments.end() && s->start_utime < to_utime; ++s) {
    const int64_t a = std::max(from_utime, s->start_utime), b = std::min(to_utime, s->end_utime);
    if (b > a) displacement_m += s->vel_mps * ((b - a) * 1e-6);
  }
  // Before the first broadcast: hold its velocity.
  if (from_utime < track.segments.front().start_utime) {
    const int64_t b = std::min(to_utime, track.segments.front().start_utime);
    displacement_m += track.segments.front().vel_mps * ((b - from_utime) * 1e-6);
  }
  const double dt_s = (to_utime - from_utime) * 1e-6;
  *vel_mps = dt_s > 0 ? Eigen::Vector3d(displacement_m / dt_s) : track.segments.back().vel_mps;
  if (dt_s <= 0 && covered) *vel_mps = cover->vel_mps;
  *height_m = covered ? cover->height_m : track.segments.front().height_m;
  return true;
}

bool VelocityHistory::cumulativeAt(const AgentTrack& track, int64_t utime, Eigen::Vector3d* cum_m) {
  if (track.segments.empty() || utime < track.segments.front().start_utime || utime > track.covered_utime)
    return false;
  // First segment whose end is at or after utime: it covers (start, end] ∋ utime.
  const auto it = std::lower_bound(track.segments.begin(), track.segments.end(), utime, by_end);
  if (it == track.segments.end()) return false;
  *cum_m = it->cum_start_m + it->vel_mps * ((utime - it->start_utime) * 1e-6);
  return true;
}

Eigen::Vector3d VelocityHistory::leverAt(const AgentTrack& track, int64_t utime, int tag) const {
  if (!lever_arms_ || tag < 0) return Eigen::Vector3d::Zero();
  const auto t = track.tags_m.find(tag);
  if (t == track.tags_m.end() || track.segments.empty()) return Eigen::Vector3d::Zero();
  const auto it = std::lower_bound(track.segments.begin(), track.segments.end(), utime, by_end);
  const VelocitySegment& seg = it == track.segments.end() ? track.segments.back() : *it;
  return leverArmInOwnFrame(t->second, headingAt(seg.start_utime, seg.yaw_start_rad, seg.end_utime, seg.yaw_end_rad, utime));
}

void VelocityHistory::dropBefore(int64_t keep_from) {
  for (auto& [id, track] : tracks_)
    while (track.segments.size() > 2 && track.segments[1].end_utime < keep_from) track.segments.pop_front();
}

void VelocityHistory::bridgeGap(AgentTrack& track, const AgentStateSample& state) {
  track.bridge_gap = false;
  constexpr int64_t kPeriodUs = 100000, kStepUs = 100000;  // the broadcasts' nominal period
  if (track.segments.empty() || state.utime - track.covered_utime <= kPeriodUs + kPeriodUs / 2) return;
  const Eigen::Vector3d v0 = track.segments.back().vel_mps;
  const int64_t from = track.covered_utime, to = state.utime - kPeriodUs;
  // Piecewise constant in steps of one period, each the ramp's mean over its step.
  for (int64_t a = from; a < to; a += kStepUs) {
    const int64_t b = std::min(to, a + kStepUs);
    const double mid = (0.5 * (a + b) - from) / static_cast<double>(to - from + kPeriodUs);
    const VelocitySegment& last = track.segments.back();
    const Eigen::Vector3d cum = last.cum_start_m + last.vel_mps * ((last.end_utime - last.start_utime) * 1e-6);
    track.segments.push_back(VelocitySegment{a, b, v0 + mid * (state.vel_mps - v0), state.height_m, cum});
    track.covered_utime = b;
  }
}

}  // namespace glint::estimator
