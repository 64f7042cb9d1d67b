// The MAVLink messages a companion computer needs (common.xml / minimal.xml), written from the
// protocol's specification. Each struct lists its fields in wire order — the base fields sorted by
// type size, largest first (stable), then the extension fields in declared order — through
// fields(visitor), and carries its CRC_EXTRA derived at compile time from its base fields'
// declaration (kBaseFields: "type name" in wire order, arrays as "type[N] name"), the same rule
// the protocol's generators use. No LCM, no Eigen: plain structs and bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace glint::mavlink {

// CRC-16/MCRF4XX (X.25): poly 0x1021 reflected (0x8408), init 0xFFFF, no final xor.
constexpr uint16_t crcAccumulate(uint8_t byte, uint16_t crc) {
  uint8_t tmp = static_cast<uint8_t>(byte ^ static_cast<uint8_t>(crc & 0xFF));
  tmp = static_cast<uint8_t>(tmp ^ static_cast<uint8_t>(tmp << 4));
  return static_cast<uint16_t>((crc >> 8) ^ (static_cast<uint16_t>(tmp) << 8) ^ (static_cast<uint16_t>(tmp) << 3) ^
                               (tmp >> 4));
}
inline constexpr uint16_t kCrcInit = 0xFFFF;

// CRC_EXTRA: the CRC of "NAME " then, per base field in wire order, "type name " and (arrays) the
// length as one byte; folded to 8 bits (low ^ high). `fields` is "type name" pairs separated by
// spaces, arrays written "type[N] name".
constexpr uint8_t crcExtra(std::string_view name, std::string_view fields) {
  uint16_t crc = kCrcInit;
  for (char c : name) crc = crcAccumulate(static_cast<uint8_t>(c), crc);
  crc = crcAccumulate(' ', crc);
  std::size_t k = 0;
  while (k < fields.size()) {
    while (k < fields.size() && fields[k] == ' ') ++k;
    if (k >= fields.size()) break;
    // type (up to '[' or ' ')
    std::size_t type_end = k;
    while (type_end < fields.size() && fields[type_end] != ' ' && fields[type_end] != '[') ++type_end;
    unsigned array_len = 0;
    std::size_t after_type = type_end;
    if (after_type < fields.size() && fields[after_type] == '[') {
      ++after_type;
      while (after_type < fields.size() && fields[after_type] != ']')
        array_len = array_len * 10 + static_cast<unsigned>(fields[after_type++] - '0');
      ++after_type;  // ']'
    }
    for (std::size_t i = k; i < type_end; ++i) crc = crcAccumulate(static_cast<uint8_t>(fields[i]), crc);
    crc = crcAccumulate(' ', crc);
    std::size_t name_begin = after_type;
    while (name_begin < fields.size() && fields[name_begin] == ' ') ++name_begin;
    std::size_t name_end = name_begin;
    while (name_end < fields.size() && fields[name_end] != ' ') ++name_end;
    for (std::size_t i = name_begin; i < name_end; ++i) crc = crcAccumulate(static_cast<uint8_t>(fields[i]), crc);
    crc = crcAccumulate(' ', crc);
    if (array_len > 0) crc = crcAccumulate(static_cast<uint8_t>(array_len), crc);
    k = name_end;
  }
  return static_cast<uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

// ---- enums and constants used by glint (common.xml) ----
namespace mav_type { inline constexpr uint8_t kQuadrotor = 2, kGcs = 6, kOnboardController = 18; }
namespace mav_autopilot { inline constexpr uint8_t kGeneric = 0, kArdupilotMega = 3, kInvalid = 8, kPx4 = 12; }
namespace mav_mode_flag {
inline constexpr uint8_t kCustomModeEnabled = 1, kGuidedEnabled = 8, kStabilizeEnabled = 16, kSafetyArmed = 128;
}
namespace mav_state { inline constexpr uint8_t kUninit = 0, kBoot = 1, kStandby = 3, kActive = 4, kCritical = 5; }
namespace mav_frame { inline constexpr uint8_t kLocalNed = 1, kLocalFrd = 20, kBodyFrd = 12; }
namespace mav_cmd {
inline constexpr uint16_t kComponentArmDisarm = 400, kDoSetMode = 176, kSetMessageInterval = 511;
}
namespace mav_result {
inline constexpr uint8_t kAccepted = 0, kTemporarilyRejected = 1, kDenied = 2, kUnsupported = 3, kFailed = 4,
                         kInProgress = 5;
}
namespace mav_severity { inline constexpr uint8_t kEmergency = 0, kCritical = 2, kError = 3, kWarning = 4, kNotice = 5, kInfo = 6; }
namespace mav_landed_state { inline constexpr uint8_t kUndefined = 0, kOnGround = 1, kInAir = 2, kTakeoff = 3, kLanding = 4; }
namespace mav_distance_sensor { inline constexpr uint8_t kLaser = 0; }
namespace mav_sensor_orientation { inline constexpr uint8_t kPitch270 = 25; }  // facing down
// SET_POSITION_TARGET_LOCAL_NED.type_mask bits: a set bit means "ignore this field".
namespace position_target_mask {
inline constexpr uint16_t kIgnoreX = 1, kIgnoreY = 2, kIgnoreZ = 4, kIgnoreVx = 8, kIgnoreVy = 16, kIgnoreVz = 32,
                          kIgnoreAx = 64, kIgnoreAy = 128, kIgnoreAz = 256, kForceSet = 512, kIgnoreYaw = 1024,
                          kIgnoreYawRate = 2048;
// Velocity and yaw rate only: what glint's velocity commands are.
inline constexpr uint16_t kVelocityAndYawRate =
    kIgnoreX | kIgnoreY | kIgnoreZ | kIgnoreAx | kIgnoreAy | kIgnoreAz | kIgnoreYaw;
}  // namespace position_target_mask

// ---- the messages ----

struct Heartbeat {
  static constexpr uint32_t kId = 0;
  static constexpr const char* kName = "HEARTBEAT";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "HEARTBEAT", "uint32_t custom_mode uint8_t type uint8_t autopilot uint8_t base_mode uint8_t system_status uint8_t mavlink_version");
  static constexpr uint8_t kBaseLength = 9, kLength = 9;
  uint32_t custom_mode = 0;
  uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
  template <class V> void fields(V&& v) {
    v("custom_mode", custom_mode); v("type", type); v("autopilot", autopilot); v("base_mode", base_mode);
    v("system_status", system_status); v("mavlink_version", mavlink_version);
  }
};

