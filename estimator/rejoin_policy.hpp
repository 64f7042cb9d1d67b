// A neighbour that returns after a long silence (a partition, a muted radio, a long loss burst) is
// started afresh, and is published valid = false until it has been re-acquired.
//
// Why: a broadcast carries the mean velocity over its own period only, so nothing tells the
// estimator where a neighbour went while it was silent; bridging the gap with a guessed velocity
// (the first new one held over it) shifts every range of the gap and before it by the error of
// that guess — after 6 s of silence 1–4 m — and the joint refinement of the whole swarm then
// fits those ranges too. Forgetting the neighbour (Localizer::forgetAgent, as for a jumped clock)
// drops its history and every range of it, so its estimate rests only on what came after the
// return; until that is enough, a confident wrong pose is worse than none.
//
// Both are switches (RejoinParams): the observer's own silence is on by default, a neighbour's
// off (see RejoinParams). Silence is judged on the neighbour's own message times (the gap between two of its accepted
// broadcasts), so neither the observer's clock offset nor the receiver's load matters. The
// observer's own broadcasts falling silent (its estimator heard nobody: a partition of this
// host) restarts the whole localizer: every history it holds has the same hole.
//
// "Re-acquired": at least reacquire_min_s (1 s) of message time since the return, and its UWB pose
// valid, fresh (not stale) and settled — position spread sqrt(trace of its position covariance)
// at most reacquire_max_sd_m — at every output for the last reacquire_hold_s. A fresh solve's
// first poses rest on a fraction of a second of ranges and may sit metres off with a spread of
// 5–10 m; once the joint refinement has the neighbour its spread drops below 2–3 m. The spread,
// not the time, decides, as long as the UWB covariance's consistency checks keep it grown after
// the fresh poses' jumps (figures: docs/faults.md). Until then the neighbour's UWB and fused poses are
// published valid = false with the numbers zeroed. No state outside this object changes in a run
// where no broadcast gap exceeds the thresholds, so fault-free runs are
// bit-identical with and without the policy.
#pragma once

#include <glint/relative_poses_t.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace glint::estimator {

struct RejoinParams {
  // A neighbour: a gap between two of its broadcasts longer than this starts it afresh (≤ 0: off,
  // the gap is bridged by its first new velocity). Off by default: afresh, the leader's return
  // after a silence costs its followers ~3 s more of hover (docs/faults.md), until the forgotten
  // neighbour's heading and bias are kept as a prior of its fresh solve.
  double silent_after_s = 0.0;
  // The observer's own broadcasts: a gap longer than this restarts the localizer (≤ 0: off).
  double own_silent_after_s = 2.0;
  double reacquire_min_s = 1.0;  // message time after the return before its pose may be valid again
  double reacquire_max_sd_m = 2.5;  // its UWB pose's position spread must be at most this ...
  double reacquire_hold_s = 1.0;    // ... at every output for this long
};

class RejoinPolicy {
 public:
  enum class Action { kNone, kForgetNeighbour, kRestartAll };

  explicit RejoinPolicy(RejoinParams params = {}) : params_(params) {}

  // Every broadcast the estimator accepted (after the time gate), before it reaches the
  // localizer. kForgetNeighbour: forget the sender; kRestartAll: the observer's own broadcast
  // after its silence, restart the localizer. *why says what happened (when not kNone).
  Action onBroadcast(int sender, int64_t utime, bool own, std::string* why);
  // The sender's clock was re-based by the time gate (its history is gone anyway): its silence is
  // measured afresh from utime.
  void rebase(int sender, int64_t utime);

  // At an own output (message time now_utime): every UWB / fused pose of a neighbour still being
  // re-acquired becomes valid = false (numbers zeroed); a reason each time one is re-acquired.
  void gate(int64_t now_utime, glint::relative_poses_t* poses, std::vector<std::string>* reasons);

  bool reacquiring(int id) const { return returned_.count(id) > 0; }
  int64_t rejoins() const { return rejoins_; }      // neighbours started afresh after a silence
  int64_t restarts() const { return restarts_; }    // own silences that restarted the localizer
  const RejoinParams& params() const { return params_; }

 private:
  RejoinParams params_;
  std::map<int, int64_t> last_utime_;      // per sender: its latest accepted broadcast
  struct Returning {
    int64_t returned_utime = 0;    // its first broadcast after the silence
    int64_t settled_utime = -1;    // first output of the current run of settled UWB poses (-1: none)
  };
  std::map<int, Returning> returned_;  // neighbours being re-acquired
  int64_t rejoins_ = 0, restarts_ = 0;
};

}  // namespace glint::estimator
