// The bridge between glint and one autopilot (PX4 or ArduPilot), as plain logic on bytes and
// times: glint-mavlink wraps it in a process, tests drive it with their own clock.
//
// autopilot -> glint: odometry samples (autopilot/telemetry.hpp), while the autopilot's HEARTBEAT
// is heard (silent for heartbeat_timeout_s: "autopilot lost", no samples).
// glint -> autopilot: velocity + yaw-rate setpoints (SET_POSITION_TARGET_LOCAL_NED), streamed at
// setpoint_rate_hz whatever arrives and sent at once on a new command.
//
// The rules, each tested (test/autopilot/test_bridge.cpp):
// - it arms only when configured to (`arm`); never by default;
// - offboard (PX4 OFFBOARD, ArduPilot GUIDED) is requested only after the setpoint stream has run
//   for stream_before_mode_s and a fresh command exists, by COMMAND_LONG DO_SET_MODE; engaged
//   when the autopilot's HEARTBEAT shows the mode (an ACK alone is not enough);
// - a command older than command_timeout_s gives zero velocity; after hold_after_s without one,
//   the bridge asks for the hold mode (PX4 AUTO.LOITER, ArduPilot LOITER) and may take offboard
//   again when commands return (it left offboard itself);
// - when the pilot or a failsafe takes the vehicle out of offboard, the bridge says so and never
//   asks for offboard again by itself (the pilot may hand it back by switching to offboard);
// - every setpoint is limited in speed, climb rate and yaw rate, and by a geofence box in L_i:
//   no velocity component leads further out of the box, and none at all before a position is known.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "autopilot/frames.hpp"
#include "autopilot/mavlink_codec.hpp"
#include "autopilot/telemetry.hpp"

namespace glint::autopilot {

// A box in L_i (the autopilot's local frame as north-west-up), m.
struct Geofence {
  Vec3 min_m{-100.0, -100.0, -5.0};
  Vec3 max_m{100.0, 100.0, 50.0};
  double approach_s = 1.0;  // speed towards a face limited to distance / approach_s
};

struct BridgeConfig {
  AutopilotKind autopilot = AutopilotKind::kPx4;
  uint8_t own_sysid = 245, own_compid = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
  uint8_t target_sysid = 0;                   // 0: the first autopilot heard
  bool arm = false;
  bool request_mode = true;       // false: the pilot switches to offboard, the bridge only streams
  double command_timeout_s = 0.5;
  double hold_after_s = 3.0;
  double setpoint_rate_hz = 20.0;
  double heartbeat_timeout_s = 1.5;
  double stream_before_mode_s = 0.25;  // 5 setpoints at 20 Hz: PX4 wants a stream (> 2 Hz) before the switch
  double mode_retry_s = 1.0;
  int mode_attempts = 5;
  double max_speed_mps = 3.0;     // horizontal
  double max_climb_mps = 1.5;     // vertical, either way
  double max_yaw_rate_radps = 1.5;
  Geofence geofence;
  TelemetryParams telemetry;
  std::optional<mavlink::SigningOptions> signing;        // sign what the bridge sends
  std::optional<mavlink::VerifyOptions> verification;    // require signed frames from the link
};

// A command for the aircraft in L_i (what CMD_VEL_<i> says, already checked).
struct VelocityCommand {
  Vec3 vel_mps{};
  double yaw_rate_radps = 0;
  bool hover = false;
};

enum class BridgeState {
  kWaitingForAutopilot,  // no HEARTBEAT yet
  kStreaming,            // setpoints flow, offboard not (yet) requested
  kRequestingOffboard,   // DO_SET_MODE sent, waiting for the HEARTBEAT's mode
  kOffboard,             // the vehicle follows glint's setpoints
  kHolding,              // the bridge asked for hold (commands stale)
  kReleased,             // the pilot or a failsafe took the vehicle: not asking again
  kRefused,              // the autopilot refused offboard mode_attempts times
  kLost,                 // the autopilot's HEARTBEAT is silent
};
const char* stateName(BridgeState s);

struct BridgeCounts {
  int64_t bytes_in = 0, bytes_out = 0;
  int64_t frames_out = 0, write_failures = 0;
  int64_t setpoints_sent = 0;
  int64_t setpoints_limited = 0;   // speed, climb or yaw-rate limit applied
  int64_t setpoints_fenced = 0;    // the geofence changed a setpoint
  int64_t mode_requests = 0, arm_requests = 0, hold_requests = 0;
  int64_t autopilot_lost = 0;      // times its HEARTBEAT fell silent
  int64_t releases = 0;            // times the pilot or a failsafe took the vehicle
};

class AutopilotBridge {
 public:
  explicit AutopilotBridge(BridgeConfig config);

