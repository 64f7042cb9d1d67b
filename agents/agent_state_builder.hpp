// Builds the 10 Hz agent-state broadcast from the aircraft's odometry and the ranges it takes
// part in, on message time: a broadcast is due whenever odometry time crosses the next period
// boundary. Velocity is the mean over the period (what the receiver integrates). Message times
// are checked for bounds and jumps before they get here (AgentProcess). Ranges go out compact
// (sanity/carried_range.hpp); one the compact record cannot hold is dropped and counted.
#pragma once

#include <glint/agent_state_t.hpp>
#include <glint/odometry_t.hpp>
#include <glint/uwb_range_t.hpp>
#include <glint/encoded_checks.hpp>

#include "sanity/carried_range.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace glint::agents {

class AgentStateBuilder {
 public:
  // tag_offsets_m: the aircraft's UWB antennas (id = index), lever arms in the body frame, m.
  AgentStateBuilder(int id, int64_t period_us, std::vector<std::array<double, 3>> tag_offsets_m = {})
      : id_(id), period_us_(period_us), tags_(std::move(tag_offsets_m)) {}

  // Returns why the sample was refused, or an empty string.
  std::string addOdometry(const odometry_t& odom) {
    if (odom.utime <= last_odom_utime_) return "odometry out of order";
    for (double v : odom.vel_mps)
      if (!std::isfinite(v)) return "odometry velocity not finite";
    if (!std::isfinite(odom.height_m) || !std::isfinite(odom.yaw_rad)) return "odometry height/yaw not finite";
    if (last_odom_utime_ >= 0) {
      const double dt_s = (odom.utime - last_odom_utime_) * 1e-6;
      for (int a = 0; a < 3; ++a) displacement_m_[a] += odom.vel_mps[a] * dt_s;
      integrated_s_ += dt_s;
    }
    last_odom_utime_ = odom.utime;
    latest_ = odom;
    return {};
  }

  std::string addRange(const uwb_range_t& range) {
    if (range.initiator_id != id_ && range.responder_id != id_) return {};  // not ours: ignore quietly
    if (!std::isfinite(range.range_m) || range.range_m <= 0) return "range not finite or not positive";
    if (range.utime <= last_range_utime_) return "range out of order";
    last_range_utime_ = range.utime;
    // Every receiver refuses a broadcast over the type's declared maximum: under a flood of ranges
    // keep the period's first ones and say so, rather than lose the whole broadcast.
    if (ranges_.size() >= static_cast<size_t>(lcmtypes::limits::agent_state_t_num_ranges))
      return "more ranges this period than one broadcast may carry";
    ranges_.push_back(range);
    return {};
  }

  // The broadcast due at the latest odometry time, if a period boundary was crossed.
  std::optional<agent_state_t> takeDue() {
    if (last_odom_utime_ < 0) return std::nullopt;
    if (next_due_utime_ < 0) next_due_utime_ = (last_odom_utime_ / period_us_ + 1) * period_us_;
    if (last_odom_utime_ < next_due_utime_) return std::nullopt;
    agent_state_t msg{};
    msg.utime = last_odom_utime_;
    msg.sender_id = id_;
    for (int a = 0; a < 3; ++a)
      msg.vel_mps[a] = static_cast<float>(integrated_s_ > 0 ? displacement_m_[a] / integrated_s_ : latest_.vel_mps[a]);
    msg.height_m = static_cast<float>(latest_.height_m);
    msg.yaw_rad = static_cast<float>(latest_.yaw_rad);
    msg.yaw_rate_radps = static_cast<float>(latest_.yaw_rate_radps);
    msg.ranges.reserve(ranges_.size());
    for (const uwb_range_t& r : ranges_) {
      if (auto c = sanity::carry(r, msg.utime)) msg.ranges.push_back(*c);
      else ++ranges_not_carried_;
    }
    msg.num_ranges = static_cast<int32_t>(msg.ranges.size());
    for (size_t k = 0; k < tags_.size(); ++k) {
      msg.tag_id.push_back(static_cast<int16_t>(k));
      msg.tag_offset_m.push_back({static_cast<float>(tags_[k][0]), static_cast<float>(tags_[k][1]),
                                  static_cast<float>(tags_[k][2])});
    }
    msg.num_tags = static_cast<int32_t>(msg.tag_id.size());
    ranges_.clear();
    displacement_m_[0] = displacement_m_[1] = displacement_m_[2] = 0;
    integrated_s_ = 0;
    // The next boundary after the latest odometry, in one step: a long gap costs no loop.
    if (next_due_utime_ <= last_odom_utime_)
      next_due_utime_ += ((last_odom_utime_ - next_due_utime_) / period_us_ + 1) * period_us_;
    return msg;
  }

  // The source's clock jumped (a restart, a new log: see sanity/time_gate.hpp): what was kept on
  // the old time is dropped, the next sample starts afresh.
  void restartOdometry() {
    last_odom_utime_ = next_due_utime_ = -1;
    displacement_m_[0] = displacement_m_[1] = displacement_m_[2] = 0;
    integrated_s_ = 0;
  }
  // Ranges dropped because the compact record could not hold them (measured over 10 s from the
  // broadcast), since the last call.
  int64_t takeRangesNotCarried() { return std::exchange(ranges_not_carried_, 0); }

  void restartRanges() {
    last_range_utime_ = -1;
    ranges_.clear();
  }

 private:
  int id_;
  int64_t period_us_;
  int64_t last_odom_utime_ = -1, last_range_utime_ = -1, next_due_utime_ = -1;
  odometry_t latest_{};
  double displacement_m_[3] = {0, 0, 0};
  double integrated_s_ = 0;
  int64_t ranges_not_carried_ = 0;
  std::vector<uwb_range_t> ranges_;
  std::vector<std::array<double, 3>> tags_;
};

}  // namespace glint::agents
