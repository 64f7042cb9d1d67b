#include "sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "geometry/rotation.hpp"

namespace glint::sim {

namespace {

using geometry::rotZ;
using geometry::wrapAngle;

using geometry::kPi;
constexpr double kGravity_mps2 = 9.81;

void clampVelocity(const DynamicsParams& d, Eigen::Vector3d* v) {
  const double h = std::hypot(v->x(), v->y());
  if (h > d.max_speed_xy_mps) {
    v->x() *= d.max_speed_xy_mps / h;
    v->y() *= d.max_speed_xy_mps / h;
  }
  v->z() = std::clamp(v->z(), -d.max_speed_z_mps, d.max_speed_z_mps);
}

int64_t periodUs(double rate_hz) {
  return std::max<int64_t>(1, std::llround(1e6 / rate_hz));
}

std::mt19937_64 makeEngine(uint64_t seed, uint32_t stream) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), stream};
  return std::mt19937_64(seq);
}

}  // namespace

World::World(const Scenario& scenario, int64_t start_utime)
    : scenario_(scenario),
      start_utime_(start_utime),
      now_utime_(start_utime),
      range_period_us_(0),
      odom_period_us_(0),
      truth_period_us_(0),
      next_range_utime_(0),
      next_truth_utime_(0) {
  validateScenario(scenario_, scenario_.name);
  rng_init_.engine = makeEngine(scenario_.seed, 1);
  rng_dynamics_.engine = makeEngine(scenario_.seed, 2);
  rng_range_.engine = makeEngine(scenario_.seed, 3);
  rng_odom_.engine = makeEngine(scenario_.seed, 4);

  const NoiseParams& z = scenario_.noise;
  const int n = scenario_.numAgents();
  range_period_us_ = periodUs(scenario_.rates.ranging_hz);
  odom_period_us_ = periodUs(scenario_.rates.odometry_hz);
  truth_period_us_ = periodUs(scenario_.rates.truth_hz);
  next_range_utime_ = start_utime_ + range_period_us_;
  next_truth_utime_ = start_utime_ + truth_period_us_;

  // Gyro bias drawn so that the heading drift stays within the limit over the scenario.
  const double drift_rate_max = z.heading_drift_max_rad / std::max(scenario_.duration_s, 1.0);
  for (int i = 0; i < n; ++i) {
    const AgentInit& init = scenario_.agents[static_cast<std::size_t>(i)];
    Agent a;
    a.p = init.position_m;
    a.yaw_rad = wrapAngle(init.yaw_rad);
    const double drawn_offset = kPi * (2.0 * rng_init_.uni() - 1.0);  // drawn always: stable streams
    a.frame_yaw0_rad = init.frame_yaw_offset_rad ? wrapAngle(*init.frame_yaw_offset_rad) : drawn_offset;
    a.gyro_bias_radps = drift_rate_max * (2.0 * rng_init_.uni() - 1.0);
    for (int k = 0; k < 3; ++k) {
      a.odom_bias[k] = z.odom_bias_sigma_mps * rng_init_.gauss();  // start in the stationary law
      a.gust[k] = z.gust_sigma_mps2 * (k == 2 ? z.gust_z_scale : 1.0) * rng_init_.gauss();
    }
    // Stagger the aircraft's odometry samples over the period, as unsynchronised aircraft do.
    a.next_odom_utime = start_utime_ + odom_period_us_ + (odom_period_us_ * i) / n;
    agents_.push_back(a);
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      pairs_.emplace_back(i, j);
      pair_bias_m_.push_back(z.range_bias_m + z.range_pair_bias_sigma_m * rng_init_.gauss());
    }
  }
  pair_slot_count_.assign(pairs_.size(), 0);
  schedule_.emplace(scenario_, pairs_);
}

double World::frameYawOffset(const Agent& a) const {
  // Odometry yaw = world yaw - offset integrates the gyro bias, so the offset drifts by -bias.
  return wrapAngle(a.frame_yaw0_rad - a.gyro_bias_radps * timeSinceStart_s());
}

bool World::inTakeoff() const {
  return scenario_.takeoff_height_m > 0.0 && timeSinceStart_s() < scenario_.takeoff_duration_s;
}

bool World::setVelocityCommand(int id, const Eigen::Vector3d& vel_own_mps, int64_t utime) {
  if (id < 0 || id >= numAgents() || !vel_own_mps.allFinite()) return false;
  Agent& a = agents_[static_cast<std::size_t>(id)];
  // A finite but huge command (1.7e308) would overflow to inf in the rotation to the world frame
  // and leave NaN for good: scaled down here (direction kept), then step() clamps it to the
  // aircraft's limits as every command (an ordinary command passes unchanged, bit for bit).
  Eigen::Vector3d v = vel_own_mps;
  const double m = v.cwiseAbs().maxCoeff();
  if (m > 1e3) v *= 1e3 / m;
  a.cmd_own = v;
  // The timeout runs from the command's time, never later than now: a stamp in the future cannot
  // keep a command standing.
  a.cmd_utime = std::min(utime, now_utime_);
  a.has_cmd = true;
  return true;
}

