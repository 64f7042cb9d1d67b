// The controller closing the loop with perfect estimates: a kinematic swarm and the simulated
// world both converge to the shape (formation error per Eq. 34 below 5 cm).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "controller/formation_controller.hpp"
#include "sim/world.hpp"

namespace glint {
namespace {

using controller::FormationController;
using controller::FormationShape;
using controller::NeighbourEstimate;

const std::string kScenarioDir = std::string(GLINT_SOURCE_DIR) + "/config/scenarios/";

Eigen::Vector3d rotZ(double yaw, const Eigen::Vector3d& v) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y(),
          v.z()};
}

FormationShape shapeOf(const sim::Scenario& s) {
  FormationShape shape;
  shape.leader_id = s.leader_id;
  for (int i = 0; i < s.numAgents(); ++i) shape.offsets_m[i] = s.formation_offsets_m[i];
  return shape;
}

// Eq. 34 with the formation frame's yaw fitted (the controller picks it, the paper's T_MF):
// the largest (or the mean) distance of a follower from its place, anchored on the leader.
double formationError(const std::vector<Eigen::Vector3d>& p, const sim::Scenario& s, bool mean = false) {
  const int leader = s.leader_id;
  std::vector<Eigen::Vector3d> pts, tgt;
  for (int i = 0; i < s.numAgents(); ++i) {
    pts.push_back(p[i] - p[leader]);
    tgt.push_back(s.formation_offsets_m[i] - s.formation_offsets_m[leader]);
  }
  double best = 1e300;
  for (int k = 0; k < 3600; ++k) {  // 0.1 degree grid
    const double yaw = k * M_PI / 1800.0;
    double worst = 0.0, sum = 0.0;
    for (int i = 0; i < s.numAgents(); ++i) {
      const double e = (pts[i] - rotZ(yaw, tgt[i])).norm();
      worst = std::max(worst, e);
      sum += e;
    }
    best = std::min(best, mean ? sum / (s.numAgents() - 1) : worst);
  }
  return best;
}

// Simple integrator: each agent flies exactly its command, rotated out of its own frame.
double flyKinematic(const sim::Scenario& s, double duration_s) {
  const int n = s.numAgents();
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  std::vector<double> frame_yaw(n);
  std::vector<Eigen::Vector3d> p(n);
  std::vector<FormationController> ctl;
  for (int i = 0; i < n; ++i) {
    frame_yaw[i] = u(rng);
    p[i] = s.agents[i].position_m;
    ctl.emplace_back(i);
    ctl.back().setShape(shapeOf(s));
  }
  const double dt = 0.1;  // the paper's 10 Hz control loop
  for (int k = 0; k * dt < duration_s; ++k) {
    const int64_t now = static_cast<int64_t>(k) * 100000;
    std::vector<Eigen::Vector3d> v(n);
    for (int i = 0; i < n; ++i) {
      std::vector<NeighbourEstimate> est;
      for (int j = 0; j < n; ++j) {
        if (j != i) est.push_back({j, rotZ(-frame_yaw[i], p[j] - p[i]), now, true});
      }
      const auto cmd = ctl[i].compute(now, est);
      EXPECT_FALSE(cmd.hovering()) << cmd.reason;
      v[i] = rotZ(frame_yaw[i], cmd.vel_mps);
    }
    for (int i = 0; i < n; ++i) p[i] += v[i] * dt;
  }
  EXPECT_LT((p[s.leader_id] - s.agents[s.leader_id].position_m).norm(), 1e-12) << "the leader moved";
  return formationError(p, s);
}

TEST(ControllerClosedLoop, KinematicSwarmConvergesToTheShape) {
  const sim::Scenario five = sim::loadScenario(kScenarioDir + "formation-converge.yaml");
  EXPECT_GT(formationError([&] {
              std::vector<Eigen::Vector3d> p;
              for (const auto& a : five.agents) p.push_back(a.position_m);
              return p;
            }(), five), 1.0);  // it really starts off its places
  EXPECT_LT(flyKinematic(five, 60.0), 0.05);
  EXPECT_LT(flyKinematic(sim::resizeScenario(five, 10), 90.0), 0.05);
}

