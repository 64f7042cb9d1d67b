// A device's own clock onto the bus clock (header-only, no LCM: the autopilot bridge and the UWB
// driver share it). An autopilot stamps its telemetry with its time since
// boot (ms in a u32, or µs); a UWB module with a drifting, wrapping u32 ms counter. glint's
// messages carry the bus clock (the hosts' synchronised wall clock on aircraft, simulation time
// under the simulator), so every device time is mapped before it is published.
#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

namespace glint::sanity {

// A duration in seconds as whole µs (rounded).
inline int64_t secondsToUs(double s) { return static_cast<int64_t>(std::llround(s * 1e6)); }

// A wrapping u32 counter (ms or any unit) as a 64-bit count that keeps rising across wraps.
class WrapUnwrapper {
 public:
  uint64_t unwrap(uint32_t raw) {
    if (has_last_) {
      if (raw < last_ && last_ - raw > 0x80000000u) wraps_ += 1;  // wrapped forward
      else if (raw > last_ && raw - last_ > 0x80000000u && wraps_ > 0) return (wraps_ - 1) * 0x100000000ull + raw;  // late, before the wrap
    }
    last_ = raw;
    has_last_ = true;
    return wraps_ * 0x100000000ull + raw;
  }
  void reset() { has_last_ = false; wraps_ = 0; }

 private:
  uint32_t last_ = 0;
  uint64_t wraps_ = 0;
  bool has_last_ = false;
};

enum class ClockMode {
  // The bus clock is this host's: a device time maps to the host's receive time of its
  // lowest-latency sample over a sliding window (which follows a drifting device clock), plus
  // the device time elapsed since. For real aircraft (the hosts' clocks synchronised).
  kHost,
  // The bus clock is the device's own plus a fixed offset: a simulator whose emulated devices
  // run on simulation time (as PX4 SITL in lockstep), or a log replayed on its own clock.
  kDevice,
};

struct ClockMapperParams {
  ClockMode mode = ClockMode::kHost;
  int64_t device_offset_us = 0;   // kDevice: bus = device + this
  double window_s = 10.0;         // kHost: the minimum-latency window (device time)
  double reboot_jump_s = 1.0;     // device time going back by more than this: a reboot, start afresh
};

// Maps device times (µs, unwrapped, rising apart from a reboot) onto the bus clock; the mapped
// times strictly increase. A sample whose device time does not advance is refused (nullopt); a
// jump back by more than reboot_jump_s is a reboot: the map starts afresh (counted).
class ClockMapper {
 public:
  explicit ClockMapper(ClockMapperParams params = {}) : params_(params) {}

  // device_us: the device's time of the sample; receive_bus_us: the bus clock when it arrived
  // (used in kHost mode only).
  std::optional<int64_t> map(int64_t device_us, int64_t receive_bus_us);

  int64_t resets() const { return resets_; }          // reboots seen
  int64_t refused() const { return refused_; }        // samples whose time did not advance
  // kHost: the current offset bus - device, µs (0 before the first sample).
  int64_t offsetUs() const { return window_.empty() ? params_.device_offset_us : window_.front().second; }

 private:
  ClockMapperParams params_;
  std::deque<std::pair<int64_t, int64_t>> window_;  // (device_us, offset_us), offsets increasing
  bool has_last_ = false;
  int64_t last_device_us_ = 0;
  int64_t last_bus_us_ = 0;
  int64_t resets_ = 0, refused_ = 0;
};

inline std::optional<int64_t> ClockMapper::map(int64_t device_us, int64_t receive_bus_us) {
  if (has_last_ && device_us <= last_device_us_) {
    const auto reboot_us = secondsToUs(params_.reboot_jump_s);
    if (last_device_us_ - device_us <= reboot_us) {
      ++refused_;
      return std::nullopt;
    }
    ++resets_;
    window_.clear();
    has_last_ = false;  // the device's new epoch: bus time may go back as far as it honestly did
  }
  int64_t bus_us = device_us + params_.device_offset_us;
  if (params_.mode == ClockMode::kHost) {
    // Sliding minimum of (receive - device) over the window: the sample that waited least in
    // buffers and links tells the offset best; old minima leave so a drifting clock is followed.
    const int64_t offset = receive_bus_us - device_us;
    while (!window_.empty() && window_.back().second >= offset) window_.pop_back();
    window_.emplace_back(device_us, offset);
    const auto window_us = secondsToUs(params_.window_s);
    while (window_.size() > 1 && window_.front().first < device_us - window_us) window_.pop_front();
    bus_us = device_us + window_.front().second;
  }
  if (has_last_ && bus_us <= last_bus_us_) bus_us = last_bus_us_ + 1;  // a new, lower minimum: never back
  has_last_ = true;
  last_device_us_ = device_us;
  last_bus_us_ = bus_us;
  return bus_us;
}

}  // namespace glint::sanity