bool World::commandActive(int id) const {
  if (id < 0 || id >= numAgents() || inTakeoff()) return false;
  const Agent& a = agents_[static_cast<std::size_t>(id)];
  const auto timeout_us = static_cast<int64_t>(std::llround(scenario_.dynamics.command_timeout_s * 1e6));
  return a.has_cmd && now_utime_ - a.cmd_utime <= timeout_us;
}

StepEvents World::step(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || dt_s > 1.0) {
    throw std::invalid_argument("World::step: dt_s must be in (0, 1] s");
  }
  const int64_t dt_us = std::max<int64_t>(1, std::llround(dt_s * 1e6));
  integrate(1e-6 * static_cast<double>(dt_us));
  now_utime_ += dt_us;
  StepEvents out;
  emitRanges(now_utime_, &out);
  emitOdometry(now_utime_, &out);
  emitTruth(now_utime_, &out);
  return out;
}

void World::integrate(double dt_s) {
  const DynamicsParams& d = scenario_.dynamics;
  const NoiseParams& z = scenario_.noise;
  const bool takeoff = inTakeoff();
  const double phi = std::exp(-dt_s / z.gust_tau_s);
  const double drive = std::sqrt(std::max(0.0, 1.0 - phi * phi));
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& a = agents_[i];
    Eigen::Vector3d v_cmd = Eigen::Vector3d::Zero();  // world
    const auto& path = scenario_.agents[i].path;
    if (takeoff) {
      v_cmd.z() = d.takeoff_gain_1ps * (scenario_.takeoff_height_m - a.p.z());
    } else if (!path.empty()) {
      // Scripted flight (a scenario path): feed-forward of the path's velocity plus a position
      // loop on it; velocity commands are ignored.
      Eigen::Vector3d v_path;
      const Eigen::Vector3d p_path = pathPosition(path, timeSinceStart_s(), &v_path);
      v_cmd = v_path + d.takeoff_gain_1ps * (p_path - a.p);
    } else if (commandActive(static_cast<int>(i))) {
      v_cmd = rotZ(frameYawOffset(a), a.cmd_own);  // own frame -> world
    }  // else hover: zero velocity
    clampVelocity(d, &v_cmd);

    Eigen::Vector3d a_cmd = (v_cmd - a.v) / d.tau_s;
    const double an = a_cmd.norm();
    if (an > d.max_accel_mps2) a_cmd *= d.max_accel_mps2 / an;

    for (int k = 0; k < 3; ++k) {
      const double sigma = z.gust_sigma_mps2 * (k == 2 ? z.gust_z_scale : 1.0);
      a.gust[k] = phi * a.gust[k] + drive * sigma * rng_dynamics_.gauss();
    }
    // Sitting on the floor with no climb commanded: nothing moves, gusts do not slide it.
    if (a.p.z() <= 0.0 && v_cmd.z() <= 0.0) {
      a.v.setZero();
      a.a_thrust.setZero();
      continue;
    }
    a.v += (a_cmd + a.gust) * dt_s;
    clampVelocity(d, &a.v);
    a.p += a.v * dt_s;
    if (a.p.z() < 0.0) {
      a.p.z() = 0.0;
      a.v.z() = std::max(0.0, a.v.z());
    }
    a.a_thrust = a_cmd;
  }
}

