// An autopilot's telemetry as glint's odometry: one sample per LOCAL_POSITION_NED (or, when the
// autopilot streams it, per ODOMETRY), with the latest ATTITUDE and the latest downward
// DISTANCE_SENSOR (else −z of the local position), converted from NED/FRD to L_i/FLU
// (autopilot/frames.hpp), stamped on the bus clock (sanity/clock_mapper.hpp), every value
// checked against the physical bounds (sanity/bounds.hpp) before it is used. The live bridge and
// glint-import's telemetry logs share it, so both publish the same ODOM_<i>.
#pragma once

#include <cstdint>
#include <optional>

#include "autopilot/frames.hpp"
#include "autopilot/mavlink_codec.hpp"
#include "sanity/clock_mapper.hpp"

namespace glint::autopilot {

using sanity::ClockMapper;
using sanity::ClockMapperParams;
using sanity::ClockMode;
using sanity::WrapUnwrapper;

// glint's odometry of one aircraft (odometry_t without the bus fields).
struct OdometrySample {
  int64_t utime = 0;                // µs, bus clock
  Vec3 vel_mps{};                   // L_i
  double height_m = 0;              // above the ground (range finder) or the local origin
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;  // FLU body in L_i, Z-Y-X
  double yaw_rate_radps = 0;        // rate of yaw_rad
  bool height_from_range = false;   // false: −z of the local position
};

struct TelemetryCounts {
  int64_t local_positions = 0, odometries = 0, attitudes = 0, distances = 0;
  int64_t samples = 0;              // odometry samples made
  int64_t out_of_bounds = 0;        // messages refused: a value beyond the physical bounds
  int64_t unsupported_frame = 0;    // ODOMETRY in a frame glint does not convert
  int64_t no_attitude = 0;          // a position without a fresh attitude: no sample
  int64_t time_refused = 0;         // a device time that did not advance
  int64_t other_systems = 0;        // telemetry from another system id than the autopilot's
};

struct TelemetryParams {
  ClockMapperParams clock;
  double attitude_max_age_s = 0.5;  // receive time between the attitude and the position
  double distance_max_age_s = 0.5;
  double odometry_preferred_s = 1.0;  // an ODOMETRY this recent: LOCAL_POSITION_NED is not used
};

class TelemetryAssembler {
 public:
  explicit TelemetryAssembler(TelemetryParams params = {}) : params_(params), clock_(params.clock) {}

  // One frame from the autopilot (already filtered to its system id by the caller, or set with
  // setSystem); receive_us: the bus clock at receipt (freshness; and the map in kHost mode).
  std::optional<OdometrySample> onFrame(const mavlink::Frame& frame, int64_t receive_us);
  // Only frames of this system are used (0: any).
  void setSystem(uint8_t sysid) { sysid_ = sysid; }

  // The latest local position in L_i (north-west-up of the autopilot's local frame), m.
  const std::optional<Vec3>& positionL() const { return position_l_; }
  const TelemetryCounts& counts() const { return counts_; }
  const ClockMapper& clock() const { return clock_; }

 private:
  std::optional<OdometrySample> fromLocalPosition(const mavlink::LocalPositionNed& m, int64_t receive_us);
  std::optional<OdometrySample> fromOdometry(const mavlink::Odometry& m, int64_t receive_us);
  std::optional<OdometrySample> finish(int64_t device_us, const Vec3& vel_ned, const Vec3& pos_ned,
                                       const EulerRad& att_ned, double yaw_rate_ned, int64_t receive_us);

  struct Attitude {
    EulerRad euler_ned;
    double yaw_rate_ned = 0;
    int64_t receive_us = 0;
  };
  TelemetryParams params_;
  ClockMapper clock_;
  WrapUnwrapper boot_ms_;
  uint8_t sysid_ = 0;
  std::optional<Attitude> attitude_;
  std::optional<std::pair<double, int64_t>> distance_;  // (height-relevant range m, receive_us)
  std::optional<Vec3> position_l_;
  int64_t last_odometry_receive_us_ = INT64_MIN / 2;
  TelemetryCounts counts_;
};

}  // namespace glint::autopilot
