// Time sanity, per source. Every process runs on message time, so one message whose time is far
// off (a far-future utime, INT64_MAX, a stray log) must not become the time a source is judged
// by: were it kept as the reference, every honest message after it would look "out of order" and
// the output would freeze. A SourceClock therefore keeps the last time it accepted and refuses a
// message too far before or after it, without moving the reference. A source that really jumped
// (a restart, a new log) sends several messages consistent with each other: after
// reaccept_count of them in a row (each within reaccept_tolerance_us of the previous one) the
// clock takes the new time (verdict kRebased: the caller resets what it kept for that source).
//
// Optional: for a live process whose message time is meant to be wall time (a real aircraft's
// clock), a message more than max_wall_skew_us away from the receiver's wall clock is refused too.
// Off by default (0): the simulator's message time starts near 0 µs and runs at --speed, so it
// is not wall time, and logs are replayed long after they were recorded.
//
// The defaults pass clean simulated data (10 Hz states, 50 Hz odometry, 250 ranges/s, runs of any
// length: the reference moves with every accepted message) and refuse a single message more than
// 2 s back or 30 s ahead of its source.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>

namespace glint::sanity {

struct TimeGateParams {
  int64_t max_back_us = 2'000'000;       // a message this far before the reference is refused
  int64_t max_forward_us = 30'000'000;   // ... this far after it (a source silent for longer re-syncs)
  int reaccept_count = 5;                // consistent refused messages before the source is re-based
  int64_t reaccept_tolerance_us = 2'000'000;  // "consistent": each within this of the previous one
  int64_t max_wall_skew_us = 0;          // > 0: also refuse messages this far from the wall clock
};

enum class TimeVerdict { kAccepted, kRebased, kRejected };

struct TimeCheck {
  TimeVerdict verdict = TimeVerdict::kAccepted;
  const char* reason = "";  // why it was refused (empty when accepted)
  bool ok() const { return verdict != TimeVerdict::kRejected; }
  bool rebased() const { return verdict == TimeVerdict::kRebased; }
};

// a - b without overflow, saturated to int64.
inline int64_t saturatingDiff(int64_t a, int64_t b) {
  if (b < 0 && a > std::numeric_limits<int64_t>::max() + b) return std::numeric_limits<int64_t>::max();
  if (b > 0 && a < std::numeric_limits<int64_t>::min() + b) return std::numeric_limits<int64_t>::min();
  return a - b;
}

class SourceClock {
 public:
  // wall_now_us: the receiver's wall clock, only when the wall check applies (see above).
  TimeCheck check(int64_t t_us, const TimeGateParams& p, std::optional<int64_t> wall_now_us = std::nullopt) {
    if (p.max_wall_skew_us > 0 && wall_now_us) {
      const int64_t d = saturatingDiff(t_us, *wall_now_us);
      if (d > p.max_wall_skew_us || d < -p.max_wall_skew_us)
        return {TimeVerdict::kRejected, "message time too far from the receiver's clock"};
    }
    if (!reference_) {
      reference_ = t_us;
      return {};
    }
    const int64_t d = saturatingDiff(t_us, *reference_);
    if (d <= p.max_forward_us && d >= -p.max_back_us) {
      if (t_us > *reference_) reference_ = t_us;
      candidates_ = 0;
      return {};
    }
    // Refused; it may be the start of a real jump.
    if (candidates_ > 0) {
      const int64_t c = saturatingDiff(t_us, candidate_us_);
      candidates_ = (c <= p.reaccept_tolerance_us && c >= -p.reaccept_tolerance_us) ? candidates_ + 1 : 1;
    } else {
      candidates_ = 1;
    }
    candidate_us_ = t_us;
    if (candidates_ >= p.reaccept_count) {
      reference_ = t_us;
      candidates_ = 0;
      ++rebases_;
      return {TimeVerdict::kRebased, ""};
    }
    return {TimeVerdict::kRejected, d > 0 ? "message time jumped ahead of its source's" : "message time jumped back from its source's"};
  }
  std::optional<int64_t> reference() const { return reference_; }
  int64_t rebases() const { return rebases_; }

 private:
  std::optional<int64_t> reference_;
  int64_t candidate_us_ = 0;
  int candidates_ = 0;
  int64_t rebases_ = 0;
};

// One SourceClock per source key (e.g. channel + sender id), with counts.
template <class Key = std::string>
class TimeGate {
 public:
  explicit TimeGate(TimeGateParams params = {}) : params_(params) {}
  TimeCheck check(const Key& source, int64_t t_us, std::optional<int64_t> wall_now_us = std::nullopt) {
    const TimeCheck c = clocks_[source].check(t_us, params_, wall_now_us);
    if (!c.ok()) ++rejected_;
    if (c.rebased()) ++rebased_;
    return c;
  }
  // Time in seconds (the CSV tools): a time that is not finite or beyond ±9·10^12 s is refused.
  TimeCheck checkSeconds(const Key& source, double t_s) {
    if (!(t_s > -9e12 && t_s < 9e12)) {
      ++rejected_;
      return {TimeVerdict::kRejected, "time not finite or beyond any plausible value"};
    }
    return check(source, static_cast<int64_t>(t_s * 1e6));
  }
  const TimeGateParams& params() const { return params_; }
  TimeGateParams& params() { return params_; }
  int64_t rejected() const { return rejected_; }
  int64_t rebased() const { return rebased_; }

 private:
  TimeGateParams params_;
  std::map<Key, SourceClock> clocks_;
  int64_t rejected_ = 0, rebased_ = 0;
};

// The receiver's wall clock in µs since the epoch (for max_wall_skew_us only).
inline int64_t wallClockUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace glint::sanity
