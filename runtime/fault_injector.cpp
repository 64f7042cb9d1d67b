#include "runtime/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace glint::runtime {

namespace {
bool isHeartbeat(const std::string& channel) { return channel.rfind("STATUS_", 0) == 0; }

bool inAny(const std::vector<TimeWindow>& windows, int64_t utime) {
  return std::any_of(windows.begin(), windows.end(), [utime](const TimeWindow& w) { return w.contains(utime); });
}

// The latest utime a clock error is applied to (2100-01-01, the bounds table's): beyond it the
// message is refused on receipt anyway, and the addition cannot overflow.
constexpr int64_t kMaxStampUtime = 4102444800LL * 1000000LL;
}  // namespace

FaultInjector::FaultInjector(FaultSpec spec) : spec_(std::move(spec)), rng_(spec_.seed) {
  if (const std::string why = checkFaultSpec(spec_); !why.empty()) throw BusError("fault injection: " + why);
  if (spec_.burst_loss > 0) {
    // Mean burst length L = 1 / P(bad -> good); long-run loss q = P(good -> bad) / (P(good -> bad) + 1/L).
    burst_leave_ = 1.0 / spec_.burst_length;
    burst_enter_ = spec_.burst_loss * burst_leave_ / (1.0 - spec_.burst_loss);  // <= 1: checkFaultSpec
  }
  try {
    clock_channels_ = std::regex(spec_.clock_channels, std::regex::ECMAScript);
  } catch (const std::regex_error&) {
    throw BusError("fault injection: --clock-channels '" + spec_.clock_channels + "' is not a regular expression");
  }
}

bool FaultInjector::peekUtime(const void* data, uint32_t size, int64_t* utime) {
  if (size < 16) return false;
  const auto* b = static_cast<const uint8_t*>(data) + 8;
  uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v = (v << 8) | b[k];
  *utime = static_cast<int64_t>(v);
  return true;
}

double FaultInjector::uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