// The kinematic swarm again, but the leader drifts at leader_vel_mps (world frame) the way its
// odometry's bias makes it drift; the followers use params. The mean follower error (Eq. 34,
// leader-anchored) over the last 20 s.
double driftingLeaderLag(const sim::Scenario& s, const controller::ControllerParams& params,
                         const Eigen::Vector3d& leader_vel_mps, double duration_s) {
  const int n = s.numAgents();
  std::vector<Eigen::Vector3d> p(n);
  std::vector<FormationController> ctl;
  for (int i = 0; i < n; ++i) {
    p[i] = s.agents[i].position_m;
    ctl.emplace_back(i, params);
    ctl.back().setShape(shapeOf(s));
  }
  const double dt = 0.1;
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k * dt < duration_s; ++k) {
    const int64_t now = static_cast<int64_t>(k) * 100000;
    std::vector<Eigen::Vector3d> v(n, leader_vel_mps);
    for (int i = 0; i < n; ++i) {
      if (i == s.leader_id) continue;
      std::vector<NeighbourEstimate> est;
      for (int j = 0; j < n; ++j) {
        if (j != i) est.push_back({j, p[j] - p[i], now, true});
      }
      v[i] = ctl[i].compute(now, est).vel_mps;
    }
    for (int i = 0; i < n; ++i) p[i] += v[i] * dt;
    if (k * dt >= duration_s - 20.0) {
      sum += formationError(p, s, true);
      ++count;
    }
  }
  return sum / count;
}

TEST(ControllerClosedLoop, TheSwarmKeepsUpWithADriftingLeader) {
  // A leader drifting at 2 cm/s. With the paper's equal weights the swarm as a whole follows it
  // with the time constant (n-1)/k_xy and settles v (n-1)/k_xy behind: 0.08 m at five aircraft,
  // 0.38 m at twenty. The default weighs the leader as much as all the others: 2 v / k_xy.
  const sim::Scenario five = sim::loadScenario(kScenarioDir + "formation-converge.yaml");
  const Eigen::Vector3d drift(0.02, 0.0, 0.0);
  controller::ControllerParams paper;
  paper.leader_weight = 1.0;
  for (int n : {5, 20}) {
    const sim::Scenario s = n == 5 ? five : sim::resizeScenario(five, n);
    const double lag_paper = driftingLeaderLag(s, paper, drift, 120.0);
    const double lag_auto = driftingLeaderLag(s, controller::ControllerParams{}, drift, 120.0);
    // The yaw fit absorbs a little of a common shift: at most the shift, not much less.
    EXPECT_LT(lag_paper, 0.02 * (n - 1) * 1.02) << n;
    EXPECT_GT(lag_paper, 0.02 * (n - 1) * 0.7) << n;
    EXPECT_LT(lag_auto, 0.04 * 1.02) << n;
    EXPECT_GT(lag_auto, 0.04 * 0.7) << n;
    RecordProperty("lag_paper_m_" + std::to_string(n), std::to_string(lag_paper));
    RecordProperty("lag_auto_m_" + std::to_string(n), std::to_string(lag_auto));
  }
}

struct FlightResult {
  double final_error_m = 0.0;  // largest follower error at the end
  double mean_error_m = 0.0;   // mean over followers and over time after settle_s
  double leader_drift_m = 0.0;
};

