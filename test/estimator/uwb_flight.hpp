// Flies a scenario with random velocity commands through the simulated sensors and estimates
// every neighbour of observer 0 with SwarmEstimator, against the simulator's truth: the figures
// the pipeline tests of the UWB source and of the joint refinement assert on.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>

#include "estimator/estimator_node.hpp"
#include "estimator/swarm_estimator.hpp"
#include "sensor_simulator.hpp"
#include "sim/scenario_path.hpp"

namespace glint::estimator::testing {

using glint::estimator::toSample;  // as the estimator process converts its input

struct PipelineResult {
  std::vector<double> position_errors_m;  // last 10 s, every neighbour
  std::vector<double> heading_errors_deg;
  int stale = 0;
  int rejected_ranges = 0;
  std::map<int, std::vector<double>> errors_by_neighbour_m;
  int joint_poses = 0, pairwise_poses = 0;  // which source the fresh estimates came from
  glint::estimator::RobustRangeCounts robust;  // the observer's outlier accounting at the end
};

struct FlyOptions {
  bool joint = true;         // SwarmEstimatorParams::joint
  bool hold = false;         // zero commands: only the gusts move the aircraft
  double eval_last_s = 10.0; // errors over the last this many seconds
  bool lever_arms = true;    // SwarmEstimatorParams::lever_arms
  double restart_settle_s = -1.0;  // SwarmEstimatorParams::joint.restarts.settle_s (< 0: its default)
};

// Flies the scenario with random velocity commands (so that relative motion makes the pose
// observable) and estimates every neighbour of observer 0.
inline PipelineResult fly(const std::string& kind, uint64_t seed, double duration_s, bool shuffle_arrivals,
                          double tau_s = 15.0, void (*tweak)(glint::sim::Scenario&) = nullptr, FlyOptions opt = {}) {
  auto scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath("formation-converge"));
  if (tweak) tweak(scenario);
  scenario.seed = seed;
  scenario.duration_s = duration_s;
  WorldSensorSimulator sensors(scenario);
  glint::sim::World& world = sensors.world();
  const int n = sensors.numAgents();
  glint::estimator::SwarmEstimatorParams params;
  params.kind = *glint::estimator::parseEstimatorKind(kind);
  params.pairwise.tau_s = tau_s;
  params.joint.enabled = opt.joint;
  params.lever_arms = opt.lever_arms;
  if (opt.restart_settle_s >= 0) params.joint.restarts.settle_s = opt.restart_settle_s;
  glint::estimator::SwarmEstimator estimator(0, params);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 0.25);
  std::mt19937_64 arrival_rng(seed + 1000);  // its own stream: commands stay the same
  std::vector<Eigen::Vector3d> cmd(n, Eigen::Vector3d::Zero());
  PipelineResult result;
  std::vector<glint::agent_state_t> pending;
  while (!sensors.done()) {
    if (world.utime() % 2000000 == 0)
      for (auto& c : cmd) c = opt.hold ? Eigen::Vector3d::Zero() : Eigen::Vector3d(gauss(rng), gauss(rng), 0.2 * gauss(rng));
    for (int id = 0; id < n; ++id) world.setVelocityCommand(id, cmd[id], world.utime());
    auto step = sensors.step(0.002);
    for (const auto& why : step.range_reasons) {
      ++result.rejected_ranges;  // agents flying through each other: d <= 0
      EXPECT_TRUE(why == "range not finite or not positive") << why;
    }
    for (const auto& why : step.odometry_reasons) ADD_FAILURE() << why;
    pending.insert(pending.end(), step.broadcasts.begin(), step.broadcasts.end());
    // Broadcasts from different agents may arrive in any order (each agent's own stay in order):
    // deliver every 100 ms, agents in a random order when shuffling.
    if (world.utime() % 100000 == 0) {
      std::vector<int> order(n);
      for (int id = 0; id < n; ++id) order[id] = id;
      if (shuffle_arrivals) std::shuffle(order.begin(), order.end(), arrival_rng);
      for (int id : order)
        for (const auto& s : pending) {
          if (s.sender_id == id) {
            EXPECT_TRUE(estimator.addAgentState(toSample(s)).empty());
          }
        }
      pending.clear();
    }
    // The estimator process asks at 10 Hz (the joint refinement warm-starts from call to call);
    // errors are sampled at 2 Hz over the last eval_last_s.
    if (world.utime() % 100000 != 0) continue;
    const auto poses = estimator.estimates(world.utime());
    if (world.timeSinceStart_s() > duration_s - opt.eval_last_s && world.utime() % 500000 == 0) {
      const auto truth = world.truthNow();
      const auto& me = truth.agents[0];
      const Eigen::Matrix3d R_w_l0 = Eigen::AngleAxisd(me.frame_yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      for (const auto& nb : poses) {
        if (nb.stale) { ++result.stale; continue; }
        if (nb.joint) {
          ++result.joint_poses;
        } else {
          ++result.pairwise_poses;
        }

        const auto& other = truth.agents[nb.id];
        const Eigen::Vector3d truth_rel_w = other.position_m - me.position_m;
        result.position_errors_m.push_back((R_w_l0 * nb.pose.p_m - truth_rel_w).norm());
        result.errors_by_neighbour_m[nb.id].push_back(result.position_errors_m.back());
        double dyaw = nb.pose.yaw_rad - (other.frame_yaw_offset_rad - me.frame_yaw_offset_rad);
        dyaw = std::remainder(dyaw, 2 * M_PI);
        result.heading_errors_deg.push_back(std::abs(dyaw) * 180 / M_PI);
      }
    }
  }
  result.robust = estimator.robustCounts();
  return result;
}

inline double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

inline double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

}  // namespace glint::estimator::testing
