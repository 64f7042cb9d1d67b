// A neighbour back from a long silence (estimator/rejoin_policy.hpp) on a simulated flight
// (formation-converge's five aircraft, noisy sensors as glint-sim's, random velocity commands):
// aircraft 4's broadcasts are lost for 6 s (its radio muted; the others still range with it and
// carry those ranges), or observer 2 hears nobody for 6 s (a partition of its host). Against the
// same flight without the silence, and against the old bridging (policy off): the returning
// aircraft is re-acquired within a few seconds, no valid pose meanwhile is far off, and the other
// neighbours' estimates are not disturbed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include "estimator/estimator_node.hpp"
#include "sensor_simulator.hpp"
#include "sim/scenario_path.hpp"

using namespace glint::estimator;
using glint::estimator::testing::WorldSensorSimulator;

namespace {

constexpr int kObserver = 2, kSilent = 4;
constexpr double kFromS = 20.0, kToS = 26.0, kEndS = 40.0;

enum class Silence { kNone, kNeighbour, kObserver };

// Per output (10 Hz, message time since the start): the error of each valid fresh fused pose.
struct Sample {
  double t_s = 0.0;
  std::map<int, double> err_m;  // target -> error of its valid fused pose (absent: invalid or stale)
};

struct FlightRun {
  std::vector<Sample> out;
  int64_t rejoins = 0, restarts = 0;
};

FlightRun fly(Silence silence, bool policy) {
  WorldSensorSimulator sensors(glint::estimator::testing::formationConvergeScenario(7, kEndS));
  glint::sim::World& world = sensors.world();
  const int n = sensors.numAgents();
  SwarmEstimatorParams params;
  params.pairwise.tau_s = 8.0;  // the swarm's
  EstimatorNode node(kObserver, params);
  RejoinParams rejoin;  // both switches on, or both off (the old bridging)
  rejoin.silent_after_s = policy ? 2.0 : 0.0;
  if (!policy) rejoin.own_silent_after_s = 0.0;
  node.setRejoin(rejoin);
  glint::estimator::testing::RandomCommands commands(n, 7);
  FlightRun run;
  while (!sensors.done()) {
    commands.apply(world);
    const auto step = sensors.step(0.002);
    const double t_s = world.timeSinceStart_s();
    const bool silent = t_s >= kFromS && t_s < kToS;
    for (const auto& b : step.broadcasts) {
      if (silent && silence == Silence::kObserver) continue;                              // it hears nobody
      if (silent && silence == Silence::kNeighbour && b.sender_id == kSilent) continue;  // nobody hears 4
      std::vector<glint::relative_poses_t> out;
      node.onAgentState(b, &out);
      if (out.empty()) continue;
      const auto truth = world.truthNow();
      const auto& me = truth.agents[kObserver];
      const Eigen::Matrix3d R_w_l = Eigen::AngleAxisd(me.frame_yaw_offset_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Sample s;
      s.t_s = t_s;
      for (const auto& p : out.back().poses) {
        if (p.source != glint::relative_pose_t::SOURCE_FUSED || !p.valid || p.stale) continue;
        const Eigen::Vector3d p_m(p.position_m[0], p.position_m[1], p.position_m[2]);
        s.err_m[p.target_id] = (R_w_l * p_m - (truth.agents[p.target_id].position_m - me.position_m)).norm();
      }
      run.out.push_back(s);
    }
  }
  run.rejoins = node.rejoin().rejoins();
  run.restarts = node.rejoin().restarts();
  return run;
}

struct Figures {
  double valid_after_s = 1e9;    // after the return: every judged target valid (and fresh) from here on
  double worst_excess_m = 0.0;   // any valid pose of a judged target from the silence's start: error − the clean run's
  double worst_valid_m = 0.0;    // ... its error
  double mean_excess_m = 0.0;    // their mean error − the clean run's, over the 5 s after valid_after_s
  double others_excess_m = 0.0;  // the other neighbours: worst 1 s mean error above the clean run's, after the return
};

// The runs' outputs are at the same message times (the same flight). targets: whose estimates
// are judged (the silent one, or every neighbour); others: the undisturbed ones.
Figures judge(const FlightRun& run, const FlightRun& clean, const std::vector<int>& targets, const std::vector<int>& others) {
  Figures f;
  std::map<long, const Sample*> ref;
  for (const auto& s : clean.out) ref[std::lround(s.t_s * 10)] = &s;
  for (const auto& s : run.out) {  // the last output after the return with a judged target invalid
    bool all = true;
    for (int target : targets) all = all && s.err_m.count(target) > 0;
    if (s.t_s >= kToS && (!all || f.valid_after_s > 1e8)) f.valid_after_s = all ? s.t_s - kToS : 1e9;
  }
  double sum = 0;
  int count = 0;
  std::map<long, std::pair<double, int>> excess;  // second -> (sum of run − clean, count)
  for (const auto& s : run.out) {
    const auto it = ref.find(std::lround(s.t_s * 10));
    if (it == ref.end() || s.t_s < kFromS) continue;
    for (int target : targets) {
      const auto e = s.err_m.find(target), c = it->second->err_m.find(target);
      if (e == s.err_m.end() || c == it->second->err_m.end()) continue;
      f.worst_excess_m = std::max(f.worst_excess_m, e->second - c->second);
      f.worst_valid_m = std::max(f.worst_valid_m, e->second);
      if (s.t_s >= kToS + f.valid_after_s && s.t_s < kToS + f.valid_after_s + 5) sum += e->second - c->second, ++count;
    }
    for (int o : others) {
      const auto e = s.err_m.find(o), c = it->second->err_m.find(o);
      if (s.t_s < kToS || e == s.err_m.end() || c == it->second->err_m.end()) continue;
      auto& x = excess[std::lround(std::floor(s.t_s))];
      x.first += e->second - c->second;
      ++x.second;
    }
  }
  f.mean_excess_m = count > 0 ? sum / count : 1e9;
  for (const auto& [sec, x] : excess) f.others_excess_m = std::max(f.others_excess_m, x.first / x.second);
  return f;
}

void print(const char* what, const Figures& f) {
  std::printf("%-24s valid %.1f s after the return; worst valid %.2f m (+%.2f m over clean); mean +%.3f m over 5 s; "
              "others +%.3f m\n",
              what, f.valid_after_s, f.worst_valid_m, f.worst_excess_m, f.mean_excess_m, f.others_excess_m);
}

const FlightRun& cleanRun() {
  static const FlightRun run = fly(Silence::kNone, true);
  return run;
}

}  // namespace

// Aircraft 4 unheard for 6 s: with the policy it is started afresh at its return and published
// invalid until re-acquired (within 4 s), never far off meanwhile, and the other neighbours'
// estimates are barely disturbed; with the old bridging (its first new velocity held over the
// gap) the joint refinement fits the gap's ranges with a wrong track and every neighbour suffers.
TEST(Rejoin, ASilentNeighbourIsReacquiredAfreshWithoutAConfidentWrongPose) {
  const FlightRun& clean = cleanRun();
  const FlightRun bridged = fly(Silence::kNeighbour, false);
  const FlightRun fresh = fly(Silence::kNeighbour, true);
  EXPECT_EQ(clean.rejoins, 0);
  EXPECT_EQ(bridged.rejoins, 0);
  EXPECT_EQ(fresh.rejoins, 1);
  EXPECT_EQ(fresh.restarts, 0);
  const Figures fb = judge(bridged, clean, {kSilent}, {0, 1, 3});
  const Figures ff = judge(fresh, clean, {kSilent}, {0, 1, 3});
  print("bridged (policy off):", fb);
  print("afresh (policy on):", ff);
  EXPECT_GE(ff.valid_after_s, 1.0);  // invalid while re-acquired
  // The spread decides (4.8 s): the UWB covariance grows while the fresh poses contradict the
  // observer's own ranges or jump (uwb_consistency), so a settled spread comes later than it did
  // with the bare solver covariance (2.7 s).
  EXPECT_LE(ff.valid_after_s, 5.5);
  EXPECT_LT(ff.worst_excess_m, 0.35);
  EXPECT_LT(ff.mean_excess_m, 0.25);
  EXPECT_LE(ff.others_excess_m, 0.08);
  EXPECT_GT(fb.others_excess_m, 2 * ff.others_excess_m);
  // 1.5×, not 2×: with the heights forgotten in 2 s (joint_height_tau_s) the re-acquired
  // neighbour's first valid poses rest on fewer heights: worst excess afresh 0.32 m, bridged
  // 0.52 m (before the heading prior and that change: 0.24 and 0.54 m). The others' figures
  // (bridged 0.17 m, afresh 0.03 m) still differ fivefold.
  EXPECT_GT(fb.worst_excess_m, 1.5 * ff.worst_excess_m);
}

// Observer 2 hears nobody for 6 s: its own history has the hole too, so it starts over and
// re-acquires every neighbour, invalid meanwhile; bridged, its poses after the return are metres off.
TEST(Rejoin, AnObserverThatHeardNobodyStartsOverWithoutAConfidentWrongPose) {
  const FlightRun& clean = cleanRun();
  const FlightRun bridged = fly(Silence::kObserver, false);
  const FlightRun fresh = fly(Silence::kObserver, true);
  EXPECT_EQ(bridged.restarts, 0);
  EXPECT_EQ(fresh.restarts, 1);
  const std::vector<int> all{0, 1, 3, 4};
  const Figures fb = judge(bridged, clean, all, {});
  const Figures ff = judge(fresh, clean, all, {});
  print("observer bridged (off):", fb);
  print("observer afresh (on):", ff);
  EXPECT_GE(ff.valid_after_s, 1.0);
  EXPECT_LE(ff.valid_after_s, 12.0);  // 10.7 s: a cold start's time, its covariances honest (see above)
  EXPECT_LT(ff.worst_valid_m, 0.6);
  EXPECT_LT(ff.mean_excess_m, 0.25);
  EXPECT_GT(fb.worst_valid_m, 2.0);  // what the policy prevents
}
