// One vehicle's flight controller as a companion computer sees it over MAVLink, emulated the way
// PX4 SITL behaves (and an ArduPilot Copter flavour), so that the simulator can stand behind the
// same edge as a real aircraft: glint-mavlink talks to this exactly as to a Pixhawk.
//
// In: the bridge's frames (onBytes: HEARTBEAT, COMMAND_LONG DO_SET_MODE / COMPONENT_ARM_DISARM,
// SET_POSITION_TARGET_LOCAL_NED) and the vehicle's own state in glint's frame L_i (onSample, as
// the simulator's odometry has it). Out: the frames the autopilot sends (takeFrames) and the
// velocity setpoints it flies (takeAppliedSetpoint, back in L_i).
//
// Frames (autopilot/frames.hpp): the autopilot's local frame is NED with x_N = x_L, y_E = -y_L,
// z_D = -z_L; its body frame FRD from glint's FLU the same way.
//
// The rules it keeps (PX4's; ArduPilot's where they differ):
//  - OFFBOARD is entered only once a setpoint stream runs (>= 2 Hz: at least 3 setpoints in the
//    last 1 s, the last within 0.5 s), else COMMAND_ACK TEMPORARILY_REJECTED and a STATUSTEXT.
//    ArduPilot's GUIDED is accepted at any time.
//  - every COMMAND_LONG addressed to it is acknowledged (ACCEPTED, DENIED, TEMPORARILY_REJECTED,
//    or UNSUPPORTED for a command it does not know);
//  - a setpoint (velocity + yaw rate, frame LOCAL_NED, target_system = its sysid) is flown only
//    in OFFBOARD/GUIDED and armed; the others only feed the stream check;
//  - PX4: no setpoint for offboard_loss_s (COM_OF_LOSS_T) in OFFBOARD -> Hold (AUTO.LOITER), said
//    in a STATUSTEXT. ArduPilot: no setpoint for 3 s in GUIDED -> zero velocity, still GUIDED.
//  - a disarm in the air is refused (DENIED) unless forced (param2 = 21196), as both do.
// Plain C++ on bytes and structs: no LCM, no simulator, no wall clock (every time is a parameter).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "autopilot/frames.hpp"
#include "autopilot/mavlink_codec.hpp"

namespace glint::autopilot {

struct EmulatedAutopilotConfig {
  uint8_t sysid = 1;                     // glint's convention: aircraft id + 1
  uint8_t compid = 1;                    // MAV_COMP_ID_AUTOPILOT1
  AutopilotKind kind = AutopilotKind::kPx4;
  bool armed = true;                     // at start: the pilot armed and took off
  std::optional<uint32_t> initial_mode;  // custom_mode at start; unset: PX4 Position, ArduPilot Loiter
  double offboard_loss_s = 1.0;          // PX4 COM_OF_LOSS_T, s in (0, 60]
  double guided_timeout_s = 3.0;         // ArduCopter: a GUIDED velocity lasts this long, s in (0, 60]
  int64_t boot_utime = 0;                // µs on the caller's clock when the autopilot booted (time_boot_ms = 0)
};

// The vehicle's own state, in glint's frames (as sim::OdometryEvent has it).
struct VehicleSample {
  Vec3 vel_L_mps{};             // L_i (z up)
  double height_m = 0.0;        // above the floor (the downward range finder's, tilt removed)
  double roll_rad = 0.0;        // FLU body in L_i, Z-Y-X
  double pitch_rad = 0.0;       // > 0: nose down
  double yaw_rad = 0.0;         // heading in L_i
  double yaw_rate_radps = 0.0;  // rate of yaw_rad (about L_i's z, up)
};

// A velocity setpoint the vehicle flies from utime on, converted back into L_i.
struct Setpoint {
  int64_t utime = 0;             // when the autopilot took it (the caller's clock, µs)
  Vec3 vel_L_mps{};              // L_i
  double yaw_rate_L_radps = 0.0; // about L_i's z (up)
  // The autopilot stopped following setpoints (a mode change, the offboard-loss failsafe, the
  // GUIDED timeout): it holds, i.e. zero velocity.
  bool hold = false;
};

struct EmulatedAutopilotCounters {
  uint64_t frames_in = 0;            // good frames of known messages
  uint64_t crc_errors = 0;           // from the parser
  uint64_t heartbeats_in = 0;        // the companion's HEARTBEATs
  uint64_t commands = 0;             // COMMAND_LONGs addressed to it (each acknowledged)
  uint64_t setpoints_received = 0;   // valid setpoints addressed to it (any mode)
  uint64_t setpoints_applied = 0;    // of which flown (OFFBOARD/GUIDED, armed)
  uint64_t setpoints_ignored = 0;    // another target, another frame or type mask, not finite
  uint64_t mode_switches_refused = 0;
  uint64_t failsafes = 0;            // offboard loss -> Hold, GUIDED timeout -> zero velocity
  uint64_t samples_ignored = 0;      // non-finite vehicle samples (no telemetry from them)
};

class EmulatedAutopilot {
 public:
  // Throws std::invalid_argument naming the bad field (sysid 0, a timeout out of range, a mode
  // the flavour does not have).
  explicit EmulatedAutopilot(const EmulatedAutopilotConfig& config);
  // Its parser calls back into it: neither copied nor moved.
  EmulatedAutopilot(const EmulatedAutopilot&) = delete;
  EmulatedAutopilot& operator=(const EmulatedAutopilot&) = delete;