struct SysStatus {
  static constexpr uint32_t kId = 1;
  static constexpr const char* kName = "SYS_STATUS";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "SYS_STATUS",
      "uint32_t onboard_control_sensors_present uint32_t onboard_control_sensors_enabled "
      "uint32_t onboard_control_sensors_health uint16_t load uint16_t voltage_battery int16_t current_battery "
      "uint16_t drop_rate_comm uint16_t errors_comm uint16_t errors_count1 uint16_t errors_count2 "
      "uint16_t errors_count3 uint16_t errors_count4 int8_t battery_remaining");
  static constexpr uint8_t kBaseLength = 31, kLength = 43;
  uint32_t onboard_control_sensors_present = 0, onboard_control_sensors_enabled = 0, onboard_control_sensors_health = 0;
  uint16_t load = 0, voltage_battery = 0;
  int16_t current_battery = 0;
  uint16_t drop_rate_comm = 0, errors_comm = 0, errors_count1 = 0, errors_count2 = 0, errors_count3 = 0,
           errors_count4 = 0;
  int8_t battery_remaining = 0;
  uint32_t onboard_control_sensors_present_extended = 0, onboard_control_sensors_enabled_extended = 0,
           onboard_control_sensors_health_extended = 0;
  template <class V> void fields(V&& v) {
    v("onboard_control_sensors_present", onboard_control_sensors_present);
    v("onboard_control_sensors_enabled", onboard_control_sensors_enabled);
    v("onboard_control_sensors_health", onboard_control_sensors_health);
    v("load", load); v("voltage_battery", voltage_battery); v("current_battery", current_battery);
    v("drop_rate_comm", drop_rate_comm); v("errors_comm", errors_comm); v("errors_count1", errors_count1);
    v("errors_count2", errors_count2); v("errors_count3", errors_count3); v("errors_count4", errors_count4);
    v("battery_remaining", battery_remaining);
    v("onboard_control_sensors_present_extended", onboard_control_sensors_present_extended);
    v("onboard_control_sensors_enabled_extended", onboard_control_sensors_enabled_extended);
    v("onboard_control_sensors_health_extended", onboard_control_sensors_health_extended);
  }
};

