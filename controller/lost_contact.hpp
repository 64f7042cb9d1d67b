// Lost aircraft, seen from one follower's controller, on message time: which neighbours have
// fallen silent (their last measurement is too old) and whether the leader is lost. A silent
// neighbour leaves the formation computation and is taken back as soon as it is heard again; a
// follower that has heard its leader and then stops hearing it holds position (hovers), because
// without the anchor the others would drift with whatever the remaining estimates say, and
// resumes the formation when the leader is heard again.
//
// "Heard" is the time of the neighbour's last measurement as the estimator reports it: a pose's
// utime minus its age_s (relative_pose_t). An estimate flagged not valid is not a measurement.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "controller/formation_controller.hpp"

namespace glint::controller {

class LostContact {
 public:
  LostContact(int self_id, double silent_after_s, double leader_silent_after_s);

  // Takes in one step's estimates at message time now_utime (µs) and removes from *estimates
  // those of silent neighbours. leader_id: the shape's leader (-1: none known yet).
  void update(int64_t now_utime, int leader_id, std::vector<NeighbourEstimate>* estimates);

  // Heard the leader once, and not for leader_silent_after_s since.
  bool leaderLost() const { return leader_lost_; }
  // The command to send while the leader is lost: a hover that says why, carrying the
  // stale count of computed (the command the formation would have given).
  VelocityCommand hover(const VelocityCommand& computed) const;
  // Ids silent at the last update, ascending.
  std::vector<int> silentIds() const;
  // Message time since the leader was last heard, s (0 before it was ever heard).
  double leaderSilentForS() const { return leader_silent_for_s_; }
  // What changed at the last update ("agent 3 silent", "agent 3 heard again", "leader 0 lost",
  // "leader 0 heard again"), for the process's log.
  const std::vector<std::string>& events() const { return events_; }

 private:
  struct Neighbour {
    int64_t heard_utime = -1;  // µs, its last measurement
    bool silent = false;
  };
  int self_id_;
  int64_t silent_after_us_, leader_silent_after_us_;
  std::map<int, Neighbour> neighbours_;
  bool leader_lost_ = false;
  double leader_silent_for_s_ = 0.0;
  int leader_id_ = -1;
  std::vector<std::string> events_;
};

}  // namespace glint::controller
