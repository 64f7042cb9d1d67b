#include "autopilot/bridge.hpp"

#include <algorithm>
#include <cmath>

namespace glint::autopilot {

using sanity::secondsToUs;

namespace {


std::string commandName(uint16_t command) {
  switch (command) {
    case mavlink::mav_cmd::kDoSetMode: return "DO_SET_MODE";
    case mavlink::mav_cmd::kComponentArmDisarm: return "COMPONENT_ARM_DISARM";
    default: return "COMMAND_" + std::to_string(command);
  }
}

std::string resultName(uint8_t result) {
  switch (result) {
    case mavlink::mav_result::kAccepted: return "ACCEPTED";
    case mavlink::mav_result::kTemporarilyRejected: return "TEMPORARILY_REJECTED";
    case mavlink::mav_result::kDenied: return "DENIED";
    case mavlink::mav_result::kUnsupported: return "UNSUPPORTED";
    case mavlink::mav_result::kFailed: return "FAILED";
    case mavlink::mav_result::kInProgress: return "IN_PROGRESS";
    default: return "RESULT_" + std::to_string(result);
  }
}

std::string px4ModeName(uint32_t custom) {
  static const char* kMain[] = {"MODE_0", "MANUAL", "ALTCTL", "POSCTL", "AUTO", "ACRO", "OFFBOARD", "STABILIZED"};
  static const char* kAuto[] = {"", "READY", "TAKEOFF", "LOITER", "MISSION", "RTL", "LAND"};
  const uint32_t main = px4::mainMode(custom), sub = px4::subMode(custom);
  if (main >= 8) return "MODE_" + std::to_string(main);
  std::string name = kMain[main];
  if (main == px4::kMainAuto && sub >= 1 && sub <= 6) name += std::string(".") + kAuto[sub];
  return name;
}

std::string ardupilotModeName(uint32_t custom) {
  switch (custom) {
    case 0: return "STABILIZE";
    case 1: return "ACRO";
    case 2: return "ALT_HOLD";
    case 3: return "AUTO";
    case 4: return "GUIDED";
    case 5: return "LOITER";
    case 6: return "RTL";
    case 9: return "LAND";
    case 16: return "POSHOLD";
    case 17: return "BRAKE";
    default: return "MODE_" + std::to_string(custom);
  }
}

bool isAutopilotHeartbeat(const mavlink::Heartbeat& hb) {
  return hb.autopilot != mavlink::mav_autopilot::kInvalid && hb.type != mavlink::mav_type::kGcs &&
         hb.type != mavlink::mav_type::kOnboardController;
}

}  // namespace

const char* stateName(BridgeState s) {
  switch (s) {
    case BridgeState::kWaitingForAutopilot: return "waiting";
    case BridgeState::kStreaming: return "streaming";
    case BridgeState::kRequestingOffboard: return "requesting";
    case BridgeState::kOffboard: return "offboard";
    case BridgeState::kHolding: return "holding";
    case BridgeState::kReleased: return "released";
    case BridgeState::kRefused: return "refused";
    case BridgeState::kLost: return "lost";
  }
  return "?";
}

AutopilotBridge::AutopilotBridge(BridgeConfig config)
    : config_(std::move(config)),
      encoder_(config_.own_sysid, config_.own_compid),
      parser_([this](const mavlink::Frame& f) { onFrame(f); }),
      telemetry_(config_.telemetry) {
  if (config_.signing) encoder_.enableSigning(*config_.signing);
  if (config_.verification) parser_.enableVerification(*config_.verification);
  target_sysid_ = config_.target_sysid;
  if (target_sysid_ != 0) telemetry_.setSystem(target_sysid_);
}

void AutopilotBridge::onBytes(const uint8_t* data, std::size_t length, int64_t now_us, int64_t receive_bus_us) {
  counts_.bytes_in += static_cast<int64_t>(length);
  now_us_ = now_us;
  receive_bus_us_ = receive_bus_us;
  parser_.feed(data, length);
}

void AutopilotBridge::onFrame(const mavlink::Frame& frame) {
  if (frame.msgid == mavlink::Heartbeat::kId) {
    const auto hb = frame.as<mavlink::Heartbeat>();
    if (!isAutopilotHeartbeat(hb)) return;  // a ground station or another companion
    if (target_sysid_ == 0) {
      target_sysid_ = frame.sysid;
      target_compid_ = frame.compid;
      telemetry_.setSystem(target_sysid_);
    }
    if (frame.sysid == target_sysid_) onHeartbeat(frame);
    return;
  }
  if (target_sysid_ == 0 || frame.sysid != target_sysid_) return;
  switch (frame.msgid) {
    case mavlink::CommandAck::kId:
      onAck(frame.as<mavlink::CommandAck>());
      return;
    case mavlink::StatusText::kId: {
      const auto t = frame.as<mavlink::StatusText>();
      texts_.emplace_back(t.textView());
      if (texts_.size() > 20) texts_.erase(texts_.begin());
      return;
    }
    default: break;
  }
  auto sample = telemetry_.onFrame(frame, receive_bus_us_);
  // No odometry from an autopilot not heard or lost: the estimators see the aircraft go stale.
  if (sample && heard_ && state_ != BridgeState::kLost) odometry_.push_back(*sample);
}

void AutopilotBridge::onHeartbeat(const mavlink::Frame& frame) {
  const auto hb = frame.as<mavlink::Heartbeat>();
  last_heartbeat_us_ = now_us_;
  heard_ = true;
  armed_ = (hb.base_mode & mavlink::mav_mode_flag::kSafetyArmed) != 0;
  custom_mode_ = hb.custom_mode;
  if (state_ == BridgeState::kWaitingForAutopilot) state_ = BridgeState::kStreaming;
  if (state_ == BridgeState::kLost) {
    // Back: what it does now decides. Out of offboard after being in it (a reboot, a failsafe
    // while silent) means the vehicle was taken: the bridge does not take it back.
    const bool was_engaged = state_before_lost_ == BridgeState::kOffboard || state_before_lost_ == BridgeState::kHolding;
    state_ = state_before_lost_;
    if (was_engaged && !isOffboardMode(custom_mode_) && !isHoldMode(custom_mode_)) {
      state_ = BridgeState::kReleased;
      ++counts_.releases;
    }
    notice_ = "autopilot heard again (" + modeName() + ")";
  }
  if (isOffboardMode(custom_mode_)) {
    if (state_ != BridgeState::kOffboard) notice_ = "in " + modeName() + ": following glint's setpoints";
    state_ = BridgeState::kOffboard;
    if (requested_mode_ && *requested_mode_ == offboardMode()) {
      requested_mode_.reset();
      attempts_ = 0;
    }
    return;
  }
  if (state_ == BridgeState::kOffboard) {
    if (requested_mode_ && *requested_mode_ == holdMode() && isHoldMode(custom_mode_)) {
      state_ = BridgeState::kHolding;
      requested_mode_.reset();
      attempts_ = 0;
      return;
    }
    state_ = BridgeState::kReleased;
    ++counts_.releases;
    requested_mode_.reset();
    notice_ = "vehicle left offboard (now " + modeName() +
              "): the pilot or a failsafe has it; the bridge will not ask for it again";
  } else if (state_ == BridgeState::kRequestingOffboard && custom_mode_ != mode_at_request_) {
    // The pilot moved the mode switch while the bridge was asking: hands off.
    state_ = BridgeState::kReleased;
    ++counts_.releases;
    requested_mode_.reset();
    notice_ = "mode changed to " + modeName() + " while offboard was requested: the bridge will not ask again";
  } else if (state_ == BridgeState::kHolding && !isHoldMode(custom_mode_)) {
    state_ = BridgeState::kReleased;
    ++counts_.releases;
    notice_ = "vehicle left hold (now " + modeName() + "): the pilot has it; the bridge will not ask again";
  }
}

void AutopilotBridge::onAck(const mavlink::CommandAck& ack) {
  if (ack.target_system != 0 && ack.target_system != config_.own_sysid) return;  // someone else's
  last_ack_ = commandName(ack.command) + ":" + resultName(ack.result);
}

void AutopilotBridge::onCommand(const VelocityCommand& command, int64_t now_us) {
  command_ = command;
  command_us_ = now_us;
  if (heard_) sendSetpoint(now_us);  // at once: the stream's period adds no delay to a new command
}

bool AutopilotBridge::commandFresh(int64_t now_us) const {
  return command_ && now_us - command_us_ <= secondsToUs(config_.command_timeout_s);
}

VelocityCommand AutopilotBridge::limited(const VelocityCommand& in) {
  VelocityCommand c = in;
  bool limited = false;
  const double h = std::hypot(c.vel_mps[0], c.vel_mps[1]);
  if (h > config_.max_speed_mps) {
    c.vel_mps[0] *= config_.max_speed_mps / h;
    c.vel_mps[1] *= config_.max_speed_mps / h;
    limited = true;
  }
  const double vz = std::clamp(c.vel_mps[2], -config_.max_climb_mps, config_.max_climb_mps);
  const double yr = std::clamp(c.yaw_rate_radps, -config_.max_yaw_rate_radps, config_.max_yaw_rate_radps);
  limited = limited || vz != c.vel_mps[2] || yr != c.yaw_rate_radps;
  c.vel_mps[2] = vz;
  c.yaw_rate_radps = yr;
  if (limited) ++counts_.setpoints_limited;
  // The fence: towards a face no faster than the distance left allows; nothing outward beyond it.
  const auto& p = telemetry_.positionL();
  const Vec3 before = c.vel_mps;
  if (!p) {
    c.vel_mps = {0, 0, 0};
  } else {
    const Geofence& g = config_.geofence;
    for (int a = 0; a < 3; ++a) {
      const double hi = std::max(0.0, (g.max_m[a] - (*p)[a]) / g.approach_s);
      const double lo = std::min(0.0, (g.min_m[a] - (*p)[a]) / g.approach_s);
      c.vel_mps[a] = std::clamp(c.vel_mps[a], lo, hi);
    }
  }
  if (c.vel_mps != before) ++counts_.setpoints_fenced;
  return c;
}

void AutopilotBridge::sendSetpoint(int64_t now_us) {
  VelocityCommand c;  // zero: no command, a stale one, or hover
  if (commandFresh(now_us) && !command_->hover) c = limited(*command_);
  mavlink::SetPositionTargetLocalNed sp;
  sp.time_boot_ms = static_cast<uint32_t>(now_us / 1000);
  sp.target_system = target_sysid_;
  sp.target_component = target_compid_;
  sp.coordinate_frame = mavlink::mav_frame::kLocalNed;
  sp.type_mask = mavlink::position_target_mask::kVelocityAndYawRate;
  const Vec3 v_ned = lToNed(c.vel_mps);
  sp.vx = static_cast<float>(v_ned[0]);
  sp.vy = static_cast<float>(v_ned[1]);
  sp.vz = static_cast<float>(v_ned[2]);
  sp.yaw_rate = static_cast<float>(-c.yaw_rate_radps);  // yaw about down in NED
  send(sp);
  last_setpoint_ = c;
  // The stream keeps a fixed grid whatever the caller's tick (a slot fallen far behind restarts
  // it); a new command, sent at once, restarts it from now.
  const int64_t period_us = secondsToUs(1.0 / config_.setpoint_rate_hz);
  const bool on_grid = now_us >= next_setpoint_us_ && now_us - next_setpoint_us_ < period_us;
  next_setpoint_us_ = on_grid ? next_setpoint_us_ + period_us : now_us + period_us;
  if (stream_started_us_ < 0) stream_started_us_ = now_us;
  ++counts_.setpoints_sent;
}

void AutopilotBridge::requestMode(uint32_t custom_mode, int64_t now_us) {
  mavlink::CommandLong cmd;
  cmd.target_system = target_sysid_;
  cmd.target_component = target_compid_;
  cmd.command = mavlink::mav_cmd::kDoSetMode;
  cmd.confirmation = static_cast<uint8_t>(std::min(attempts_, 255));
  cmd.param1 = mavlink::mav_mode_flag::kCustomModeEnabled;
  if (config_.autopilot == AutopilotKind::kPx4) {
    cmd.param2 = static_cast<float>(px4::mainMode(custom_mode));
    cmd.param3 = static_cast<float>(px4::subMode(custom_mode));
  } else {
    cmd.param2 = static_cast<float>(custom_mode);
  }
  send(cmd);
  if (!requested_mode_ || *requested_mode_ != custom_mode) attempts_ = 0;
  requested_mode_ = custom_mode;
  request_us_ = now_us;
  mode_at_request_ = custom_mode_;
  ++attempts_;
  if (custom_mode == holdMode()) ++counts_.hold_requests; else ++counts_.mode_requests;
}

void AutopilotBridge::sendArm(int64_t now_us) {
  mavlink::CommandLong cmd;
  cmd.target_system = target_sysid_;
  cmd.target_component = target_compid_;
  cmd.command = mavlink::mav_cmd::kComponentArmDisarm;
  cmd.param1 = 1.0f;
  send(cmd);
  arm_request_us_ = now_us;
  ++arm_attempts_;
  ++counts_.arm_requests;
}

void AutopilotBridge::updateModeRequests(int64_t now_us) {
  const bool retry_due = now_us - request_us_ >= secondsToUs(config_.mode_retry_s);
  switch (state_) {
    case BridgeState::kStreaming:
      if (config_.request_mode && stream_started_us_ >= 0 &&
          now_us - stream_started_us_ >= secondsToUs(config_.stream_before_mode_s) && commandFresh(now_us)) {
        requestMode(offboardMode(), now_us);
        state_ = BridgeState::kRequestingOffboard;
      }
      break;
    case BridgeState::kRequestingOffboard:
      if (!retry_due) break;
      if (attempts_ >= config_.mode_attempts) {
        state_ = BridgeState::kRefused;
        notice_ = "the autopilot refused offboard " + std::to_string(attempts_) + " times (last ack " + last_ack_ +
                  "): not asking again";
      } else {
        requestMode(offboardMode(), now_us);
      }
      break;
    case BridgeState::kOffboard:
      if (command_us_ > INT64_MIN / 2 && now_us - command_us_ > secondsToUs(config_.hold_after_s) &&
          (!requested_mode_ || retry_due) && attempts_ < config_.mode_attempts) {
        requestMode(holdMode(), now_us);
        notice_ = "no command for " + std::to_string(config_.hold_after_s) + " s: asking for hold";
      }
      break;
    case BridgeState::kHolding:
      // The bridge left offboard itself, so it may take it back when commands return.
      if (config_.request_mode && commandFresh(now_us)) {
        requestMode(offboardMode(), now_us);
        state_ = BridgeState::kRequestingOffboard;
      }
      break;
    default: break;
  }
}

void AutopilotBridge::tick(int64_t now_us) {
  // 1 Hz, but 20 Hz until the autopilot answers: a udp:// vehicle learns where to send from it,
  // and one lost while the vehicle was not yet listening would cost a second.
  if (now_us - last_own_heartbeat_us_ >= (heard_ ? 1'000'000 : 50'000)) {
    mavlink::Heartbeat hb;
    hb.type = mavlink::mav_type::kOnboardController;
    hb.autopilot = mavlink::mav_autopilot::kInvalid;
    hb.system_status = mavlink::mav_state::kActive;
    send(hb);
    last_own_heartbeat_us_ = now_us;
  }
  if (heard_ && state_ != BridgeState::kLost &&
      now_us - last_heartbeat_us_ > secondsToUs(config_.heartbeat_timeout_s)) {
    state_before_lost_ = state_;
    state_ = BridgeState::kLost;
    ++counts_.autopilot_lost;
    notice_ = "autopilot lost: no HEARTBEAT for " + std::to_string(config_.heartbeat_timeout_s) + " s";
  }
  if (heard_ && now_us >= next_setpoint_us_) sendSetpoint(now_us);
  updateModeRequests(now_us);
  if (config_.arm && heard_ && !armed_ && state_ == BridgeState::kOffboard && arm_attempts_ < config_.mode_attempts &&
      now_us - arm_request_us_ >= secondsToUs(config_.mode_retry_s))
    sendArm(now_us);
}

std::vector<std::vector<uint8_t>> AutopilotBridge::takeFrames() {
  std::vector<std::vector<uint8_t>> out;
  out.swap(out_);
  for (const auto& f : out) counts_.bytes_out += static_cast<int64_t>(f.size());
  return out;
}

std::vector<OdometrySample> AutopilotBridge::takeOdometry() {
  std::vector<OdometrySample> out;
  out.swap(odometry_);
  return out;
}

bool AutopilotBridge::isOffboardMode(uint32_t m) const {
  return config_.autopilot == AutopilotKind::kPx4 ? px4::mainMode(m) == px4::kMainOffboard : m == ardupilot::kGuided;
}
bool AutopilotBridge::isHoldMode(uint32_t m) const {
  return config_.autopilot == AutopilotKind::kPx4
             ? (px4::mainMode(m) == px4::kMainAuto && px4::subMode(m) == px4::kSubAutoLoiter)
             : m == ardupilot::kLoiter;
}
uint32_t AutopilotBridge::offboardMode() const {
  return config_.autopilot == AutopilotKind::kPx4 ? px4::kOffboard : ardupilot::kGuided;
}
uint32_t AutopilotBridge::holdMode() const {
  return config_.autopilot == AutopilotKind::kPx4 ? px4::kHold : ardupilot::kLoiter;
}
std::string AutopilotBridge::modeName() const {
  return config_.autopilot == AutopilotKind::kPx4 ? px4ModeName(custom_mode_) : ardupilotModeName(custom_mode_);
}

}  // namespace glint::autopilot