struct Attitude {
  static constexpr uint32_t kId = 30;
  static constexpr const char* kName = "ATTITUDE";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "ATTITUDE", "uint32_t time_boot_ms float roll float pitch float yaw float rollspeed float pitchspeed float yawspeed");
  static constexpr uint8_t kBaseLength = 28, kLength = 28;
  uint32_t time_boot_ms = 0;              // ms since the autopilot booted
  float roll = 0, pitch = 0, yaw = 0;     // rad, FRD body w.r.t. NED
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // rad/s, body FRD
  template <class V> void fields(V&& v) {
    v("time_boot_ms", time_boot_ms); v("roll", roll); v("pitch", pitch); v("yaw", yaw);
    v("rollspeed", rollspeed); v("pitchspeed", pitchspeed); v("yawspeed", yawspeed);
  }
};

struct LocalPositionNed {
  static constexpr uint32_t kId = 32;
  static constexpr const char* kName = "LOCAL_POSITION_NED";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "LOCAL_POSITION_NED", "uint32_t time_boot_ms float x float y float z float vx float vy float vz");
  static constexpr uint8_t kBaseLength = 28, kLength = 28;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;     // m, local NED
  float vx = 0, vy = 0, vz = 0;  // m/s, local NED
  template <class V> void fields(V&& v) {
    v("time_boot_ms", time_boot_ms); v("x", x); v("y", y); v("z", z); v("vx", vx); v("vy", vy); v("vz", vz);
  }
};

struct CommandLong {
  static constexpr uint32_t kId = 76;
  static constexpr const char* kName = "COMMAND_LONG";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "COMMAND_LONG",
      "float param1 float param2 float param3 float param4 float param5 float param6 float param7 "
      "uint16_t command uint8_t target_system uint8_t target_component uint8_t confirmation");
  static constexpr uint8_t kBaseLength = 33, kLength = 33;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  uint16_t command = 0;
  uint8_t target_system = 0, target_component = 0, confirmation = 0;
  template <class V> void fields(V&& v) {
    v("param1", param1); v("param2", param2); v("param3", param3); v("param4", param4); v("param5", param5);
    v("param6", param6); v("param7", param7); v("command", command); v("target_system", target_system);
    v("target_component", target_component); v("confirmation", confirmation);
  }
};

struct CommandAck {
  static constexpr uint32_t kId = 77;
  static constexpr const char* kName = "COMMAND_ACK";
  static constexpr uint8_t kCrcExtra = crcExtra("COMMAND_ACK", "uint16_t command uint8_t result");
  static constexpr uint8_t kBaseLength = 3, kLength = 10;
  uint16_t command = 0;
  uint8_t result = 0;
  uint8_t progress = 0;
  int32_t result_param2 = 0;
  uint8_t target_system = 0, target_component = 0;
  template <class V> void fields(V&& v) {
    v("command", command); v("result", result); v("progress", progress); v("result_param2", result_param2);
    v("target_system", target_system); v("target_component", target_component);
  }
};

struct SetPositionTargetLocalNed {
  static constexpr uint32_t kId = 84;
  static constexpr const char* kName = "SET_POSITION_TARGET_LOCAL_NED";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "SET_POSITION_TARGET_LOCAL_NED",
      "uint32_t time_boot_ms float x float y float z float vx float vy float vz float afx float afy float afz "
      "float yaw float yaw_rate uint16_t type_mask uint8_t target_system uint8_t target_component "
      "uint8_t coordinate_frame");
  static constexpr uint8_t kBaseLength = 53, kLength = 53;
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0, yaw_rate = 0;
  uint16_t type_mask = 0;
  uint8_t target_system = 0, target_component = 0, coordinate_frame = 0;
  template <class V> void fields(V&& v) {
    v("time_boot_ms", time_boot_ms); v("x", x); v("y", y); v("z", z); v("vx", vx); v("vy", vy); v("vz", vz);
    v("afx", afx); v("afy", afy); v("afz", afz); v("yaw", yaw); v("yaw_rate", yaw_rate); v("type_mask", type_mask);
    v("target_system", target_system); v("target_component", target_component);
    v("coordinate_frame", coordinate_frame);
  }
};

