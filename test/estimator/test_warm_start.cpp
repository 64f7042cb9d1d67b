// Warm restart of the swarm estimator on a simulated flight: an estimator killed mid-flight and
// started again 0.5 s later from its last 1 Hz checkpoint (through the checkpoint's encoding)
// is back to the uninterrupted estimator's error within 2 s of the kill, and publishes no valid
// estimate that is garbage meanwhile; the same restart without the checkpoint (cold) is slower.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <random>

#include "estimator/checkpoint.hpp"
#include "estimator/estimator_node.hpp"
#include "estimator/swarm_estimator.hpp"
#include "sensor_simulator.hpp"
#include "sim/scenario_path.hpp"

using namespace glint::estimator;
using glint::estimator::testing::WorldSensorSimulator;

namespace {

constexpr int kObserver = 2;

// Mean error over the neighbours with a valid, fresh estimate (nullopt when not all are), and
// the worst of them.
struct Errors {
  std::optional<double> mean_m;
  double worst_valid_m = 0.0;
  int valid = 0;
};

Errors errorsOf(const std::vector<NeighbourPose>& poses, const glint::sim::TruthEvent& truth, int expected) {
  Errors e;
  const auto& me = truth.agents[kObserver];
  const Eigen::Matrix3d R_w_l = Eigen::AngleAxisd(me.frame_yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double sum = 0.0;
  for (const auto& nb : poses) {
    if (!nb.pose.valid || nb.stale) continue;
    const double err = (R_w_l * nb.pose.p_m - (truth.agents[nb.id].position_m - me.position_m)).norm();
    sum += err;
    e.worst_valid_m = std::max(e.worst_valid_m, err);
    ++e.valid;
  }
  if (e.valid == expected) e.mean_m = sum / e.valid;
  return e;
}

struct Recovery {
  double first_all_valid_s = 1e9;  // after the kill
  double back_s = 1e9;             // after the kill: within 10 % (+2 cm) of the uninterrupted one from here on
  double worst_valid_m = 0.0;      // any valid estimate before it was back
};

}  // namespace

TEST(WarmStart, ResumesWithinTwoSecondsAndPublishesNoGarbage) {
  WorldSensorSimulator sensors(glint::estimator::testing::formationConvergeScenario(7, 40.0));
  glint::sim::World& world = sensors.world();
  const int n = sensors.numAgents();
  SwarmEstimatorParams params;
  params.pairwise.tau_s = 8.0;  // the swarm's
  SwarmEstimator original(kObserver, params);
  std::optional<SwarmEstimator> warm, cold;
  std::optional<WarmState> checkpoint;
  const double kill_s = 24.7, restart_s = kill_s + 0.5;  // checkpoints at whole seconds: 0.7 s old
  glint::estimator::testing::RandomCommands commands(n, 7);
  Recovery rw, rc;
  std::vector<std::pair<double, double>> warm_excess, cold_excess;  // (t after kill, err - 1.1 original)
  while (!sensors.done()) {
    commands.apply(world);
    const auto step = sensors.step(0.002);
    const double t_s = world.timeSinceStart_s();
    if (t_s >= restart_s && !warm) {
      std::string why;
      ASSERT_TRUE(checkpoint);
      const auto decoded = decodeCheckpoint(encodeCheckpoint(*checkpoint), kObserver, &why);
      ASSERT_TRUE(decoded) << why;
      ASSERT_EQ(checkAge(*decoded, world.utime(), 5.0), "");
      EXPECT_EQ(decoded->neighbours.size(), 4u);
      warm.emplace(kObserver, params);
      warm->markRestarted();
      ASSERT_TRUE(warm->warmStart(*decoded, &why)) << why;
      cold.emplace(kObserver, params);
      cold->markRestarted();
    }
    for (const auto& b : step.broadcasts) {
      original.addAgentState(toSample(b));
      if (warm) warm->addAgentState(toSample(b));
      if (cold) cold->addAgentState(toSample(b));
    }
    if (world.utime() % 100000 != 0) continue;
    const auto truth = world.truthNow();
    const Errors eo = errorsOf(original.estimates(world.utime()), truth, n - 1);
    // The 1 Hz checkpoint, on message time, up to the kill.
    if (t_s < kill_s && world.utime() % 1000000 == 0) checkpoint = original.warmState();
    if (!warm || !eo.mean_m) continue;
    const double since_kill_s = t_s - kill_s;
    for (auto [est, rec, excess] : {std::tuple{&*warm, &rw, &warm_excess}, std::tuple{&*cold, &rc, &cold_excess}}) {
      const auto poses = est->estimates(world.utime());
      const Errors e = errorsOf(poses, truth, n - 1);
      if (e.mean_m && rec->first_all_valid_s > 1e8) rec->first_all_valid_s = since_kill_s;
      excess->emplace_back(since_kill_s, e.mean_m ? *e.mean_m - (1.1 * *eo.mean_m + 0.02) : 1e9);
      rec->worst_valid_m = std::max(rec->worst_valid_m, e.worst_valid_m);
      if (std::getenv("WARM_DEBUG") && since_kill_s < 4)
        std::printf("%s t %.1f orig %.3f mean %.3f worst %.3f valid %d\n", rec == &rw ? "warm" : "cold", since_kill_s,
                    *eo.mean_m, e.mean_m.value_or(-1), e.worst_valid_m, e.valid);
    }
  }
  // Back: the first time from which the error stays within 10 % (+2 cm) of the uninterrupted
  // one for 5 s (glint-eval's recovery figure holds it as long).
  for (auto [rec, excess] : {std::pair{&rw, &warm_excess}, std::pair{&rc, &cold_excess}}) {
    for (size_t k = 0; k < excess->size() && rec->back_s > 1e8; ++k) {
      bool held = true;
      for (size_t m = k; m < excess->size() && (*excess)[m].first <= (*excess)[k].first + 5.0; ++m)
        held = held && (*excess)[m].second <= 0;
      if (held && (*excess)[k].first + 5.0 <= excess->back().first) rec->back_s = (*excess)[k].first;
    }
  }
  std::printf("warm: all valid %.1f s, back %.1f s after the kill, worst valid %.2f m; cold: %.1f s, %.1f s, %.2f m\n",
              rw.first_all_valid_s, rw.back_s, rw.worst_valid_m, rc.first_all_valid_s, rc.back_s, rc.worst_valid_m);
  EXPECT_EQ(warm->warmStartsApplied(), 4);
  EXPECT_LE(rw.first_all_valid_s, 1.0);
  EXPECT_LE(rw.back_s, 2.0);
  EXPECT_LT(rw.worst_valid_m, 1.0);  // nothing absurd while it converged
  EXPECT_GT(rc.back_s, rw.back_s);   // the checkpoint is worth it
}

TEST(WarmStart, ForeignLateOrUnanchoredStateIsNotApplied) {
  SwarmEstimatorParams params;
  WarmState w;
  w.self_id = 2;
  w.utime = 2'000'000;
  for (int id : {1, 2}) {
    WarmTrack t{id, {}};
    for (int k = 0; k < 10; ++k)
      t.segments.push_back(WarmSegment{1'000'000 + k * 100'000, 1'100'000 + k * 100'000, Eigen::Vector3d(0.1, 0, 0), 1.0});
    w.tracks.push_back(t);
  }
  w.neighbours.push_back(WarmNeighbour{1, 1'500'000, Eigen::Vector3d(1, 0, 0), 0.0, Eigen::Vector2d::Zero()});
  w.neighbours.push_back(WarmNeighbour{3, 1'500'000, Eigen::Vector3d(1, 0, 0), 0.0, Eigen::Vector2d::Zero()});  // no track
  std::string why;
  SwarmEstimator other(1, params);
  EXPECT_FALSE(other.warmStart(w, &why));
  EXPECT_NE(why.find("aircraft 2"), std::string::npos);
  SwarmEstimator started(2, params);
  AgentStateSample s;
  s.id = 2;
  s.utime = 2'100'000;
  started.addAgentState(s);
  EXPECT_FALSE(started.warmStart(w, &why));
  EXPECT_NE(why.find("started already"), std::string::npos);
  params.joint.enabled = false;
  SwarmEstimator pairwise(2, params);
  EXPECT_FALSE(pairwise.warmStart(w, &why));
  EXPECT_NE(why.find("joint refinement is off"), std::string::npos);
  params.joint.enabled = true;
  SwarmEstimator fresh(2, params);
  ASSERT_TRUE(fresh.warmStart(w, &why)) << why;
  EXPECT_EQ(fresh.warmStartsApplied(), 1);  // neighbour 3's solution has no track to anchor it
  EXPECT_EQ(fresh.latestUtime(), 2'000'000);
}
