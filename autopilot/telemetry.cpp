#include "autopilot/telemetry.hpp"

#include <cmath>

#include "geometry/rotation.hpp"
#include "sanity/bounds.hpp"

namespace glint::autopilot {

using sanity::secondsToUs;

namespace b = glint::sanity::bounds;

namespace {

using geometry::kPi;

bool finiteAll(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

bool velocityHolds(const Vec3& v) { return b::kSpeedMps.holds(v[0]) && b::kSpeedMps.holds(v[1]) && b::kSpeedMps.holds(v[2]); }
bool positionHolds(const Vec3& p) {
  return b::kPositionM.holds(p[0]) && b::kPositionM.holds(p[1]) && b::kPositionM.holds(p[2]);
}
// An autopilot's Euler angles: roll and pitch within the tilt bound, yaw within a turn.
bool attitudeHolds(const EulerRad& e) {
  return b::kTiltRad.holds(e.roll) && b::kTiltRad.holds(e.pitch) && std::isfinite(e.yaw) && std::fabs(e.yaw) <= 2 * kPi + 0.01;
}


}  // namespace

std::optional<OdometrySample> TelemetryAssembler::onFrame(const mavlink::Frame& frame, int64_t receive_us) {
  if (sysid_ != 0 && frame.sysid != sysid_) {
    ++counts_.other_systems;
    return std::nullopt;
  }
  switch (frame.msgid) {
    case mavlink::Attitude::kId: {
      const auto m = frame.as<mavlink::Attitude>();
      ++counts_.attitudes;
      const EulerRad e{m.roll, m.pitch, m.yaw};
      if (!attitudeHolds(e) || !finiteAll({m.rollspeed, m.pitchspeed, m.yawspeed})) {
        ++counts_.out_of_bounds;
        return std::nullopt;
      }
      const double yaw_rate = eulerYawRateNed(m.roll, m.pitch, m.pitchspeed, m.yawspeed);
      if (!b::kYawRateRadps.holds(yaw_rate)) {
        ++counts_.out_of_bounds;
        return std::nullopt;
      }
      attitude_ = Attitude{e, yaw_rate, receive_us};
      return std::nullopt;
    }
    case mavlink::DistanceSensor::kId: {
      const auto m = frame.as<mavlink::DistanceSensor>();
      ++counts_.distances;
      // Only a downward sensor tells the height; a reading outside its own range is "no reading".
      if (m.orientation != mavlink::mav_sensor_orientation::kPitch270) return std::nullopt;
      if (m.current_distance == 0 || m.current_distance < m.min_distance || m.current_distance > m.max_distance) {
        distance_.reset();
        return std::nullopt;
      }
      distance_ = std::make_pair(0.01 * m.current_distance, receive_us);
      return std::nullopt;
    }
    case mavlink::LocalPositionNed::kId: {
      ++counts_.local_positions;
      return fromLocalPosition(frame.as<mavlink::LocalPositionNed>(), receive_us);
    }
    case mavlink::Odometry::kId: {
      ++counts_.odometries;
      return fromOdometry(frame.as<mavlink::Odometry>(), receive_us);
    }
    default:
      return std::nullopt;
  }
}

std::optional<OdometrySample> TelemetryAssembler::fromLocalPosition(const mavlink::LocalPositionNed& m,
                                                                    int64_t receive_us) {
  const Vec3 pos{m.x, m.y, m.z}, vel{m.vx, m.vy, m.vz};
  if (!positionHolds(pos) || !velocityHolds(vel)) {
    ++counts_.out_of_bounds;
    return std::nullopt;
  }
  position_l_ = nedToL(pos);
  if (receive_us - last_odometry_receive_us_ <= secondsToUs(params_.odometry_preferred_s)) return std::nullopt;
  if (!attitude_ || receive_us - attitude_->receive_us > secondsToUs(params_.attitude_max_age_s)) {
    ++counts_.no_attitude;
    return std::nullopt;
  }
  const auto device_us = static_cast<int64_t>(boot_ms_.unwrap(m.time_boot_ms)) * 1000;
  return finish(device_us, vel, pos, attitude_->euler_ned, attitude_->yaw_rate_ned, receive_us);
}

std::optional<OdometrySample> TelemetryAssembler::fromOdometry(const mavlink::Odometry& m, int64_t receive_us) {
  using namespace mavlink::mav_frame;
  const bool local_ok = m.frame_id == kLocalNed || m.frame_id == kLocalFrd;
  const bool child_body = m.child_frame_id == kBodyFrd;
  const bool child_local = m.child_frame_id == kLocalNed || m.child_frame_id == kLocalFrd;
  if (!local_ok || !(child_body || child_local)) {
    ++counts_.unsupported_frame;
    return std::nullopt;
  }
  const double qn = std::sqrt(double(m.q[0]) * m.q[0] + double(m.q[1]) * m.q[1] + double(m.q[2]) * m.q[2] +
                              double(m.q[3]) * m.q[3]);
  const Vec3 pos{m.x, m.y, m.z};
  Vec3 vel{m.vx, m.vy, m.vz};
  if (!(qn > 0.9 && qn < 1.1) || !positionHolds(pos) || !velocityHolds(vel) ||
      !finiteAll({m.rollspeed, m.pitchspeed, m.yawspeed})) {
    ++counts_.out_of_bounds;
    return std::nullopt;
  }
  const EulerRad e = eulerFromQuaternionNed(m.q);
  if (child_body) {
    // Body FRD velocity into the local frame: v_ned = R(q) v_frd.
    const double w = m.q[0] / qn, x = m.q[1] / qn, y = m.q[2] / qn, z = m.q[3] / qn;
    const Vec3 v = vel;
    vel = {(1 - 2 * (y * y + z * z)) * v[0] + 2 * (x * y - w * z) * v[1] + 2 * (x * z + w * y) * v[2],
           2 * (x * y + w * z) * v[0] + (1 - 2 * (x * x + z * z)) * v[1] + 2 * (y * z - w * x) * v[2],
           2 * (x * z - w * y) * v[0] + 2 * (y * z + w * x) * v[1] + (1 - 2 * (x * x + y * y)) * v[2]};
  }
  const double yaw_rate = eulerYawRateNed(e.roll, e.pitch, m.pitchspeed, m.yawspeed);
  if (!attitudeHolds(e) || !velocityHolds(vel) || !b::kYawRateRadps.holds(yaw_rate)) {
    ++counts_.out_of_bounds;
    return std::nullopt;
  }
  position_l_ = nedToL(pos);
  last_odometry_receive_us_ = receive_us;
  if (m.time_usec > static_cast<uint64_t>(b::kUtimeMaxUs)) {
    ++counts_.out_of_bounds;
    return std::nullopt;
  }
  return finish(static_cast<int64_t>(m.time_usec), vel, pos, e, yaw_rate, receive_us);
}

std::optional<OdometrySample> TelemetryAssembler::finish(int64_t device_us, const Vec3& vel_ned, const Vec3& pos_ned,
                                                         const EulerRad& att_ned, double yaw_rate_ned,
                                                         int64_t receive_us) {
  const auto utime = clock_.map(device_us, receive_us);
  if (!utime || !glint::sanity::utimeHolds(*utime)) {
    ++counts_.time_refused;
    return std::nullopt;
  }
  OdometrySample s;
  s.utime = *utime;
  s.vel_mps = nedToL(vel_ned);
  const EulerRad att = nedToL(att_ned);
  s.roll_rad = att.roll;
  s.pitch_rad = att.pitch;
  s.yaw_rad = att.yaw;
  s.yaw_rate_radps = -yaw_rate_ned;
  if (distance_ && receive_us - distance_->second <= secondsToUs(params_.distance_max_age_s)) {
    s.height_m = heightFromDownwardRange(distance_->first, att_ned.roll, att_ned.pitch);
    s.height_from_range = true;
  } else {
    s.height_m = -pos_ned[2];
  }
  if (!b::kHeightM.holds(s.height_m)) {
    ++counts_.out_of_bounds;
    return std::nullopt;
  }
  ++counts_.samples;
  return s;
}

}  // namespace glint::autopilot