struct DistanceSensor {
  static constexpr uint32_t kId = 132;
  static constexpr const char* kName = "DISTANCE_SENSOR";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "DISTANCE_SENSOR",
      "uint32_t time_boot_ms uint16_t min_distance uint16_t max_distance uint16_t current_distance uint8_t type "
      "uint8_t id uint8_t orientation uint8_t covariance");
  static constexpr uint8_t kBaseLength = 14, kLength = 39;
  uint32_t time_boot_ms = 0;
  uint16_t min_distance = 0, max_distance = 0, current_distance = 0;  // cm
  uint8_t type = 0, id = 0, orientation = 0, covariance = 0;
  float horizontal_fov = 0, vertical_fov = 0;
  std::array<float, 4> quaternion{};
  uint8_t signal_quality = 0;
  template <class V> void fields(V&& v) {
    v("time_boot_ms", time_boot_ms); v("min_distance", min_distance); v("max_distance", max_distance);
    v("current_distance", current_distance); v("type", type); v("id", id); v("orientation", orientation);
    v("covariance", covariance); v("horizontal_fov", horizontal_fov); v("vertical_fov", vertical_fov);
    v("quaternion", quaternion); v("signal_quality", signal_quality);
  }
};

struct ExtendedSysState {
  static constexpr uint32_t kId = 245;
  static constexpr const char* kName = "EXTENDED_SYS_STATE";
  static constexpr uint8_t kCrcExtra = crcExtra("EXTENDED_SYS_STATE", "uint8_t vtol_state uint8_t landed_state");
  static constexpr uint8_t kBaseLength = 2, kLength = 2;
  uint8_t vtol_state = 0, landed_state = 0;
  template <class V> void fields(V&& v) { v("vtol_state", vtol_state); v("landed_state", landed_state); }
};

struct StatusText {
  static constexpr uint32_t kId = 253;
  static constexpr const char* kName = "STATUSTEXT";
  static constexpr uint8_t kCrcExtra = crcExtra("STATUSTEXT", "uint8_t severity char[50] text");
  static constexpr uint8_t kBaseLength = 51, kLength = 54;
  uint8_t severity = 0;
  std::array<char, 50> text{};  // NUL-terminated unless all 50 are used
  uint16_t id = 0;
  uint8_t chunk_seq = 0;
  template <class V> void fields(V&& v) { v("severity", severity); v("text", text); v("id", id); v("chunk_seq", chunk_seq); }
  std::string_view textView() const {
    std::size_t n = 0;
    while (n < text.size() && text[n] != '\0') ++n;
    return {text.data(), n};
  }
  void setText(std::string_view s) {
    text.fill('\0');
    std::memcpy(text.data(), s.data(), s.size() < text.size() ? s.size() : text.size());
  }
};

struct Odometry {
  static constexpr uint32_t kId = 331;
  static constexpr const char* kName = "ODOMETRY";
  static constexpr uint8_t kCrcExtra = crcExtra(
      "ODOMETRY",
      "uint64_t time_usec float x float y float z float[4] q float vx float vy float vz float rollspeed "
      "float pitchspeed float yawspeed float[21] pose_covariance float[21] velocity_covariance uint8_t frame_id "
      "uint8_t child_frame_id");
  static constexpr uint8_t kBaseLength = 230, kLength = 233;
  uint64_t time_usec = 0;          // µs (since boot or the Unix epoch)
  float x = 0, y = 0, z = 0;       // m, in frame_id
  std::array<float, 4> q{};        // w, x, y, z: body (child frame) in frame_id
  float vx = 0, vy = 0, vz = 0;    // m/s, in child_frame_id
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // rad/s, body FRD
  std::array<float, 21> pose_covariance{}, velocity_covariance{};
  uint8_t frame_id = 0, child_frame_id = 0;
  uint8_t reset_counter = 0, estimator_type = 0;
  int8_t quality = 0;
  template <class V> void fields(V&& v) {
    v("time_usec", time_usec); v("x", x); v("y", y); v("z", z); v("q", q); v("vx", vx); v("vy", vy); v("vz", vz);
    v("rollspeed", rollspeed); v("pitchspeed", pitchspeed); v("yawspeed", yawspeed);
    v("pose_covariance", pose_covariance); v("velocity_covariance", velocity_covariance); v("frame_id", frame_id);
    v("child_frame_id", child_frame_id); v("reset_counter", reset_counter); v("estimator_type", estimator_type);
    v("quality", quality);
  }
};