double FaultInjector::normal() {
  // Box-Muller from our own uniforms: the same numbers with every standard library.
  const double u1 = 1.0 - uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

bool FaultInjector::drawLoss() {
  bool lost = false;
  if (spec_.burst_loss > 0) {
    in_burst_ = in_burst_ ? uniform() >= burst_leave_ : uniform() < burst_enter_;
    if (in_burst_) {
      ++counts_.burst_lost;
      lost = true;
    }
  }
  if (spec_.loss > 0 && uniform() < spec_.loss && !lost) {
    ++counts_.lost;
    lost = true;
  }
  return lost;
}

void FaultInjector::hold(int64_t due_us, const std::string& channel, const void* data, uint32_t size,
                         const std::shared_ptr<const Delivery>& deliver) {
  const auto* b = static_cast<const uint8_t*>(data);
  Held h{due_us, next_order_++, channel, std::vector<uint8_t>(b, b + size), deliver};
  held_.emplace(std::make_pair(h.due_us, h.order), std::move(h));
  counts_.held_now = static_cast<int64_t>(held_.size());
}

void FaultInjector::deliverNow(const Delivery& deliver, const void* data, uint32_t size, const std::string& channel) {
  ++counts_.delivered;
  deliver(data, size, channel);
}

void FaultInjector::releaseDue() {
  // Taken out before delivering: a handler may publish, and on a log that loops back here.
  while (!held_.empty() && held_.begin()->first.first <= now_us_) {
    Held h = std::move(held_.begin()->second);
    held_.erase(held_.begin());
    counts_.held_now = static_cast<int64_t>(held_.size());
    deliverNow(*h.deliver, h.bytes.data(), static_cast<uint32_t>(h.bytes.size()), h.channel);
  }
}

void FaultInjector::onReceive(const std::string& channel, const void* data, uint32_t size,
                              const std::shared_ptr<const Delivery>& deliver) {
  if (isHeartbeat(channel) || !spec_.networkFaults()) return (*deliver)(data, size, channel);
  ++counts_.seen;
  int64_t utime = -1;
  const bool has_time = peekUtime(data, size, &utime);
  if (has_time && utime > now_us_) now_us_ = utime;  // a bogus future utime only shortens delays
  releaseDue();
  std::unique_ptr<Held> behind = std::move(reorder_slot_);  // delivered after this message's fate

  if (has_time && inAny(spec_.partition, utime)) {
    ++counts_.partitioned;
  } else if (!drawLoss()) {
    const bool dup = spec_.duplicate > 0 && uniform() < spec_.duplicate;
    if (dup) ++counts_.duplicated;
    if (spec_.delay_ms > 0 || spec_.jitter_ms > 0) {
      for (int copy = 0; copy < (dup ? 2 : 1); ++copy) {
        const double d_ms = std::max(0.0, spec_.delay_ms + spec_.jitter_ms * normal());
        ++counts_.delayed;
        hold(std::max<int64_t>(now_us_, 0) + std::llround(d_ms * 1000.0), channel, data, size, deliver);
      }
      releaseDue();  // a zero delay drawn: at once
    } else if (spec_.reorder > 0 && uniform() < spec_.reorder && !behind) {
      ++counts_.reordered;
      const auto* b = static_cast<const uint8_t*>(data);
      reorder_slot_ = std::make_unique<Held>(Held{now_us_, 0, channel, std::vector<uint8_t>(b, b + size), deliver});
      if (dup) deliverNow(*deliver, data, size, channel);
    } else {
      deliverNow(*deliver, data, size, channel);
      if (dup) deliverNow(*deliver, data, size, channel);
    }
  }
  if (behind) deliverNow(*behind->deliver, behind->bytes.data(), static_cast<uint32_t>(behind->bytes.size()), behind->channel);
}

void FaultInjector::flush() {
  if (reorder_slot_) {
    const std::unique_ptr<Held> h = std::move(reorder_slot_);
    deliverNow(*h->deliver, h->bytes.data(), static_cast<uint32_t>(h->bytes.size()), h->channel);
  }
  if (!held_.empty()) now_us_ = std::max(now_us_, std::prev(held_.end())->first.first);
  releaseDue();
}

bool FaultInjector::allowSend(const std::string& channel, const void* data, uint32_t size) {
  if (spec_.mute.empty() || isHeartbeat(channel)) return true;
  int64_t utime = -1;
  if (!peekUtime(data, size, &utime) || !inAny(spec_.mute, utime)) return true;
  ++counts_.muted;
  return false;
}

bool FaultInjector::clockApplies(const std::string& channel) {
  auto it = clock_applies_.find(channel);
  if (it == clock_applies_.end()) it = clock_applies_.emplace(channel, std::regex_match(channel, clock_channels_)).first;
  return it->second;
}

int64_t FaultInjector::stamp(const std::string& channel, int64_t utime) {
  if (!spec_.clockFaults() || utime < 0 || utime > kMaxStampUtime || !clockApplies(channel)) return utime;
  ++counts_.skewed;
  return utime + std::llround(spec_.clock_offset_ms * 1000.0 + spec_.clock_drift_ppm * 1e-6 * static_cast<double>(utime));
}

std::string FaultInjector::summary() const {
  const FaultCounts& c = counts_;
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "faults: of %lld received lost %lld (burst %lld), partitioned %lld, delayed %lld, duplicated %lld, "
                "reordered %lld, held %lld; muted %lld sent; clock-restamped %lld",
                static_cast<long long>(c.seen), static_cast<long long>(c.lost), static_cast<long long>(c.burst_lost),
                static_cast<long long>(c.partitioned), static_cast<long long>(c.delayed),
                static_cast<long long>(c.duplicated), static_cast<long long>(c.reordered),
                static_cast<long long>(c.held_now), static_cast<long long>(c.muted), static_cast<long long>(c.skewed));
  return buf;
}

}  // namespace glint::runtime