  // Bytes from the link. now_us: the bridge's monotonic clock; receive_bus_us: the bus clock at
  // receipt (kHost clock mapping, freshness of attitude and height).
  void onBytes(const uint8_t* data, std::size_t length, int64_t now_us, int64_t receive_bus_us);
  // A checked CMD_VEL_<i>.
  void onCommand(const VelocityCommand& command, int64_t now_us);
  // Timers: the setpoint stream, heartbeats, timeouts, mode requests. Call often (≥ 2× the
  // setpoint rate).
  void tick(int64_t now_us);

  std::vector<std::vector<uint8_t>> takeFrames();
  std::vector<OdometrySample> takeOdometry();

  BridgeState state() const { return state_; }
  bool autopilotHeard() const { return heard_; }
  bool armed() const { return armed_; }
  uint32_t customMode() const { return custom_mode_; }
  std::string modeName() const;
  const std::string& lastAck() const { return last_ack_; }
  // The last thing worth telling the operator ("vehicle left OFFBOARD (now POSCTL): ...").
  const std::string& notice() const { return notice_; }
  const std::vector<std::string>& autopilotTexts() const { return texts_; }  // STATUSTEXTs, newest last (≤ 20)
  const BridgeCounts& counts() const { return counts_; }
  const mavlink::ParserCounts& parserCounts() const { return parser_.counts(); }
  const TelemetryCounts& telemetryCounts() const { return telemetry_.counts(); }
  // The setpoint last sent, in L_i (after the limits and the fence).
  const VelocityCommand& lastSetpoint() const { return last_setpoint_; }

 private:
  void onFrame(const mavlink::Frame& frame);
  void onHeartbeat(const mavlink::Frame& frame);
  void onAck(const mavlink::CommandAck& ack);
  void sendSetpoint(int64_t now_us);
  VelocityCommand limited(const VelocityCommand& command);
  void requestMode(uint32_t custom_mode, int64_t now_us);
  void sendArm(int64_t now_us);
  bool isOffboardMode(uint32_t custom_mode) const;
  bool isHoldMode(uint32_t custom_mode) const;
  uint32_t offboardMode() const;
  uint32_t holdMode() const;
  bool commandFresh(int64_t now_us) const;
  void updateModeRequests(int64_t now_us);
  template <class Msg> void send(const Msg& msg) { out_.push_back(encoder_.encode(msg)); ++counts_.frames_out; }

  BridgeConfig config_;
  mavlink::Encoder encoder_;
  mavlink::Parser parser_;
  TelemetryAssembler telemetry_;
  std::vector<std::vector<uint8_t>> out_;
  std::vector<OdometrySample> odometry_;
  // The frame being handled and its times (set by onBytes for onFrame).
  int64_t now_us_ = 0, receive_bus_us_ = 0;

  BridgeState state_ = BridgeState::kWaitingForAutopilot;
  BridgeState state_before_lost_ = BridgeState::kStreaming;
  bool heard_ = false, armed_ = false;
  uint8_t target_sysid_ = 0, target_compid_ = 1;
  uint32_t custom_mode_ = 0;
  int64_t last_heartbeat_us_ = 0;
  int64_t stream_started_us_ = -1;
  int64_t next_setpoint_us_ = INT64_MIN / 2;  // the stream's next slot (a fixed grid)
  int64_t last_own_heartbeat_us_ = INT64_MIN / 2;
  std::optional<VelocityCommand> command_;
  int64_t command_us_ = INT64_MIN / 2;
  VelocityCommand last_setpoint_;
  // Mode requests: what was asked, when, how often.
  std::optional<uint32_t> requested_mode_;
  int64_t request_us_ = INT64_MIN / 2;
  uint32_t mode_at_request_ = 0;  // the vehicle's mode when offboard was asked for
  int attempts_ = 0;
  int64_t arm_request_us_ = INT64_MIN / 2;
  int arm_attempts_ = 0;
  std::string last_ack_ = "none", notice_;
  std::vector<std::string> texts_;
  BridgeCounts counts_;
};

}  // namespace glint::autopilot