// The CRC_EXTRA values published with the definitions: a check on the compile-time derivation.
static_assert(Heartbeat::kCrcExtra == 50);
static_assert(SysStatus::kCrcExtra == 124);
static_assert(Attitude::kCrcExtra == 39);
static_assert(LocalPositionNed::kCrcExtra == 185);
static_assert(CommandLong::kCrcExtra == 152);
static_assert(CommandAck::kCrcExtra == 143);
static_assert(SetPositionTargetLocalNed::kCrcExtra == 143);
static_assert(DistanceSensor::kCrcExtra == 85);
static_assert(ExtendedSysState::kCrcExtra == 130);
static_assert(StatusText::kCrcExtra == 83);
static_assert(Odometry::kCrcExtra == 91);

// ---- payload (de)serialisation, little-endian, through fields() ----

namespace detail {
template <class T> inline void putLe(uint8_t*& p, T value) {
  std::memcpy(p, &value, sizeof(T));  // x86/ARM little-endian hosts (checked in mavlink_codec.cpp)
  p += sizeof(T);
}
template <class T> inline void getLe(const uint8_t*& p, T& value) {
  std::memcpy(&value, p, sizeof(T));
  p += sizeof(T);
}
struct Writer {
  uint8_t* p;
  template <class T> void operator()(const char*, const T& value) { putLe(p, value); }
  template <class T, std::size_t N> void operator()(const char*, const std::array<T, N>& a) {
    for (const T& x : a) putLe(p, x);
  }
};
struct Reader {
  const uint8_t* p;
  template <class T> void operator()(const char*, T& value) { getLe(p, value); }
  template <class T, std::size_t N> void operator()(const char*, std::array<T, N>& a) {
    for (T& x : a) getLe(p, x);
  }
};
}  // namespace detail

// Writes the full (untruncated) payload, Msg::kLength bytes; returns the length.
template <class Msg> inline std::size_t encodePayload(const Msg& msg, uint8_t* out) {
  detail::Writer w{out};
  const_cast<Msg&>(msg).fields(w);
  return Msg::kLength;
}

// Reads a payload of `length` bytes (≤ 255): shorter than the message is zero-extended (MAVLink 2
// truncation, or a v1 frame without the extensions), longer is cut to the message.
template <class Msg> inline Msg decodePayload(const uint8_t* payload, std::size_t length) {
  uint8_t full[256] = {};
  std::memcpy(full, payload, length < Msg::kLength ? length : Msg::kLength);
  Msg msg{};
  detail::Reader r{full};
  msg.fields(r);
  return msg;
}

// Every message type glint knows, for code that loops over them (tests, registries).
template <class F> inline void forEachMessageType(F&& f) {
  f(Heartbeat{}); f(SysStatus{}); f(Attitude{}); f(LocalPositionNed{}); f(CommandLong{}); f(CommandAck{});
  f(SetPositionTargetLocalNed{}); f(DistanceSensor{}); f(ExtendedSysState{}); f(StatusText{}); f(Odometry{});
}

// What the parser needs to know of a message id: its CRC_EXTRA and lengths (nullptr: unknown).
struct MessageInfo {
  uint32_t id;
  const char* name;
  uint8_t crc_extra;
  uint8_t base_length;  // the v1 length (no extensions)
  uint8_t length;       // with the extensions
};
const MessageInfo* findMessage(uint32_t id);

}  // namespace glint::mavlink