void World::emitRanges(int64_t until_utime, StepEvents* out) {
  const NoiseParams& z = scenario_.noise;
  while (next_range_utime_ <= until_utime) {
    const int64_t t = next_range_utime_;
    next_range_utime_ += range_period_us_;
    if (pairs_.empty()) continue;
    const std::size_t k = schedule_->next(t);
    // Draw every number in every slot so one outcome never shifts the later noise.
    const double u_drop = rng_range_.uni();
    const double n = rng_range_.gauss();
    const double u_out = rng_range_.uni();
    const double u_mag = rng_range_.uni();
    const bool dropped = u_drop < z.range_drop_prob;
    schedule_->report(k, !dropped, t);
    if (dropped) continue;
    const auto [ia, ib] = pairs_[k];
    // Between two antennas: the pair's next combination of tags, round robin (none: the bodies).
    const std::vector<Eigen::Vector3d>& tags = scenario_.uwb.tag_offsets_m;
    int tag_a = -1, tag_b = -1;
    Eigen::Vector3d lever_a = Eigen::Vector3d::Zero(), lever_b = Eigen::Vector3d::Zero();
    const Agent& A = agents_[static_cast<std::size_t>(ia)];
    const Agent& B = agents_[static_cast<std::size_t>(ib)];
    if (!tags.empty()) {
      const std::size_t nt = tags.size(), combo = pair_slot_count_[k]++ % (nt * nt);
      tag_a = static_cast<int>(combo / nt);
      tag_b = static_cast<int>(combo % nt);
      lever_a = rotZ(A.yaw_rad, tags[static_cast<std::size_t>(tag_a)]);  // body → world (tilt neglected)
      lever_b = rotZ(B.yaw_rad, tags[static_cast<std::size_t>(tag_b)]);
    }
    const double true_m = ((A.p + lever_a) - (B.p + lever_b)).norm();
    double r = true_m + pair_bias_m_[k] + z.range_sigma_m * n;
    const bool nlos = u_out < z.range_outlier_prob;
    if (nlos) r += z.range_outlier_min_m + u_mag * (z.range_outlier_max_m - z.range_outlier_min_m);
    out->ranges.push_back(RangeEvent{t, ia, ib, std::max(0.0, r), tag_a, tag_b, nlos});
  }
}

void World::emitOdometry(int64_t until_utime, StepEvents* out) {
  const NoiseParams& z = scenario_.noise;
  const double period_s = 1e-6 * static_cast<double>(odom_period_us_);
  const double phi = std::exp(-period_s / z.odom_bias_tau_s);
  const double drive = std::sqrt(std::max(0.0, 1.0 - phi * phi));
  const std::size_t first = out->odometry.size();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& a = agents_[i];
    while (a.next_odom_utime <= until_utime) {
      OdometryEvent e;
      e.utime = a.next_odom_utime;
      e.id = static_cast<int>(i);
      a.next_odom_utime += odom_period_us_;
      const double offset = frameYawOffset(a);
      Eigen::Vector3d noise;
      for (int k = 0; k < 3; ++k) noise[k] = z.odom_vel_sigma_mps * rng_odom_.gauss();
      e.vel_mps = rotZ(-offset, a.v) + a.odom_bias + noise;  // world -> own frame
      for (int k = 0; k < 3; ++k) {
        a.odom_bias[k] = phi * a.odom_bias[k] + drive * z.odom_bias_sigma_mps * rng_odom_.gauss();
      }
      e.height_m = std::max(0.0, a.p.z() + z.height_sigma_m * rng_odom_.gauss());
      // Tilt that produces the velocity loop's acceleration (heading frame, FLU).
      const Eigen::Vector3d acc_h = rotZ(-a.yaw_rad, a.a_thrust);
      const double thrust_z = kGravity_mps2 + acc_h.z();
      e.pitch_rad = std::atan2(acc_h.x(), thrust_z) + z.attitude_sigma_rad * rng_odom_.gauss();
      e.roll_rad = std::atan2(-acc_h.y(), thrust_z) + z.attitude_sigma_rad * rng_odom_.gauss();
      e.yaw_rad = wrapAngle(a.yaw_rad - offset + z.yaw_sigma_rad * rng_odom_.gauss());
      e.yaw_rate_radps = a.gyro_bias_radps + z.yaw_rate_sigma_radps * rng_odom_.gauss();
      out->odometry.push_back(e);
    }
  }
  std::sort(out->odometry.begin() + static_cast<std::ptrdiff_t>(first), out->odometry.end(),
            [](const OdometryEvent& x, const OdometryEvent& y) {
              return x.utime != y.utime ? x.utime < y.utime : x.id < y.id;
            });
}

void World::emitTruth(int64_t until_utime, StepEvents* out) {
  while (next_truth_utime_ <= until_utime) {
    TruthEvent e = truthNow();
    e.utime = next_truth_utime_;
    out->truth.push_back(std::move(e));
    next_truth_utime_ += truth_period_us_;
  }
}

AgentTruth World::truth(int id) const {
  if (id < 0 || id >= numAgents()) throw std::out_of_range("World::truth: unknown agent id");
  const Agent& a = agents_[static_cast<std::size_t>(id)];
  AgentTruth t;
  t.id = id;
  t.position_m = a.p;
  t.vel_mps = a.v;
  t.yaw_rad = a.yaw_rad;
  t.frame_yaw_offset_rad = frameYawOffset(a);
  return t;
}

TruthEvent World::truthNow() const {
  TruthEvent e;
  e.utime = now_utime_;
  for (int i = 0; i < numAgents(); ++i) e.agents.push_back(truth(i));
  return e;
}

}  // namespace glint::sim