// The simulated world: lag, limits and own frames are real; the estimates are the truth rotated
// into each agent's own frame. With hold_leader the leader holds on its true own-frame position
// (what integrated odometry gives without bias).
FlightResult flyWorld(sim::Scenario s, double duration_s, bool hold_leader = false, double settle_s = 20.0) {
  sim::World w(s);
  const int n = s.numAgents();
  std::vector<FormationController> ctl;
  controller::ControllerParams params;
  params.leader_hold_position = hold_leader;
  for (int i = 0; i < n; ++i) {
    ctl.emplace_back(i, params);
    ctl.back().setShape(shapeOf(s));
  }
  double error_sum = 0.0;
  int error_count = 0;
  const Eigen::Vector3d leader0 = w.truth(s.leader_id).position_m;
  const int steps = static_cast<int>(duration_s / 0.002);
  for (int k = 0; k < steps; ++k) {
    if (k % 50 == 0) {  // 10 Hz
      const sim::TruthEvent t = w.truthNow();
      for (int i = 0; i < n; ++i) {
        std::vector<NeighbourEstimate> est;
        for (int j = 0; j < n; ++j) {
          if (j == i) continue;
          const Eigen::Vector3d d = t.agents[j].position_m - t.agents[i].position_m;
          est.push_back({j, rotZ(-t.agents[i].frame_yaw_offset_rad, d), t.utime, true});
        }
        const Eigen::Vector3d own = rotZ(-t.agents[i].frame_yaw_offset_rad, t.agents[i].position_m);
        w.setVelocityCommand(i, ctl[i].compute(t.utime, est, own).vel_mps, t.utime);
      }
      if (k % 250 == 0 && w.timeSinceStart_s() >= settle_s) {  // 2 Hz
        std::vector<Eigen::Vector3d> p;
        for (const auto& a : t.agents) p.push_back(a.position_m);
        error_sum += formationError(p, s, true);
        ++error_count;
      }
    }
    w.step(0.002);
  }
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.push_back(w.truth(i).position_m);
  FlightResult r;
  r.leader_drift_m = (p[s.leader_id] - leader0).norm();
  r.final_error_m = formationError(p, s);
  r.mean_error_m = error_count > 0 ? error_sum / error_count : 0.0;
  return r;
}

TEST(ControllerClosedLoop, SimulatedWorldConvergesWithPerfectEstimates) {
  sim::Scenario s = sim::loadScenario(kScenarioDir + "formation-converge.yaml");
  s.noise = sim::NoiseParams::none();
  s.noise.heading_drift_max_rad = 3.0 * M_PI / 180.0;  // drifting own frames are fine
  const FlightResult r = flyWorld(s, 60.0);
  EXPECT_LT(r.final_error_m, 0.05);
  EXPECT_LT(r.mean_error_m, 0.05);  // converged within 20 s
  EXPECT_LT(r.leader_drift_m, 1e-9);
  RecordProperty("formation_error_m", std::to_string(r.final_error_m));
}

TEST(ControllerClosedLoop, GustsOnlyShakeTheFormationSlightly) {
  // The scenario's gusts, every other noise off: the error budget left to the estimator.
  sim::Scenario s = sim::loadScenario(kScenarioDir + "formation-converge.yaml");
  const double gust = s.noise.gust_sigma_mps2, gust_tau = s.noise.gust_tau_s;
  s.noise = sim::NoiseParams::none();
  s.noise.gust_sigma_mps2 = gust;
  s.noise.gust_tau_s = gust_tau;
  const FlightResult drifting = flyWorld(s, 60.0, false);
  const FlightResult holding = flyWorld(s, 60.0, true);
  EXPECT_LT(drifting.mean_error_m, 0.20);
  EXPECT_LT(holding.mean_error_m, 0.12);
  EXPECT_LT(holding.leader_drift_m, 0.1);
  RecordProperty("mean_error_leader_drifting_m", std::to_string(drifting.mean_error_m));
  RecordProperty("mean_error_leader_holding_m", std::to_string(holding.mean_error_m));
  RecordProperty("leader_drift_zero_command_m", std::to_string(drifting.leader_drift_m));
}

TEST(ControllerClosedLoop, TakingOffInFormationHoldsIt) {
  sim::Scenario s = sim::loadScenario(kScenarioDir + "formation-hold.yaml");
  s.noise = sim::NoiseParams::none();
  const FlightResult r = flyWorld(s, 15.0, false, 0.0);
  EXPECT_LT(r.final_error_m, 0.05);
  EXPECT_LT(r.mean_error_m, 0.05);
}

}  // namespace
}  // namespace glint
