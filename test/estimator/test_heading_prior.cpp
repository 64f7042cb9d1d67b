// The joint refinement's heading prior on a simulated flight like formation-converge's: the
// followers move for a few seconds, then the swarm hovers with drifting odometry biases for most
// of a minute. Once the gathering has left the joint window, an estimator that keeps what the
// window said of each heading (SwarmEstimatorParams::joint.heading_prior.enabled) holds the headings;
// without it they wander (the biases absorb most of a hover's motion).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "estimator/estimator_node.hpp"
#include "estimator/swarm_estimator.hpp"
#include "sensor_simulator.hpp"
#include "sim/scenario_path.hpp"

using namespace glint::estimator;
using glint::estimator::testing::WorldSensorSimulator;

namespace {

struct HoverErrors {
  double heading_deg = 0.0;   // mean over the neighbours and the hover's second half
  double position_m = 0.0;
};

// Mean absolute heading and position errors of observer `self` over [from_s, end] of a flight
// whose followers fly 0.25 m/s for `move_s` (each its own direction), then hover.
HoverErrors fly(bool heading_prior, uint64_t seed, double move_s, double from_s, int self) {
  WorldSensorSimulator sensors(glint::estimator::testing::formationConvergeScenario(seed, 60.0));
  glint::sim::World& world = sensors.world();
  const int n = sensors.numAgents();
  SwarmEstimatorParams params;
  params.joint.heading_prior.enabled = heading_prior;
  SwarmEstimator est(self, params);
  double heading_sum = 0.0, position_sum = 0.0;
  int count = 0;
  while (!sensors.done()) {
    const double t_s = world.timeSinceStart_s();
    for (int id = 0; id < n; ++id) {
      const double dir_rad = 2.0 * M_PI * id / n;
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      if (id > 0 && t_s < move_s) v = 0.25 * Eigen::Vector3d(std::cos(dir_rad), std::sin(dir_rad), 0.0);
      world.setVelocityCommand(id, v, world.utime());
    }
    const auto step = sensors.step(0.002);
    for (const auto& b : step.broadcasts) est.addAgentState(toSample(b));
    if (world.utime() % 500000 != 0) continue;
    const auto poses = est.estimates(world.utime());
    if (t_s < from_s) continue;
    const auto truth = world.truthNow();
    const auto& me = truth.agents[self];
    for (const auto& nb : poses) {
      if (!nb.pose.valid || nb.stale) continue;
      const auto& other = truth.agents[nb.id];
      const double yaw_true_rad = other.frame_yaw_offset_rad - me.frame_yaw_offset_rad;
      heading_sum += std::abs(std::remainder(nb.pose.yaw_rad - yaw_true_rad, 2 * M_PI)) * 180.0 / M_PI;
      const Eigen::Vector3d d_w = other.position_m - me.position_m;
      position_sum += (Eigen::AngleAxisd(me.frame_yaw_offset_rad, Eigen::Vector3d::UnitZ()) * nb.pose.p_m - d_w).norm();
      ++count;
    }
  }
  HoverErrors e;
  if (count > 0) {
    e.heading_deg = heading_sum / count;
    e.position_m = position_sum / count;
  }
  return e;
}

}  // namespace

TEST(HeadingPrior, HoldsTheHeadingsOnceTheGatheringLeftTheWindow) {
  double with_deg = 0.0, without_deg = 0.0, with_m = 0.0, without_m = 0.0;
  for (uint64_t seed : {7u, 3u}) {
    const HoverErrors with = fly(true, seed, 6.0, 30.0, 1);
    const HoverErrors without = fly(false, seed, 6.0, 30.0, 1);
    std::printf("seed %llu: heading %.1f deg with the prior, %.1f without; position %.3f m, %.3f m\n",
                static_cast<unsigned long long>(seed), with.heading_deg, without.heading_deg, with.position_m,
                without.position_m);
    with_deg += with.heading_deg / 2;
    without_deg += without.heading_deg / 2;
    with_m += with.position_m / 2;
    without_m += without.position_m / 2;
  }
  // Measured: 3.6 and 3.4° with the prior, 16.1 and 8.9° without; 0.18 / 0.15 m against 0.65 / 0.24 m.
  EXPECT_GT(with_deg, 0.0);
  EXPECT_LT(with_deg, 6.0);
  EXPECT_LT(with_deg, 0.5 * without_deg);
  EXPECT_LT(with_m, 0.8 * without_m);
}
