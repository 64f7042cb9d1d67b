// Simulated sensors for the localizer tests: streams of what the agents broadcast
// (AgentStateSample / agent_state_t) from two kinds of truth, so tests state a flight, not how
// its broadcasts are assembled.
//  - KinematicSwarm: noise-free, from simple kinematics (smooth own-frame velocities, known frame
//    headings), ranges round robin, one pair every 10 ms;
//  - WorldSensorSimulator: glint::sim::World (noise, biases, outliers, gusts, as glint-sim) through
//    the agents' AgentStateBuilder (as glint-agent broadcasts it).
#pragma once

#include <glint/agent_state_t.hpp>

#include <Eigen/Geometry>

#include <random>
#include <string>
#include <utility>
#include <vector>

#include "agents/agent_state_builder.hpp"
#include "estimator/swarm_estimator.hpp"
#include "sim/messages.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"
#include "sim/world.hpp"

namespace glint::estimator::testing {

// Agent a flies smooth own-frame velocities; its frame L_a has heading theta_a in W. Every 100 ms
// each agent broadcasts its mean velocity, height and the ranges it took (one pair every 10 ms,
// round robin), so j–k ranges come twice, once from each end.
struct KinematicSwarm {
  std::vector<Eigen::Vector3d> pos_w;
  std::vector<double> theta_rad;
  int64_t utime = 0;
  size_t next_pair = 0;
  double range_offset_m = 0.0;  // added to every range (a crude fault)

  KinematicSwarm()
      : pos_w{{0, 0, 1.0}, {1.4, 0.9, 1.1}, {-1.1, 1.2, 0.9}, {-0.8, -1.5, 1.05}},
        theta_rad{0.3, -1.2, 2.5, 0.9} {}
  int size() const { return static_cast<int>(pos_w.size()); }
  Eigen::Vector3d velOwn(int a, double t_s) const {  // small, slow: a hold-like flight
    return Eigen::Vector3d(0.15 * std::sin(0.7 * t_s + a), 0.15 * std::cos(0.5 * t_s + 2 * a),
                           0.03 * std::sin(0.9 * t_s + a));
  }
  // Advances 100 ms; returns every agent's broadcast.
  std::vector<AgentStateSample> step() {
    const int n = size();
    std::vector<AgentStateSample> out(n);
    std::vector<Eigen::Vector3d> disp(n, Eigen::Vector3d::Zero());
    std::vector<std::pair<int, int>> pairs;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) pairs.emplace_back(a, b);
    for (int k = 0; k < 100; ++k) {  // 1 ms steps
      utime += 1000;
      const double t_s = utime * 1e-6;
      for (int a = 0; a < n; ++a) {
        const Eigen::Vector3d v = velOwn(a, t_s);
        disp[a] += v * 1e-3;
        pos_w[a] += Eigen::AngleAxisd(theta_rad[a], Eigen::Vector3d::UnitZ()) * v * 1e-3;
      }
      if (utime % 10000 == 0) {
        const auto [a, b] = pairs[next_pair++ % pairs.size()];
        const RangeSample r{utime, a, b, (pos_w[a] - pos_w[b]).norm() + range_offset_m};
        out[a].ranges.push_back(r);
        out[b].ranges.push_back(r);
      }
    }
    for (int a = 0; a < n; ++a) {
      out[a].utime = utime;
      out[a].id = a;
      out[a].vel_mps = disp[a] / 0.1;
      out[a].height_m = pos_w[a].z();
    }
    return out;
  }
  Eigen::Vector3d relPos(int j) const {  // j in L_0
    return Eigen::AngleAxisd(-theta_rad[0], Eigen::Vector3d::UnitZ()) * (pos_w[j] - pos_w[0]);
  }
  double relYaw(int j) const { return theta_rad[j] - theta_rad[0]; }
};

// The world's odometry and ranges into every agent's 10 Hz broadcast.
class WorldSensorSimulator {
 public:
  explicit WorldSensorSimulator(const sim::Scenario& scenario, int64_t period_us = 100000) : world_(scenario, 0) {
    std::vector<std::array<double, 3>> tags;
    for (const auto& l : scenario.uwb.tag_offsets_m) tags.push_back({l.x(), l.y(), l.z()});
    for (int id = 0; id < world_.numAgents(); ++id) builders_.emplace_back(id, period_us, tags);
  }

  struct Step {
    std::vector<glint::agent_state_t> broadcasts;  // fell due in this step, in odometry order
    std::vector<std::string> range_reasons;        // a builder refused a range (one per builder)
    std::vector<std::string> odometry_reasons;
  };

  sim::World& world() { return world_; }
  int numAgents() const { return world_.numAgents(); }
  bool done() const { return world_.done(); }

  Step step(double dt_s) {
    Step out;
    const auto events = world_.step(dt_s);
    for (const auto& r : events.ranges) {
      const auto m = sim::toMessage(r);
      for (auto& b : builders_)
        if (std::string why = b.addRange(m); !why.empty()) out.range_reasons.push_back(std::move(why));
    }
    for (const auto& o : events.odometry) {
      const auto m = sim::toMessage(o);
      if (std::string why = builders_[o.id].addOdometry(m); !why.empty()) out.odometry_reasons.push_back(std::move(why));
      if (auto state = builders_[o.id].takeDue()) out.broadcasts.push_back(*state);
    }
    return out;
  }

 private:
  sim::World world_;
  std::vector<agents::AgentStateBuilder> builders_;
};

// formation-converge's scenario with another seed and duration: the flights these tests fly.
inline sim::Scenario formationConvergeScenario(uint64_t seed, double duration_s) {
  auto scenario = sim::loadScenario(sim::resolveScenarioPath("formation-converge"));
  scenario.seed = seed;
  scenario.duration_s = duration_s;
  return scenario;
}

// Random velocity commands for every agent, new every 2 s of simulated time (σ 0.25 m/s
// horizontally, 0.05 m/s vertically): call apply() before each step of the world.
class RandomCommands {
 public:
  RandomCommands(int agents, uint64_t seed) : cmd_(agents, Eigen::Vector3d::Zero()), rng_(seed), gauss_(0.0, 0.25) {}
  void apply(sim::World& world) {
    if (world.utime() % 2000000 == 0)
      for (auto& c : cmd_) c = Eigen::Vector3d(gauss_(rng_), gauss_(rng_), 0.2 * gauss_(rng_));
    for (int id = 0; id < static_cast<int>(cmd_.size()); ++id) world.setVelocityCommand(id, cmd_[id], world.utime());
  }

 private:
  std::vector<Eigen::Vector3d> cmd_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_;
};

}  // namespace glint::estimator::testing
