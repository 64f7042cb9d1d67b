// The UWB pipeline of one observer without a bus: simulated odometry and ranges → the agents'
// 10 Hz state broadcasts (AgentStateBuilder) → SwarmEstimator, against the simulator's truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <random>

#include "agents/agent_state_builder.hpp"
#include "estimator/estimator_node.hpp"
#include "estimator/swarm_estimator.hpp"
#include "sim/messages.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_path.hpp"
#include "sim/world.hpp"

namespace {

using glint::estimator::toSample;  // as the estimator process converts its input

struct PipelineResult {
  std::vector<double> position_errors_m;  // last 10 s, every neighbour
  std::vector<double> heading_errors_deg;
  int stale = 0;
  int rejected_ranges = 0;
  std::map<int, std::vector<double>> errors_by_neighbour_m;
  int joint_poses = 0, pairwise_poses = 0;  // which source the fresh estimates came from
};

struct FlyOptions {
  bool joint = true;         // SwarmEstimatorParams::joint
  bool hold = false;         // zero commands: only the gusts move the aircraft
  double eval_last_s = 10.0; // errors over the last this many seconds
};

// Flies the scenario with random velocity commands (so that relative motion makes the pose
// observable) and estimates every neighbour of observer 0.
PipelineResult fly(const std::string& kind, uint64_t seed, double duration_s, bool shuffle_arrivals,
                   double tau_s = 15.0, void (*tweak)(glint::sim::Scenario&) = nullptr,
                   FlyOptions opt = {}) {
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
  params.joint = opt.joint;
  glint::estimator::SwarmEstimator estimator(0, params);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 0.25);
  std::mt19937_64 arrival_rng(seed + 1000);  // its own stream: commands stay the same
  std::vector<Eigen::Vector3d> cmd(n, Eigen::Vector3d::Zero());
  PipelineResult result;
  std::vector<glint::agent_state_t> pending;
  while (!world.done()) {
    if (world.utime() % 2000000 == 0)
      for (auto& c : cmd) c = opt.hold ? Eigen::Vector3d::Zero() : Eigen::Vector3d(gauss(rng), gauss(rng), 0.2 * gauss(rng));
    for (int id = 0; id < n; ++id) world.setVelocityCommand(id, cmd[id], world.utime());
    const auto events = world.step(0.002);
    for (const auto& r : events.ranges) {
      const auto m = glint::sim::toMessage(r);
      for (auto& b : builders) {
        const std::string why = b.addRange(m);
        if (!why.empty()) ++result.rejected_ranges;  // agents flying through each other: d <= 0
        EXPECT_TRUE(why.empty() || why == "range not finite or not positive") << why;
      }
    }
    for (const auto& o : events.odometry) {
      const auto m = glint::sim::toMessage(o);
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

namespace {

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

struct Comparison {
  std::vector<double> pos_m, head_deg;
  std::vector<double> seed_median_pos_m, seed_median_head_deg;
  int joint_poses = 0, pairwise_poses = 0;
};

Comparison flyMany(bool joint, bool hold, const std::vector<uint64_t>& seeds, double duration_s,
                   double eval_last_s, double tau_s) {
  Comparison c;
  for (uint64_t seed : seeds) {
    const auto r = fly("aml", seed, duration_s, false, tau_s, nullptr, FlyOptions{joint, hold, eval_last_s});
    c.pos_m.insert(c.pos_m.end(), r.position_errors_m.begin(), r.position_errors_m.end());
    c.head_deg.insert(c.head_deg.end(), r.heading_errors_deg.begin(), r.heading_errors_deg.end());
    c.seed_median_pos_m.push_back(median(r.position_errors_m));
    c.seed_median_head_deg.push_back(median(r.heading_errors_deg));
    c.joint_poses += r.joint_poses;
    c.pairwise_poses += r.pairwise_poses;
  }
  std::printf("%-5s %-6s: position median %.3f p95 %.3f m, heading median %.1f p95 %.1f deg (joint %d, pairwise %d)\n",
              joint ? "joint" : "pair", hold ? "hold" : "random", median(c.pos_m), percentile(c.pos_m, 0.95),
              median(c.head_deg), percentile(c.head_deg, 0.95), c.joint_poses, c.pairwise_poses);
  return c;
}

}  // namespace

// Formation hold: zero commands for 60 s, only the gusts move the aircraft, so the pairwise
// heading is barely observable. The joint refinement uses every agent's ranges and motion
// (measured: position median 0.46 → 0.16 m, heading median 28° → 6°, four seeds).
TEST(JointRefinement, HoldIsMuchBetterThanPairwise) {
  const std::vector<uint64_t> seeds = {3, 5, 8, 13};
  const auto pair = flyMany(false, true, seeds, 60.0, 20.0, 15.0);
  const auto joint = flyMany(true, true, seeds, 60.0, 20.0, 15.0);
  ASSERT_EQ(joint.pos_m.size(), pair.pos_m.size());
  ASSERT_GT(joint.pos_m.size(), 500u);
  EXPECT_GE(joint.joint_poses, 0.95 * (joint.joint_poses + joint.pairwise_poses));
  EXPECT_LT(median(joint.pos_m), 0.5 * median(pair.pos_m));
  EXPECT_LT(median(joint.head_deg), 0.4 * median(pair.head_deg));
  EXPECT_LT(percentile(joint.pos_m, 0.95), 0.5 * percentile(pair.pos_m, 0.95));
  EXPECT_LT(percentile(joint.head_deg, 0.95), 0.4 * percentile(pair.head_deg, 0.95));
  EXPECT_LT(median(joint.pos_m), 0.25);
  EXPECT_LT(median(joint.head_deg), 10.0);
  for (size_t k = 0; k < seeds.size(); ++k) {  // every seed, not only the pool
    EXPECT_LT(joint.seed_median_pos_m[k], pair.seed_median_pos_m[k]) << "seed " << seeds[k];
    EXPECT_LT(joint.seed_median_head_deg[k], pair.seed_median_head_deg[k]) << "seed " << seeds[k];
  }
}

// Random flight (the pairwise estimator's good case): the joint refinement must not do worse
// (measured: position median 0.35 → 0.13 m, heading median 4.6° → 1.7°).
TEST(JointRefinement, RandomFlightIsNotWorse) {
  const std::vector<uint64_t> seeds = {7, 21};
  const auto pair = flyMany(false, false, seeds, 40.0, 10.0, 6.0);
  const auto joint = flyMany(true, false, seeds, 40.0, 10.0, 6.0);
  ASSERT_EQ(joint.pos_m.size(), pair.pos_m.size());
  EXPECT_LE(median(joint.pos_m), median(pair.pos_m));
  EXPECT_LE(percentile(joint.pos_m, 0.95), percentile(pair.pos_m, 0.95));
  EXPECT_LE(median(joint.head_deg), median(pair.head_deg));
  for (size_t k = 0; k < seeds.size(); ++k)
    EXPECT_LE(joint.seed_median_pos_m[k], 1.05 * pair.seed_median_pos_m[k]) << "seed " << seeds[k];
}

namespace {

// A noise-free swarm for unit tests: agent a flies smooth own-frame velocities; its frame L_a has
// heading theta_a in W. Every 100 ms each agent broadcasts its mean velocity, height and the ranges
// it took (one pair every 10 ms, round robin), so j–k ranges come twice, once from each end.
struct SyntheticSwarm {
  std::vector<Eigen::Vector3d> pos_w;
  std::vector<double> theta_rad;
  int64_t utime = 0;
  size_t next_pair = 0;
  double range_offset_m = 0.0;  // added to every range (a crude fault)

  SyntheticSwarm()
      : pos_w{{0, 0, 1.0}, {1.4, 0.9, 1.1}, {-1.1, 1.2, 0.9}, {-0.8, -1.5, 1.05}},
        theta_rad{0.3, -1.2, 2.5, 0.9} {}
  int size() const { return static_cast<int>(pos_w.size()); }
  Eigen::Vector3d velOwn(int a, double t_s) const {  // small, slow: a hold-like flight
    return Eigen::Vector3d(0.15 * std::sin(0.7 * t_s + a), 0.15 * std::cos(0.5 * t_s + 2 * a),
                           0.03 * std::sin(0.9 * t_s + a));
  }
  // Advances 100 ms; returns every agent's broadcast.
  std::vector<glint::estimator::AgentStateSample> step() {
    const int n = size();
    std::vector<glint::estimator::AgentStateSample> out(n);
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
        const glint::estimator::RangeSample r{utime, a, b, (pos_w[a] - pos_w[b]).norm() + range_offset_m};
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

}  // namespace

// Noise-free data: the joint solve reaches the truth (checks the model, the Jacobians through
// convergence and the deduplication: each j–k range arrives twice but counts once).
TEST(JointRefinement, NoiseFreeSwarmIsRecovered) {
  SyntheticSwarm swarm;
  glint::estimator::SwarmEstimatorParams params;
  params.joint_bias_sigma_mps = 0.0;  // no odometry bias here: keep the model exact
  glint::estimator::SwarmEstimator est(0, params);
  std::vector<glint::estimator::NeighbourPose> poses;
  for (int k = 0; k < 150; ++k) {  // 15 s at 10 Hz
    for (const auto& s : swarm.step()) EXPECT_TRUE(est.addAgentState(s).empty());
    poses = est.estimates(swarm.utime);
  }
  ASSERT_EQ(poses.size(), 3u);
  for (const auto& nb : poses) {
    EXPECT_TRUE(nb.joint) << nb.source;
    EXPECT_EQ(nb.source, "joint");
    EXPECT_LT((nb.pose.p_m - swarm.relPos(nb.id)).norm(), 0.01) << "neighbour " << nb.id;
    EXPECT_LT(std::abs(std::remainder(nb.pose.yaw_rad - swarm.relYaw(nb.id), 2 * M_PI)), 0.01);
    EXPECT_GE(nb.pose.yaw_rad, 0.0);
    EXPECT_LT(nb.pose.yaw_rad, 2 * M_PI);
    // Six pairs share one range every 10 ms: each neighbour is in three of them, so over the
    // 15 s (within the 20 s window) it has 3/6 of 1500 ranges, each counted once.
    EXPECT_NEAR(nb.pose.num_ranges, 750, 3);
    EXPECT_TRUE(nb.pose.cov.allFinite());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(nb.pose.cov);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    EXPECT_LT(nb.pose.cov.diagonal().maxCoeff(), 0.01);  // well determined with exact data
  }
}

TEST(JointRefinement, FallsBackToPairwiseAndSaysWhy) {
  for (const std::string mode : {"off", "few ranges"}) {
    SyntheticSwarm swarm;
    glint::estimator::SwarmEstimatorParams params;
    if (mode == "off") params.joint = false;
    else params.joint_min_ranges = 100000;
    glint::estimator::SwarmEstimator est(0, params);
    std::vector<glint::estimator::NeighbourPose> poses;
    for (int k = 0; k < 100; ++k) {
      for (const auto& s : swarm.step()) est.addAgentState(s);
      poses = est.estimates(swarm.utime);
    }
    ASSERT_EQ(poses.size(), 3u);
    for (const auto& nb : poses) {
      EXPECT_FALSE(nb.joint);
      EXPECT_EQ(nb.source, mode == "off" ? "joint off" : "too few ranges");
      EXPECT_TRUE(nb.pose.valid);  // the pairwise estimate
    }
  }
}

// A broadcast from a neighbour with a bad j–k range is refused with a reason, like the observer's own.
TEST(JointRefinement, BadNeighbourRangeIsRejected) {
  glint::estimator::SwarmEstimator est(0, {});
  glint::estimator::AgentStateSample s;
  s.utime = 100000;
  s.id = 2;
  s.ranges.push_back({90000, 2, 3, std::nan("")});
  s.ranges.push_back({95000, 1, 3, 2.0});  // not the sender's: ignored quietly
  const auto reasons = est.addAgentState(s);
  ASSERT_EQ(reasons.size(), 1u);
  EXPECT_NE(reasons[0].find("not positive"), std::string::npos);
}

// More seeds for a report (slow: run with --gtest_also_run_disabled_tests).
TEST(JointRefinement, DISABLED_HoldAndRandomMoreSeeds) {
  const std::vector<uint64_t> seeds = {101, 202, 303, 404, 505, 606};
  const auto pair_hold = flyMany(false, true, seeds, 60.0, 20.0, 15.0);
  const auto joint_hold = flyMany(true, true, seeds, 60.0, 20.0, 15.0);
  EXPECT_LT(median(joint_hold.pos_m), median(pair_hold.pos_m));
  const auto pair_random = flyMany(false, false, seeds, 40.0, 10.0, 6.0);
  const auto joint_random = flyMany(true, false, seeds, 40.0, 10.0, 6.0);
  EXPECT_LE(median(joint_random.pos_m), median(pair_random.pos_m));
}
