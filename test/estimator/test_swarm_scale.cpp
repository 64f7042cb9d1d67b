// The swarm estimator at scale: 20 aircraft of formation-converge-20 under the simulator's ranging
// schedule (most pairs ranged well below 1 Hz, the formation neighbours and the leader at a few
// Hz), flown to the shape by a truth-fed controller. The estimator must not assume every pair is
// ranged: every neighbour stays fresh, the joint solution covers them, the working set stays
// within its budget, and the estimates are accurate against truth.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>

#include "estimator/estimator_node.hpp"
#include "estimator/swarm_estimator.hpp"
#include "geometry/rotation.hpp"
#include "sensor_simulator.hpp"
#include "sim/scenario_path.hpp"

namespace ge = glint::estimator;

namespace {

struct ScaleResult {
  int calls = 0, stale = 0, missing = 0, joint = 0, poses = 0;
  double pos_err_sum_m = 0.0, yaw_err_sum_deg = 0.0;
  int errs = 0;
};

ScaleResult flyScenario(const std::string& name, int observer, double duration_s, double from_s = 15.0,
                        const ge::SwarmEstimatorParams& params = {}) {
  auto scenario = glint::sim::loadScenario(glint::sim::resolveScenarioPath(name));
  scenario.duration_s = duration_s;
  ge::testing::WorldSensorSimulator sensors(scenario);
  glint::sim::World& world = sensors.world();
  const int n = sensors.numAgents();
  ge::SwarmEstimator est(observer, params);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.1);
  std::vector<Eigen::Vector3d> wobble(n, Eigen::Vector3d::Zero());
  const Eigen::Vector3d lead0 = world.truth(0).position_m;
  std::map<int64_t, glint::sim::TruthEvent> truth;
  ScaleResult r;
  while (!sensors.done()) {
    if (world.utime() % 2000000 == 0)
      for (auto& w : wobble) w = Eigen::Vector3d(gauss(rng), gauss(rng), 0.3 * gauss(rng));
    for (int id = 0; id < n; ++id) {
      const auto t = world.truth(id);
      const Eigen::Vector3d target = lead0 + scenario.formation_offsets_m[id];
      const Eigen::Vector3d v_w = 0.5 * (target - t.position_m) + wobble[id];
      world.setVelocityCommand(id, glint::geometry::rotZ(-t.frame_yaw_offset_rad, v_w), world.utime());
    }
    for (const auto& msg : sensors.step(0.002).broadcasts) est.addAgentState(ge::toSample(msg));
    if (world.utime() % 10000 == 0) truth[world.utime()] = world.truthNow();
    if (world.utime() % 100000 != 0 || world.utime() < static_cast<int64_t>(from_s * 1e6)) continue;
    const auto poses = est.estimates(world.utime());
    ++r.calls;
    r.missing += n - 1 - static_cast<int>(poses.size());
    for (const auto& p : poses) {
      ++r.poses;
      r.stale += p.stale;
      r.joint += p.joint;
      if (!p.pose.valid || p.stale) continue;
      const auto it = truth.lower_bound(p.utime >= 0 ? p.utime : world.utime());
      if (it == truth.end()) continue;
      const auto& ti = it->second.agents[observer];
      const auto& tj = it->second.agents[p.id];
      const Eigen::Vector3d rel = glint::geometry::rotZ(-ti.frame_yaw_offset_rad, tj.position_m - ti.position_m);
      r.pos_err_sum_m += (p.pose.p_m - rel).norm();
      r.yaw_err_sum_deg += std::abs(glint::geometry::wrapAngle(p.pose.yaw_rad - (tj.frame_yaw_offset_rad - ti.frame_yaw_offset_rad))) *
                           180.0 / M_PI;
      ++r.errs;
    }
  }
  return r;
}

}  // namespace

TEST(SwarmScale, TwentyAircraftUnderTheRangingScheduleStayFreshAndAccurate) {
  for (int observer : {0, 7}) {  // the leader (all its pairs planned) and a follower on the rim
    const ScaleResult r = flyScenario("formation-converge-20", observer, 35.0);
    ASSERT_GT(r.calls, 150);
    EXPECT_EQ(r.missing, 0) << "observer " << observer << ": a neighbour never ranged with it";
    EXPECT_EQ(r.stale, 0) << "observer " << observer;
    EXPECT_GT(r.joint, r.poses * 90 / 100) << "observer " << observer;
    const double pos = r.pos_err_sum_m / r.errs, yaw = r.yaw_err_sum_deg / r.errs;
    std::printf("observer %d: mean position error %.3f m, heading %.2f deg, joint %d / %d\n", observer, pos, yaw,
                r.joint, r.poses);
    RecordProperty("observer_" + std::to_string(observer) + "_pos_err_m", std::to_string(pos));
    EXPECT_LT(pos, 0.6) << "observer " << observer;  // measured 0.30 (leader), 0.49 m (rim)
    EXPECT_LT(yaw, 10.0) << "observer " << observer;   // measured 6.1, 7.6°
  }
}

// Forty aircraft: a follower ranges 34 of its 39 neighbours at ~0.13 Hz (a handful of ranges in
// the window), so their pairwise estimates are guesses; the joint solve must start them from
// their ranges with the agents it already placed (the leader, their formation neighbours:
// JointScheduler::startUnknown), and join it before they have a pairwise estimate. Started from
// the pairwise estimates only (joint.anchored_start_min_ranges = 0), this rim follower's mean
// error from 15 to 25 s was 2.48 m and 39°, and 19 % of its poses were not joint (no pairwise
// estimate yet, not converged); anchored, 0.31 m and 3.4°, all joint.
TEST(SwarmScale, FortyAircraftFollowerPlacesItsSeldomRangedNeighbours) {
  const int observer = 39;  // on the rim, farthest from most of the swarm
  const ScaleResult r = flyScenario("formation-converge-40", observer, 25.0);
  ASSERT_GT(r.calls, 90);
  EXPECT_EQ(r.missing, 0);
  EXPECT_EQ(r.stale, 0);
  EXPECT_GT(r.joint, r.poses * 95 / 100);
  const double pos = r.pos_err_sum_m / r.errs, yaw = r.yaw_err_sum_deg / r.errs;
  std::printf("observer %d: mean position error %.3f m, heading %.2f deg, joint %d / %d\n", observer, pos, yaw, r.joint,
              r.poses);
  RecordProperty("observer_39_pos_err_m", std::to_string(pos));
  EXPECT_LT(pos, 0.6);
  EXPECT_LT(yaw, 10.0);
}
