// The UWB pipeline of one observer without a bus: simulated odometry and ranges → the agents'
// 10 Hz state broadcasts (AgentStateBuilder) → SwarmEstimator, against the simulator's truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <random>

#include "agents/agent_state_builder.hpp"
#include "estimator/swarm_estimator.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"
#include "sim/world.hpp"

namespace {

glint::estimator::AgentStateSample toSample(const glint::agent_state_t& msg) {
  glint::estimator::AgentStateSample s;
  s.utime = msg.utime;
  s.id = msg.sender_id;
  s.vel_mps = Eigen::Vector3d(msg.vel_mps[0], msg.vel_mps[1], msg.vel_mps[2]);
  s.height_m = msg.height_m;
  s.yaw_rad = msg.yaw_rad;
  for (const auto& r : msg.ranges) s.ranges.push_back({r.utime, r.initiator_id, r.responder_id, r.range_m});
  return s;
}

struct PipelineResult {
  std::vector<double> position_errors_m;  // last 10 s, every neighbour
  std::vector<double> heading_errors_deg;
  int stale = 0;
  int rejected_ranges = 0;
  std::map<int, std::vector<double>> errors_by_neighbour_m;
};

// Flies the scenario with random velocity commands (so that relative motion makes the pose
// observable) and estimates every neighbour of observer 0.
PipelineResult fly(const std::string& kind, uint64_t seed, double duration_s, bool shuffle_arrivals,
                   double tau_s = 15.0, void (*tweak)(glint::sim::Scenario&) = nullptr) {
  auto scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath("formation-converge"));
  if (tweak) tweak(scenario);
  scenario.seed = seed;
  scenario.duration_s = duration_s;
  glint::sim::World world(scenario, 0);
  const int n = world.numAgents();
  std::vector<glint::agents::AgentStateBuilder> builders;
  for (int id = 0; id < n; ++id) builders.emplace_back(id, 100000);
  glint::estimator::SwarmEstimatorParams params;
  params.kind = kind;
  params.pairwise.tau_s = tau_s;
  glint::estimator::SwarmEstimator estimator(0, params);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 0.25);
  std::mt19937_64 arrival_rng(seed + 1000);  // its own stream: commands stay the same
  std::vector<Eigen::Vector3d> cmd(n, Eigen::Vector3d::Zero());
  PipelineResult result;
  std::vector<glint::agent_state_t> pending;
  while (!world.done()) {
    if (world.utime() % 2000000 == 0)
      for (auto& c : cmd) c = Eigen::Vector3d(gauss(rng), gauss(rng), 0.2 * gauss(rng));
    for (int id = 0; id < n; ++id) world.setVelocityCommand(id, cmd[id], world.utime());
    const auto events = world.step(0.002);
    for (const auto& r : events.ranges) {
      glint::uwb_range_t m{};
      m.utime = r.utime;
      m.initiator_id = r.id_a;
      m.responder_id = r.id_b;
      m.range_m = r.range_m;
      for (auto& b : builders) {
        const std::string why = b.addRange(m);
        if (!why.empty()) ++result.rejected_ranges;  // agents flying through each other: d <= 0
        EXPECT_TRUE(why.empty() || why == "range not finite or not positive") << why;
      }
    }
    for (const auto& o : events.odometry) {
      glint::odometry_t m{};
      m.utime = o.utime;
      m.sender_id = o.id;
      for (int a = 0; a < 3; ++a) m.vel_mps[a] = o.vel_mps[a];
      m.height_m = o.height_m;
      m.yaw_rad = o.yaw_rad;
      EXPECT_TRUE(builders[o.id].addOdometry(m).empty());
      if (auto state = builders[o.id].takeDue()) pending.push_back(*state);
    }
    // Broadcasts from different agents may arrive in any order (each agent's own stay in order):
    // deliver every 100 ms, agents in a random order when shuffling.
    if (world.utime() % 100000 == 0) {
      std::vector<int> order(n);
      for (int id = 0; id < n; ++id) order[id] = id;
      if (shuffle_arrivals) std::shuffle(order.begin(), order.end(), arrival_rng);
      for (int id : order)
        for (const auto& s : pending)
          if (s.sender_id == id) EXPECT_TRUE(estimator.addAgentState(toSample(s)).empty());
      pending.clear();
    }
    if (world.timeSinceStart_s() > duration_s - 10 && world.utime() % 500000 == 0) {
      const auto truth = world.truthNow();
      const auto& me = truth.agents[0];
      const Eigen::Matrix3d R_w_l0 = Eigen::AngleAxisd(me.frame_yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      for (const auto& nb : estimator.estimates(world.utime())) {
        if (nb.stale) { ++result.stale; continue; }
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
  return result;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

// Random flight with the paper's noise and a slowly varying odometry bias (0.01 m/s, 30 s): the
// bias dominates the error (with it off the median is ~0.08 m), so a shorter forgetting time
// than the paper's 15 s does better here.
TEST(UwbPipeline, AmlEstimatesEveryNeighbourFromBroadcasts) {
  const auto r = fly("aml", 7, 40.0, /*shuffle=*/false, /*tau_s=*/6.0);
  ASSERT_GT(r.position_errors_m.size(), 40u);
  EXPECT_EQ(r.stale, 0);
  const double med = median(r.position_errors_m);
  RecordProperty("median_position_error_m", std::to_string(med));
  for (const auto& [id, errs] : r.errors_by_neighbour_m) std::printf("neighbour %d: median %.3f m\n", id, median(errs));
  EXPECT_LT(med, 0.25);
  EXPECT_LT(median(r.heading_errors_deg), 8.0);  // paper 001 flies with ~24°
  const auto r15 = fly("aml", 7, 40.0, false, 15.0);
  EXPECT_LT(median(r15.position_errors_m), 0.6);
}

TEST(UwbPipeline, ArrivalOrderOfBroadcastsDoesNotMatter) {
  const auto in_order = fly("aml", 11, 25.0, false);
  const auto shuffled = fly("aml", 11, 25.0, true);
  ASSERT_EQ(in_order.position_errors_m.size(), shuffled.position_errors_m.size());
  for (size_t k = 0; k < in_order.position_errors_m.size(); ++k)
    EXPECT_NEAR(in_order.position_errors_m[k], shuffled.position_errors_m[k], 1e-9);
}

TEST(UwbPipeline, EkfBaselineRunsOnTheSameData) {
  const auto r = fly("ekf", 7, 40.0, false);
  ASSERT_GT(r.position_errors_m.size(), 40u);
  for (double e : r.position_errors_m) EXPECT_TRUE(std::isfinite(e));
}

TEST(SwarmEstimator, RejectsBadInputWithAReason) {
  glint::estimator::SwarmEstimator est(0, {});
  glint::estimator::AgentStateSample s;
  s.utime = 100000;
  s.id = 0;
  s.ranges.push_back({90000, 0, 1, -1.0});
  s.ranges.push_back({95000, 0, 1, std::nan("")});
  const auto reasons = est.addAgentState(s);
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_NE(reasons[0].find("not positive"), std::string::npos);
  EXPECT_FALSE(est.addAgentState(s).empty());  // same utime again: out of order
  s.utime = 200000;
  s.vel_mps.x() = std::nan("");
  EXPECT_FALSE(est.addAgentState(s).empty());
  EXPECT_THROW(glint::estimator::SwarmEstimator(0, {"nope", {}, 2.0, true}), std::invalid_argument);
}

TEST(SwarmEstimator, SilentNeighbourGoesStale) {
  glint::estimator::SwarmEstimator est(0, {});
  for (int k = 1; k <= 30; ++k) {
    for (int id : {0, 1}) {
      glint::estimator::AgentStateSample s;
      s.utime = k * 100000;
      s.id = id;
      s.vel_mps = Eigen::Vector3d(id == 0 ? 0.2 * std::sin(0.3 * k) : 0.0, 0.1, 0.0);
      s.height_m = 1.0;
      if (id == 0) s.ranges.push_back({k * 100000 - 50000, 0, 1, 2.0 + 0.01 * k});
      est.addAgentState(s);
    }
  }
  auto poses = est.estimates(3000000);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_FALSE(poses[0].stale);
  EXPECT_NEAR(poses[0].age_s, 0.05, 1e-9);
  // Only the observer keeps broadcasting: after 2 s of message time the neighbour is stale.
  for (int k = 31; k <= 60; ++k) {
    glint::estimator::AgentStateSample s;
    s.utime = k * 100000;
    s.id = 0;
    s.height_m = 1.0;
    est.addAgentState(s);
  }
  poses = est.estimates(6000000);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_TRUE(poses[0].stale);
}

TEST(AgentStateBuilder, BroadcastsMeanVelocityAndItsRangesAt10Hz) {
  glint::agents::AgentStateBuilder b(2, 100000);
  std::vector<glint::agent_state_t> out;
  for (int k = 0; k <= 100; ++k) {  // 50 Hz for 2 s, velocity ramps
    glint::odometry_t o{};
    o.utime = 1000000 + k * 20000;
    o.sender_id = 2;
    o.vel_mps[0] = 0.01 * k;
    o.height_m = 1.0;
    ASSERT_TRUE(b.addOdometry(o).empty());
    glint::uwb_range_t r{};
    r.utime = o.utime + 1;
    r.initiator_id = k % 2 ? 2 : 3;
    r.responder_id = k % 2 ? 4 : 5;  // half of them do not involve agent 2
    r.range_m = 1.5;
    b.addRange(r);
    if (auto s = b.takeDue()) out.push_back(*s);
  }
  ASSERT_EQ(out.size(), 20u);
  for (const auto& s : out) {
    EXPECT_EQ(s.sender_id, 2);
    for (const auto& r : s.ranges) EXPECT_TRUE(r.initiator_id == 2 || r.responder_id == 2);
  }
  // Mean over (t-100 ms, t] of v(t') = 0.01 * k(t') held from each sample to the next.
  EXPECT_NEAR(out[5].vel_mps[0], 0.01 * (out[5].utime - 1000000) / 20000.0 - 0.02, 0.011);
  glint::odometry_t late{};
  late.utime = 1000000;  // older than what it has
  EXPECT_FALSE(b.addOdometry(late).empty());
  glint::uwb_range_t bad{};
  bad.utime = 9000000;
  bad.initiator_id = 2;
  bad.range_m = std::nan("");
  EXPECT_FALSE(b.addRange(bad).empty());
}
