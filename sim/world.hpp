// Deterministic swarm world: velocity-tracking aircraft, UWB ranging schedule, odometry, truth.
// The caller advances it in fixed steps; nothing here reads the wall clock.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sim/events.hpp"
#include "sim/ranging_schedule.hpp"
#include "sim/scenario.hpp"

namespace glint::sim {

class World {
 public:
  // Validates the scenario (throws ScenarioError) and seeds every random stream from
  // scenario.seed. Sim time starts at start_utime (µs).
  explicit World(const Scenario& scenario, int64_t start_utime = 0);

  // Advances the world by dt_s (rounded to whole µs, > 0) and returns the events whose scheduled
  // time falls in (t, t + dt], stamped with that scheduled time, each vector in time order.
  StepEvents step(double dt_s);

  // Velocity command for aircraft id, expressed in ITS OWN odometry frame L_i (the only frame its
  // controller knows); utime is the command's time (glint-sim gives its own receipt time; a later
  // stamp counts as now). It is clamped to the aircraft's limits and used until it is older than
  // dynamics.command_timeout_s, then the aircraft hovers. Returns false (and ignores it) for an
  // unknown id or a non-finite vector. Ignored during the built-in takeoff.
  bool setVelocityCommand(int id, const Eigen::Vector3d& vel_own_mps, int64_t utime);

  int64_t utime() const { return now_utime_; }
  double timeSinceStart_s() const { return 1e-6 * static_cast<double>(now_utime_ - start_utime_); }
  bool done() const { return timeSinceStart_s() >= scenario_.duration_s; }
  int numAgents() const { return static_cast<int>(agents_.size()); }
  const Scenario& scenario() const { return scenario_; }

  AgentTruth truth(int id) const;  // instantaneous truth of one aircraft
  TruthEvent truthNow() const;     // all aircraft, stamped now
  // Every pair in the round-robin ranging order (the paper's: 0-1, 0-2, ..., 0-(N-1), 1-2, ...,
  // (N-2)-(N-1)); the schedule picks one per slot (round robin unless the swarm is large).
  const std::vector<std::pair<int, int>>& rangingPairs() const { return pairs_; }
  const RangingSchedule& rangingSchedule() const { return *schedule_; }
  // Whether the command currently applied to id is fresh (false: hovering or taking off).
  bool commandActive(int id) const;

 private:
  struct Agent {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();         // world
    Eigen::Vector3d v = Eigen::Vector3d::Zero();         // world
    Eigen::Vector3d a_thrust = Eigen::Vector3d::Zero();  // velocity-loop acceleration, world
    Eigen::Vector3d gust = Eigen::Vector3d::Zero();      // disturbance acceleration, world
    double yaw_rad = 0.0;                                // world heading (held constant)
    double frame_yaw0_rad = 0.0;                         // own frame offset at start
    double gyro_bias_radps = 0.0;                        // makes the own frame drift
    Eigen::Vector3d odom_bias = Eigen::Vector3d::Zero(); // own frame
    Eigen::Vector3d cmd_own = Eigen::Vector3d::Zero();
    int64_t cmd_utime = 0;
    bool has_cmd = false;
    int64_t next_odom_utime = 0;
  };

  double frameYawOffset(const Agent& a) const;
  bool inTakeoff() const;
  void integrate(double dt_s);
  void emitRanges(int64_t until_utime, StepEvents* out);
  void emitOdometry(int64_t until_utime, StepEvents* out);
  void emitTruth(int64_t until_utime, StepEvents* out);

  Scenario scenario_;
  int64_t start_utime_;
  int64_t now_utime_;
  std::vector<Agent> agents_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<double> pair_bias_m_;
  std::vector<std::size_t> pair_slot_count_;  // ranging slots so far per pair (tag round robin)
  std::optional<RangingSchedule> schedule_;
  int64_t range_period_us_;
  int64_t odom_period_us_;
  int64_t truth_period_us_;
  int64_t next_range_utime_;
  int64_t next_truth_utime_;
  // One random stream per purpose (each with its own distributions, which cache state), so that
  // e.g. changing the odometry rate leaves the range noise unchanged.
  struct Stream {
    std::mt19937_64 engine;
    std::normal_distribution<double> normal{0.0, 1.0};
    std::uniform_real_distribution<double> uniform{0.0, 1.0};
    double gauss() { return normal(engine); }
    double uni() { return uniform(engine); }
  };
  Stream rng_init_;
  Stream rng_dynamics_;
  Stream rng_range_;
  Stream rng_odom_;
};

}  // namespace glint::sim
