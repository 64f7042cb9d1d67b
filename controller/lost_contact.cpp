#include "controller/lost_contact.hpp"

#include <algorithm>
#include <cmath>

namespace glint::controller {

namespace {
// A pose's message time going back by more than this means a new clock (a restart, a new log):
// what was heard before is forgotten.
constexpr int64_t kClockJumpUs = 2000000;
}  // namespace

LostContact::LostContact(int self_id, double silent_after_s, double leader_silent_after_s)
    : self_id_(self_id),
      silent_after_us_(std::llround(silent_after_s * 1e6)),
      leader_silent_after_us_(std::llround(leader_silent_after_s * 1e6)) {}

void LostContact::update(int64_t now_utime, int leader_id, std::vector<NeighbourEstimate>* estimates) {
  events_.clear();
  for (auto& [id, n] : neighbours_)
    if (n.heard_utime > now_utime + kClockJumpUs) n = Neighbour{};
  if (leader_id != leader_id_) {  // a new shape with another leader: judged afresh
    leader_id_ = leader_id;
    leader_lost_ = false;
  }
  for (const auto& e : *estimates) {
    if (e.id == self_id_ || !e.valid || !std::isfinite(e.age_s) || e.age_s < 0) continue;
    const int64_t heard = e.utime - std::llround(e.age_s * 1e6);
    auto& n = neighbours_[e.id];
    n.heard_utime = std::max(n.heard_utime, heard);
  }
  for (auto& [id, n] : neighbours_) {
    const bool silent = n.heard_utime >= 0 && now_utime - n.heard_utime > silent_after_us_;
    if (silent != n.silent) events_.push_back("agent " + std::to_string(id) + (silent ? " silent" : " heard again"));
    n.silent = silent;
  }
  estimates->erase(std::remove_if(estimates->begin(), estimates->end(),
                                  [this](const NeighbourEstimate& e) {
                                    const auto it = neighbours_.find(e.id);
                                    return it != neighbours_.end() && it->second.silent;
                                  }),
                   estimates->end());
  if (leader_id_ < 0 || leader_id_ == self_id_) return;
  const auto it = neighbours_.find(leader_id_);
  if (it == neighbours_.end() || it->second.heard_utime < 0) return;  // never heard: nothing lost
  leader_silent_for_s_ = std::max<int64_t>(0, now_utime - it->second.heard_utime) * 1e-6;
  const bool lost = now_utime - it->second.heard_utime > leader_silent_after_us_;
  if (lost != leader_lost_)
    events_.push_back("leader " + std::to_string(leader_id_) + (lost ? " lost: holding position" : " heard again: formation resumed"));
  leader_lost_ = lost;
}

VelocityCommand LostContact::hover(const VelocityCommand& computed) const {
  VelocityCommand cmd;
  cmd.mode = CommandMode::kHover;
  cmd.reason = "leader " + std::to_string(leader_id_) + " silent: holding position";
  cmd.neighbours_used = 0;
  cmd.neighbours_stale = computed.neighbours_stale;
  return cmd;
}

std::vector<int> LostContact::silentIds() const {
  std::vector<int> ids;
  for (const auto& [id, n] : neighbours_)
    if (n.silent) ids.push_back(id);
  return ids;
}

}  // namespace glint::controller
