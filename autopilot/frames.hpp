// MAVLink's frames and glint's (docs/frames.md). An autopilot's local frame is NED (x north,
// y east, z down) and its body frame FRD; glint's odometry frame L_i is gravity-aligned with z up
// and an arbitrary heading, and its body frame FLU. glint takes L_i = the autopilot's local frame
// turned half a turn about x (north-west-up): x_L = x_N, y_L = -y_E, z_L = -z_D, and the body the
// same way (FLU from FRD). With R = diag(1, -1, -1): R_L,FLU = R · R_NED,FRD · R, which in Z-Y-X
// Euler angles is yaw_L = -yaw_NED, pitch_L = -pitch_NED, roll_L = roll_NED (glint's positive
// pitch lowers the nose, MAVLink's raises it; both lower the right side for positive roll).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace glint::autopilot {

using Vec3 = std::array<double, 3>;

// A vector between the autopilot's local NED (or body FRD) and L_i (or FLU): its own inverse.
inline Vec3 nedToL(const Vec3& ned) { return {ned[0], -ned[1], -ned[2]}; }
inline Vec3 lToNed(const Vec3& l) { return {l[0], -l[1], -l[2]}; }

struct EulerRad {
  double roll = 0, pitch = 0, yaw = 0;
};
inline EulerRad nedToL(const EulerRad& ned) { return {ned.roll, -ned.pitch, -ned.yaw}; }
inline EulerRad lToNed(const EulerRad& l) { return {l.roll, -l.pitch, -l.yaw}; }

// The rate of the Z-Y-X yaw angle from body rates p, q, r (FRD, rad/s): what a gravity-aligned
// frame's heading does, which glint's odometry_t.yaw_rate_radps is (in L_i: its negative).
inline double eulerYawRateNed(double roll, double pitch, double q_radps, double r_radps) {
  return (q_radps * std::sin(roll) + r_radps * std::cos(roll)) / std::cos(pitch);
}
// The body yaw rate r (FRD) that gives Euler yaw rate `yaw_rate_ned` when q = 0.
inline double bodyYawRateFrd(double roll, double pitch, double yaw_rate_ned) {
  return yaw_rate_ned * std::cos(pitch) / std::cos(roll);
}

// Height above a flat floor from a downward range finder's distance along the body's down axis.
inline double heightFromDownwardRange(double distance_m, double roll, double pitch) {
  return distance_m * std::cos(roll) * std::cos(pitch);
}
inline double downwardRangeFromHeight(double height_m, double roll, double pitch) {
  return height_m / (std::cos(roll) * std::cos(pitch));
}

// Quaternion (w, x, y, z), body FRD in NED, to Z-Y-X Euler angles (NED).
inline EulerRad eulerFromQuaternionNed(const std::array<float, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  EulerRad e;
  e.roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double s = 2.0 * (w * y - z * x);
  e.pitch = std::asin(s > 1.0 ? 1.0 : (s < -1.0 ? -1.0 : s));
  e.yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return e;
}
inline std::array<float, 4> quaternionNedFromEuler(const EulerRad& e) {
  const double cr = std::cos(e.roll / 2), sr = std::sin(e.roll / 2);
  const double cp = std::cos(e.pitch / 2), sp = std::sin(e.pitch / 2);
  const double cy = std::cos(e.yaw / 2), sy = std::sin(e.yaw / 2);
  return {static_cast<float>(cr * cp * cy + sr * sp * sy), static_cast<float>(sr * cp * cy - cr * sp * sy),
          static_cast<float>(cr * sp * cy + sr * cp * sy), static_cast<float>(cr * cp * sy - sr * sp * cy)};
}

// The flight modes glint asks for, per autopilot.
enum class AutopilotKind { kPx4, kArdupilot };

// PX4 packs its mode into HEARTBEAT.custom_mode as main mode << 16 | sub mode << 24.
namespace px4 {
inline constexpr uint32_t kMainPosctl = 3, kMainAuto = 4, kMainOffboard = 6;
inline constexpr uint32_t kSubAutoLoiter = 3;
inline constexpr uint32_t customMode(uint32_t main, uint32_t sub = 0) { return (main << 16) | (sub << 24); }
inline constexpr uint32_t mainMode(uint32_t custom) { return (custom >> 16) & 0xFF; }
inline constexpr uint32_t subMode(uint32_t custom) { return (custom >> 24) & 0xFF; }
inline constexpr uint32_t kOffboard = customMode(kMainOffboard);
inline constexpr uint32_t kHold = customMode(kMainAuto, kSubAutoLoiter);  // AUTO.LOITER ("Hold")
inline constexpr uint32_t kPosition = customMode(kMainPosctl);
}  // namespace px4
// ArduCopter's custom_mode is its mode number.
namespace ardupilot {
inline constexpr uint32_t kStabilize = 0, kGuided = 4, kLoiter = 5, kBrake = 17;
}

}  // namespace glint::autopilot
