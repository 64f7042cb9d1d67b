// The ground station's digest of one observer's REL_POSE_<i> (lcmtypes/pose_summary_t.lcm,
// docs/buses.md): every `period_s` of message time, the next `max_poses` neighbours (with more,
// they take turns), positions in cm, headings in mrad, the covariance as four standard
// deviations and the x-y correlation in a byte each. Bounded bytes per aircraft on the swarm bus.
#pragma once

#include <glint/pose_summary_t.hpp>
#include <glint/relative_poses_t.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>

namespace glint::estimator {

// The poses first .. first + max_poses - 1 (modulo their number) of `poses`, compacted.
glint::pose_summary_t summarizePoses(const glint::relative_poses_t& poses, std::size_t first, int max_poses);

class PoseSummarizer {
 public:
  explicit PoseSummarizer(double period_s = 0.5, int max_poses = 20) : period_us_(static_cast<int64_t>(period_s * 1e6)), max_poses_(max_poses) {}

  // The summary due with this REL_POSE message, on its message time; nothing in between. A time
  // that went back by more than two periods (a restarted clock) starts the schedule afresh.
  std::optional<glint::pose_summary_t> offer(const glint::relative_poses_t& poses);

 private:
  int64_t period_us_;
  int max_poses_;
  int64_t next_utime_ = -1;
  std::size_t cursor_ = 0;
};

}  // namespace glint::estimator
