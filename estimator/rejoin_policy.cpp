#include "estimator/rejoin_policy.hpp"

#include <cmath>
#include <cstdio>

namespace glint::estimator {

namespace {

void invalidate(glint::relative_pose_t* p) {
  const auto keep = *p;
  *p = glint::relative_pose_t{};
  p->utime = keep.utime;
  p->sender_id = keep.sender_id;
  p->target_id = keep.target_id;
  p->source = keep.source;
  p->stale = keep.stale;
  p->age_s = std::isfinite(keep.age_s) ? keep.age_s : 0.0;
}

}  // namespace

RejoinPolicy::Action RejoinPolicy::onBroadcast(int sender, int64_t utime, bool own, std::string* why) {
  const auto it = last_utime_.find(sender);
  const int64_t gap_us = it == last_utime_.end() ? 0 : utime - it->second;
  if (it == last_utime_.end() || utime > it->second) last_utime_[sender] = utime;
  const double after_s = own ? params_.own_silent_after_s : params_.silent_after_s;
  if (!(after_s > 0) || gap_us <= static_cast<int64_t>(after_s * 1e6)) return Action::kNone;
  char text[160];
  if (own) {
    // Every neighbour's history has the same hole: all of them are re-acquired from now.
    for (const auto& [id, last] : last_utime_)
      if (id != sender) returned_[id] = Returning{utime, -1};
    ++restarts_;
    std::snprintf(text, sizeof(text), "own broadcasts silent for %.1f s: the estimator starts over", gap_us * 1e-6);
    if (why) *why = text;
    return Action::kRestartAll;
  }
  returned_[sender] = Returning{utime, -1};
  ++rejoins_;
  std::snprintf(text, sizeof(text), "aircraft %d silent for %.1f s: its estimate starts over (invalid until re-acquired)",
                sender, gap_us * 1e-6);
  if (why) *why = text;
  return Action::kForgetNeighbour;
}

void RejoinPolicy::rebase(int sender, int64_t utime) { last_utime_[sender] = utime; }

void RejoinPolicy::gate(int64_t now_utime, glint::relative_poses_t* poses, std::vector<std::string>* reasons) {
  if (returned_.empty()) return;
  const int64_t min_us = static_cast<int64_t>(params_.reacquire_min_s * 1e6);
  const int64_t hold_us = static_cast<int64_t>(params_.reacquire_hold_s * 1e6);
  for (auto it = returned_.begin(); it != returned_.end();) {
    const int id = it->first;
    Returning& r = it->second;
    bool settled = false;
    for (const auto& p : poses->poses) {
      if (p.target_id != id || p.source != glint::relative_pose_t::SOURCE_UWB) continue;
      const double var_m2 = p.covariance[0] + p.covariance[5] + p.covariance[10];  // rows/cols x, y, z of 4x4
      settled = p.valid && !p.stale && std::isfinite(var_m2) && var_m2 <= params_.reacquire_max_sd_m * params_.reacquire_max_sd_m;
    }
    if (!settled) r.settled_utime = -1;
    else if (r.settled_utime < 0) r.settled_utime = now_utime;
    if (settled && now_utime - r.returned_utime >= min_us && now_utime - r.settled_utime >= hold_us) {
      char text[96];
      std::snprintf(text, sizeof(text), "aircraft %d re-acquired %.1f s after its return", id,
                    (now_utime - r.returned_utime) * 1e-6);
      if (reasons) reasons->push_back(text);
      it = returned_.erase(it);
      continue;
    }
    for (auto& p : poses->poses)
      if (p.target_id == id && p.valid &&
          (p.source == glint::relative_pose_t::SOURCE_UWB || p.source == glint::relative_pose_t::SOURCE_FUSED))
        invalidate(&p);
    ++it;
  }
}

}  // namespace glint::estimator
