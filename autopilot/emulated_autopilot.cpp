#include "autopilot/emulated_autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/rotation.hpp"
#include "sanity/clock_mapper.hpp"

namespace glint::autopilot {

namespace mav = glint::mavlink;

namespace {

constexpr int64_t kHeartbeatPeriodUs = 1'000'000;
// PX4's offboard signal: setpoints at >= 2 Hz, i.e. this many in the last second, the last fresh.
constexpr int kStreamMinSetpoints = 3;
constexpr int64_t kStreamWindowUs = 1'000'000;
constexpr int64_t kStreamFreshUs = 500'000;
constexpr std::size_t kStreamKept = 32;
constexpr float kForceDisarmMagic = 21196.0f;  // COMPONENT_ARM_DISARM param2: force, even in the air
constexpr double kInAirHeightM = 0.1;          // above this (and armed) the vehicle flies
// The downward range finder: 1 cm to 40 m, as a typical lidar (TFmini/LW20 class).
constexpr uint16_t kRangeMinCm = 1, kRangeMaxCm = 4000;

bool finite3(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// A float command parameter that must be a small whole number (a mode number): -1 when it is not.
long wholeParam(float p) {
  if (!std::isfinite(p) || p < 0.0f || p > 255.0f || std::nearbyint(p) != p) return -1;
  return std::lround(p);
}

}  // namespace

EmulatedAutopilot::EmulatedAutopilot(const EmulatedAutopilotConfig& config)
    : config_(config), encoder_(config.sysid, config.compid), parser_([this](const mav::Frame& f) { onFrame(f); }) {
  if (config.sysid == 0) throw std::invalid_argument("emulated autopilot: sysid 0 is the broadcast id (1..255)");
  if (config.compid == 0) throw std::invalid_argument("emulated autopilot: compid 0 is the broadcast id (1..255)");
  if (!(config.offboard_loss_s > 0.0 && config.offboard_loss_s <= 60.0))
    throw std::invalid_argument("emulated autopilot: offboard_loss_s must be in (0, 60] s");
  if (!(config.guided_timeout_s > 0.0 && config.guided_timeout_s <= 60.0))
    throw std::invalid_argument("emulated autopilot: guided_timeout_s must be in (0, 60] s");
  const uint32_t initial = config.initial_mode.value_or(config.kind == AutopilotKind::kPx4 ? px4::kPosition
                                                                                          : ardupilot::kLoiter);
  if (!knownMode(initial))
    throw std::invalid_argument("emulated autopilot: initial_mode " + std::to_string(initial) +
                                " is not a mode this flavour emulates");
  custom_mode_ = initial;
  armed_ = config.armed;
  now_utime_ = config.boot_utime;
}

// ---- inputs ----

void EmulatedAutopilot::onBytes(const uint8_t* data, std::size_t length, int64_t now_utime) {
  now_utime_ = now_utime;
  if (data != nullptr && length > 0) parser_.feed(data, length);
  counters_.crc_errors = parser_.counts().crc_errors;
}

void EmulatedAutopilot::onFrame(const mav::Frame& frame) {
  // Its first contact: the HEARTBEAT is due at once. A vehicle that beats to a fixed port (PX4
  // SITL) would have had one on its way already; this one knows where to send only now.
  if (++counters_.frames_in == 1) next_heartbeat_utime_ = now_utime_;
  switch (frame.msgid) {
    case mav::Heartbeat::kId: ++counters_.heartbeats_in; break;
    case mav::CommandLong::kId: onCommand(frame, frame.as<mav::CommandLong>()); break;
    case mav::SetPositionTargetLocalNed::kId: onSetpoint(frame.as<mav::SetPositionTargetLocalNed>()); break;
    default: break;  // what an autopilot does not take from a companion (its own telemetry echoed, ...)
  }
}

void EmulatedAutopilot::onCommand(const mav::Frame& frame, const mav::CommandLong& cmd) {
  // Addressed to it: its system (or every system) and its component (or every component).
  if (cmd.target_system != config_.sysid && cmd.target_system != 0) return;
  if (cmd.target_component != config_.compid && cmd.target_component != 0) return;
  ++counters_.commands;
  uint8_t result = mav::mav_result::kUnsupported;
  if (cmd.command == mav::mav_cmd::kDoSetMode) result = setMode(cmd);
  else if (cmd.command == mav::mav_cmd::kComponentArmDisarm) result = armDisarm(cmd);
  mav::CommandAck ack;
  ack.command = cmd.command;
  ack.result = result;
  ack.target_system = frame.sysid;
  ack.target_component = frame.compid;
  queue(ack);
}

uint8_t EmulatedAutopilot::setMode(const mav::CommandLong& cmd) {
  const long base_mode = wholeParam(cmd.param1), p2 = wholeParam(cmd.param2), p3 = wholeParam(cmd.param3);
  const bool px4_flavour = config_.kind == AutopilotKind::kPx4;
  uint32_t wanted = 0;
  bool readable = base_mode >= 0 && (base_mode & mav::mav_mode_flag::kCustomModeEnabled) != 0 && p2 >= 0;
  if (readable) {
    if (px4_flavour) {
      readable = p3 >= 0;
      wanted = px4::customMode(static_cast<uint32_t>(p2), static_cast<uint32_t>(std::max(p3, 0L)));
    } else {
      wanted = static_cast<uint32_t>(p2);
    }
  }
  if (!readable || !knownMode(wanted)) {
    ++counters_.mode_switches_refused;
    statusText(mav::mav_severity::kWarning, "Mode change rejected: unsupported mode");
    // PX4 refuses a transition it cannot make as temporarily rejected; ArduPilot's set_mode fails.
    return px4_flavour ? mav::mav_result::kTemporarilyRejected : mav::mav_result::kFailed;
  }
  if (px4_flavour && wanted == px4::kOffboard && custom_mode_ != px4::kOffboard && !streamRunning()) {
    ++counters_.mode_switches_refused;
    statusText(mav::mav_severity::kCritical, "Switching to Offboard rejected: no offboard signal");
    return mav::mav_result::kTemporarilyRejected;
  }
  enterMode(wanted);
  return mav::mav_result::kAccepted;
}

uint8_t EmulatedAutopilot::armDisarm(const mav::CommandLong& cmd) {
  if (cmd.param1 == 1.0f) {
    armed_ = true;
    return mav::mav_result::kAccepted;
  }
  if (cmd.param1 != 0.0f) return mav::mav_result::kDenied;  // neither arm (1) nor disarm (0)
  if (inAir() && cmd.param2 != kForceDisarmMagic) {
    statusText(mav::mav_severity::kCritical, "Disarming denied: not landed");
    return mav::mav_result::kDenied;
  }
  if (armed_) hold();  // motors off: whatever it flew, it no longer follows
  armed_ = false;
  return mav::mav_result::kAccepted;
}

void EmulatedAutopilot::onSetpoint(const mav::SetPositionTargetLocalNed& sp) {
  namespace m = mav::position_target_mask;
  // Velocity and yaw rate only: position, acceleration and yaw ignored, velocity used; the yaw
  // rate may be ignored too (then zero).
  constexpr uint16_t kMustIgnore = m::kIgnoreX | m::kIgnoreY | m::kIgnoreZ | m::kIgnoreAx | m::kIgnoreAy |
                                   m::kIgnoreAz | m::kIgnoreYaw;
  constexpr uint16_t kMustUse = m::kIgnoreVx | m::kIgnoreVy | m::kIgnoreVz;
  const bool use_yaw_rate = (sp.type_mask & m::kIgnoreYawRate) == 0;
  const Vec3 vel_ned{sp.vx, sp.vy, sp.vz};
  const bool addressed = sp.target_system == config_.sysid &&
                         (sp.target_component == config_.compid || sp.target_component == 0);
  if (!addressed || sp.coordinate_frame != mav::mav_frame::kLocalNed || (sp.type_mask & kMustIgnore) != kMustIgnore ||
      (sp.type_mask & kMustUse) != 0 || !finite3(vel_ned) || (use_yaw_rate && !std::isfinite(sp.yaw_rate))) {
    ++counters_.setpoints_ignored;
    return;
  }
  ++counters_.setpoints_received;
  last_setpoint_utime_ = now_utime_;
  setpoint_utimes_.push_back(now_utime_);
  // The last second's, at most a few dozen: the check needs three, a flood must not grow it.
  while (!setpoint_utimes_.empty() &&
         (setpoint_utimes_.front() <= now_utime_ - kStreamWindowUs || setpoint_utimes_.size() > kStreamKept))
    setpoint_utimes_.pop_front();
  if (!externalControl() || !armed_) return;  // only the stream check sees it
  Setpoint applied;
  applied.utime = now_utime_;
  applied.vel_L_mps = nedToL(vel_ned);
  applied.yaw_rate_L_radps = use_yaw_rate ? -static_cast<double>(sp.yaw_rate) : 0.0;  // NED z down -> L z up
  applied_ = applied;
  ++counters_.setpoints_applied;
  last_applied_utime_ = now_utime_;
  holding_ = false;
}

void EmulatedAutopilot::onSample(const VehicleSample& s, int64_t now_utime) {
  now_utime_ = now_utime;
  if (!finite3(s.vel_L_mps) || !std::isfinite(s.height_m) || !std::isfinite(s.roll_rad) ||
      !std::isfinite(s.pitch_rad) || !std::isfinite(s.yaw_rad) || !std::isfinite(s.yaw_rate_radps)) {
    ++counters_.samples_ignored;
    return;
  }
  const Vec3 vel_ned = lToNed(s.vel_L_mps);
  // Local position: the integral of the velocity, from the floor below the first sample (the
  // origin an autopilot's estimator takes where it booted).
  if (!position_ned_m_) {
    position_ned_m_ = Vec3{0.0, 0.0, -s.height_m};
  } else if (last_sample_utime_ && now_utime > *last_sample_utime_) {
    const double dt_s = 1e-6 * static_cast<double>(now_utime - *last_sample_utime_);
    for (int k = 0; k < 3; ++k) (*position_ned_m_)[k] += vel_ned[k] * dt_s;
  }
  last_sample_utime_ = now_utime;
  height_m_ = s.height_m;
  const uint32_t t_ms = timeBootMs(now_utime);

  mav::DistanceSensor d;
  d.time_boot_ms = t_ms;
  d.min_distance = kRangeMinCm;
  d.max_distance = kRangeMaxCm;
  const double tilt = std::cos(s.roll_rad) * std::cos(s.pitch_rad);
  const double range_cm = tilt > 1e-3 ? 100.0 * downwardRangeFromHeight(s.height_m, s.roll_rad, s.pitch_rad) : 1e9;
  d.current_distance = static_cast<uint16_t>(std::clamp(std::llround(std::min(range_cm, 1e9)),
                                                        static_cast<long long>(kRangeMinCm),
                                                        static_cast<long long>(kRangeMaxCm)));
  d.type = mav::mav_distance_sensor::kLaser;
  d.orientation = mav::mav_sensor_orientation::kPitch270;
  d.covariance = 255;  // unknown
  queue(d);

  const EulerRad e = lToNed(EulerRad{s.roll_rad, s.pitch_rad, s.yaw_rad});
  mav::Attitude a;
  a.time_boot_ms = t_ms;
  a.roll = static_cast<float>(e.roll);
  a.pitch = static_cast<float>(e.pitch);
  a.yaw = static_cast<float>(geometry::wrapAngle(e.yaw));
  // The body rates that give the Euler yaw rate with no pitch rate (q = 0) and no roll rate.
  a.yawspeed = static_cast<float>(bodyYawRateFrd(e.roll, e.pitch, -s.yaw_rate_radps));
  queue(a);

  mav::LocalPositionNed p;
  p.time_boot_ms = t_ms;
  p.x = static_cast<float>((*position_ned_m_)[0]);
  p.y = static_cast<float>((*position_ned_m_)[1]);
  p.z = static_cast<float>((*position_ned_m_)[2]);
  p.vx = static_cast<float>(vel_ned[0]);
  p.vy = static_cast<float>(vel_ned[1]);
  p.vz = static_cast<float>(vel_ned[2]);
  queue(p);
}

void EmulatedAutopilot::tick(int64_t now_utime) {
  now_utime_ = now_utime;
  failsafeChecks();
  if (!next_heartbeat_utime_) next_heartbeat_utime_ = now_utime;
  if (now_utime < *next_heartbeat_utime_) return;
  sendHeartbeatAndStatus();
  // On the 1 Hz grid from the first tick; a long gap sends once, not a burst.
  while (*next_heartbeat_utime_ <= now_utime) *next_heartbeat_utime_ += kHeartbeatPeriodUs;
}

void EmulatedAutopilot::pilotSetMode(uint32_t custom_mode) {
  if (!knownMode(custom_mode))
    throw std::invalid_argument("pilotSetMode: " + std::to_string(custom_mode) + " is not a mode this flavour emulates");
  enterMode(custom_mode);
}

// ---- state ----

bool EmulatedAutopilot::inAir() const { return armed_ && (!height_m_ || *height_m_ > kInAirHeightM); }

bool EmulatedAutopilot::externalControl() const {
  return config_.kind == AutopilotKind::kPx4 ? custom_mode_ == px4::kOffboard : custom_mode_ == ardupilot::kGuided;
}

bool EmulatedAutopilot::streamRunning() const {
  if (!last_setpoint_utime_ || now_utime_ - *last_setpoint_utime_ > kStreamFreshUs) return false;
  const auto recent = std::count_if(setpoint_utimes_.begin(), setpoint_utimes_.end(),
                                    [this](int64_t t) { return t > now_utime_ - kStreamWindowUs && t <= now_utime_; });
  return recent >= kStreamMinSetpoints;
}

bool EmulatedAutopilot::knownMode(uint32_t m) const {
  if (config_.kind == AutopilotKind::kPx4) return m == px4::kPosition || m == px4::kHold || m == px4::kOffboard;
  return m == ardupilot::kStabilize || m == ardupilot::kGuided || m == ardupilot::kLoiter || m == ardupilot::kBrake;
}

void EmulatedAutopilot::enterMode(uint32_t custom_mode) {
  const bool was_external = externalControl();
  custom_mode_ = custom_mode;
  if (was_external && !externalControl()) hold();
  if (!was_external && externalControl()) holding_ = true;  // it holds until the first setpoint
}

void EmulatedAutopilot::hold() {
  if (holding_) return;
  Setpoint h;
  h.utime = now_utime_;
  h.hold = true;
  applied_ = h;
  holding_ = true;
}

void EmulatedAutopilot::failsafeChecks() {
  if (config_.kind == AutopilotKind::kPx4) {
    if (custom_mode_ != px4::kOffboard) return;
    if (last_setpoint_utime_ && now_utime_ - *last_setpoint_utime_ <= sanity::secondsToUs(config_.offboard_loss_s)) return;
    ++counters_.failsafes;
    enterMode(px4::kHold);
    statusText(mav::mav_severity::kWarning, "Failsafe: offboard signal lost, switching to Hold");
    return;
  }
  // ArduCopter GUIDED: a velocity target lasts guided_timeout_s, then the vehicle stops in GUIDED.
  if (custom_mode_ != ardupilot::kGuided || holding_ || !last_applied_utime_) return;
  if (now_utime_ - *last_applied_utime_ <= sanity::secondsToUs(config_.guided_timeout_s)) return;
  ++counters_.failsafes;
  hold();
}

// ---- outputs ----

void EmulatedAutopilot::sendHeartbeatAndStatus() {
  mav::Heartbeat hb;
  hb.type = mav::mav_type::kQuadrotor;
  hb.autopilot = config_.kind == AutopilotKind::kPx4 ? mav::mav_autopilot::kPx4 : mav::mav_autopilot::kArdupilotMega;
  hb.base_mode = mav::mav_mode_flag::kCustomModeEnabled;
  if (armed_) hb.base_mode |= mav::mav_mode_flag::kSafetyArmed;
  hb.custom_mode = custom_mode_;
  hb.system_status = mav::mav_state::kActive;
  queue(hb);

  mav::SysStatus st;
  st.load = 250;               // 25 % CPU, in 0.1 %
  st.voltage_battery = 16000;  // mV: a 4S pack
  st.current_battery = -1;     // not measured
  st.battery_remaining = -1;   // not estimated
  st.errors_comm = static_cast<uint16_t>(std::min<uint64_t>(parser_.counts().crc_errors, 65535));
  queue(st);

  mav::ExtendedSysState ex;
  ex.landed_state = inAir() ? mav::mav_landed_state::kInAir : mav::mav_landed_state::kOnGround;
  queue(ex);
}

void EmulatedAutopilot::statusText(uint8_t severity, const char* text) {
  mav::StatusText t;
  t.severity = severity;
  t.setText(text);
  queue(t);
}

uint32_t EmulatedAutopilot::timeBootMs(int64_t utime) const {
  const int64_t ms = (utime - config_.boot_utime) / 1000;
  return ms <= 0 ? 0u : static_cast<uint32_t>(ms & 0xFFFFFFFFll);  // wraps after 49.7 days, as MAVLink's
}

std::optional<Setpoint> EmulatedAutopilot::takeAppliedSetpoint() {
  std::optional<Setpoint> s;
  s.swap(applied_);
  return s;
}

std::vector<std::vector<uint8_t>> EmulatedAutopilot::takeFrames() {
  std::vector<std::vector<uint8_t>> frames;
  frames.swap(out_);
  return frames;
}

}  // namespace glint::autopilot
