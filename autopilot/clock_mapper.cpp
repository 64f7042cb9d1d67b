#include "autopilot/clock_mapper.hpp"

#include <cmath>

namespace glint::autopilot {

std::optional<int64_t> ClockMapper::map(int64_t device_us, int64_t receive_bus_us) {
  if (has_last_ && device_us <= last_device_us_) {
    const auto reboot_us = static_cast<int64_t>(std::llround(params_.reboot_jump_s * 1e6));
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
    const auto window_us = static_cast<int64_t>(std::llround(params_.window_s * 1e6));
    while (window_.size() > 1 && window_.front().first < device_us - window_us) window_.pop_front();
    bus_us = device_us + window_.front().second;
  }
  if (has_last_ && bus_us <= last_bus_us_) bus_us = last_bus_us_ + 1;  // a new, lower minimum: never back
  has_last_ = true;
  last_device_us_ = device_us;
  last_bus_us_ = bus_us;
  return bus_us;
}

}  // namespace glint::autopilot
