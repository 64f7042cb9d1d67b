// A UWB range as an agent state carries it (carried_range_t, 16 B on the swarm bus) and back.
// carry() is what a sender may put on the bus: it refuses a range whose distance or time the
// compact fields cannot hold, rather than wrap an int32; uncarry() restores the range the
// receiver integrates (distance to the millimetre, time exact). Bounds checked on receipt are in
// message_checks.hpp (checkCarriedRange), as are a range's own (check), which carry() applies.
#pragma once

#include <glint/carried_range_t.hpp>
#include <glint/uwb_range_t.hpp>

#include <cmath>
#include <cstdint>
#include <optional>

#include "sanity/bounds.hpp"
#include "sanity/message_checks.hpp"

namespace glint::sanity {

// The range as carried by a state stamped state_utime; nullopt when it does not fit: a range its
// own check refuses (the distance not in (0, 1000] m, an id or tag beyond the bounds), or one
// measured more than 10 s from the state.
inline std::optional<glint::carried_range_t> carry(const glint::uwb_range_t& r, int64_t state_utime) {
  if (*check(r) || !utimeHolds(state_utime)) return std::nullopt;
  const int64_t age_us = state_utime - r.utime;
  if (age_us > bounds::kRangeInStateSkewUs || age_us < -bounds::kRangeInStateSkewUs) return std::nullopt;
  glint::carried_range_t c{};
  c.age_us = static_cast<int32_t>(age_us);
  c.initiator_id = static_cast<int16_t>(r.initiator_id);
  c.responder_id = static_cast<int16_t>(r.responder_id);
  const long mm = std::lround(r.range_m * 1000.0);
  c.range_mm = static_cast<int32_t>(mm < bounds::kCarriedRangeMinMm ? bounds::kCarriedRangeMinMm : mm);
  c.initiator_tag = static_cast<int16_t>(r.initiator_tag);
  c.responder_tag = static_cast<int16_t>(r.responder_tag);
  return c;
}

// The range a carried record stands for; sender_id is the state's sender.
inline glint::uwb_range_t uncarry(const glint::carried_range_t& c, int64_t state_utime, int32_t sender_id) {
  glint::uwb_range_t r{};
  r.utime = state_utime - c.age_us;
  r.sender_id = sender_id;
  r.initiator_id = c.initiator_id;
  r.responder_id = c.responder_id;
  r.range_m = c.range_mm * 1e-3;
  r.initiator_tag = c.initiator_tag;
  r.responder_tag = c.responder_tag;
  return r;
}

}  // namespace glint::sanity