  // Bytes from the companion computer, received at now_utime (µs): any pieces, any garbage.
  void onBytes(const uint8_t* data, std::size_t length, int64_t now_utime);
  // The vehicle's state at now_utime: queues DISTANCE_SENSOR, ATTITUDE and LOCAL_POSITION_NED, in
  // that order (a reader of LOCAL_POSITION_NED has the same instant's height and attitude).
  void onSample(const VehicleSample& sample, int64_t now_utime);
  // Periodic work: HEARTBEAT, SYS_STATUS and EXTENDED_SYS_STATE at 1 Hz, the failsafe checks.
  void tick(int64_t now_utime);
  // Test hook, the pilot's RC mode switch: the mode is set at once (at the last input's time),
  // without the checks a command meets. Throws std::invalid_argument for a mode the flavour lacks.
  void pilotSetMode(uint32_t custom_mode);

  // The newest setpoint taken since the last call (once), or nothing.
  std::optional<Setpoint> takeAppliedSetpoint();
  // The frames queued since the last call, in order.
  std::vector<std::vector<uint8_t>> takeFrames();

  uint32_t customMode() const { return custom_mode_; }
  bool armed() const { return armed_; }
  bool inAir() const;
  // In OFFBOARD (PX4) / GUIDED (ArduPilot): setpoints are flown when armed.
  bool externalControl() const;
  const EmulatedAutopilotConfig& config() const { return config_; }
  const EmulatedAutopilotCounters& counters() const { return counters_; }
  const mavlink::ParserCounts& parserCounts() const { return parser_.counts(); }

 private:
  void onFrame(const mavlink::Frame& frame);
  void onCommand(const mavlink::Frame& frame, const mavlink::CommandLong& cmd);
  uint8_t setMode(const mavlink::CommandLong& cmd);  // returns the MAV_RESULT
  uint8_t armDisarm(const mavlink::CommandLong& cmd);
  void onSetpoint(const mavlink::SetPositionTargetLocalNed& sp);
  bool streamRunning() const;  // PX4's offboard signal: the setpoint stream at >= 2 Hz
  bool knownMode(uint32_t custom_mode) const;
  void enterMode(uint32_t custom_mode);
  void hold();  // stop following setpoints: a zero-velocity Setpoint with hold = true
  void failsafeChecks();
  void sendHeartbeatAndStatus();
  void statusText(uint8_t severity, const char* text);
  uint32_t timeBootMs(int64_t utime) const;
  template <class Msg> void queue(const Msg& msg) { out_.push_back(encoder_.encode(msg)); }

  EmulatedAutopilotConfig config_;
  mavlink::Encoder encoder_;
  mavlink::Parser parser_;
  EmulatedAutopilotCounters counters_;
  int64_t now_utime_ = 0;  // the time of the input being handled
  uint32_t custom_mode_ = 0;
  bool armed_ = false;
  std::optional<double> height_m_;           // the last sample's
  std::optional<Vec3> position_ned_m_;       // the integral of the samples' velocity
  std::optional<int64_t> last_sample_utime_;
  std::deque<int64_t> setpoint_utimes_;      // valid setpoints of the last second (stream check)
  std::optional<int64_t> last_applied_utime_;
  std::optional<int64_t> last_setpoint_utime_;  // the last valid setpoint's (any mode)
  bool holding_ = true;                      // not following a setpoint (none yet, or a hold since)
  std::optional<Setpoint> applied_;
  std::optional<int64_t> next_heartbeat_utime_;
  std::vector<std::vector<uint8_t>> out_;
};

}  // namespace glint::autopilot
