// RejoinPolicy (estimator/rejoin_policy.hpp) on hand-made broadcasts and outputs: which gap
// forgets a neighbour or restarts the localizer, and when a returned neighbour's poses are
// published valid again.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "estimator/rejoin_policy.hpp"

using glint::relative_pose_t;
using glint::relative_poses_t;
using glint::estimator::RejoinParams;
using glint::estimator::RejoinPolicy;
using Action = RejoinPolicy::Action;

namespace {

RejoinParams params() {
  RejoinParams p;
  p.silent_after_s = 3.0;
  p.own_silent_after_s = 2.0;
  p.reacquire_min_s = 1.0;
  p.reacquire_max_sd_m = 2.5;
  p.reacquire_hold_s = 1.0;
  return p;
}

relative_pose_t pose(int target, int8_t source, double variance_m2) {
  relative_pose_t p{};
  p.utime = 42;
  p.target_id = target;
  p.source = source;
  p.valid = true;
  p.position_m[0] = 3.0;
  p.position_m[1] = -4.0;
  p.yaw_rad = 1.0;
  for (int a = 0; a < 4; ++a) p.covariance[5 * a] = variance_m2;
  p.num_measurements = 7;
  return p;
}

// The UWB and fused poses of neighbour 2 (UWB variance per axis variance_m2) and neighbour 3's.
relative_poses_t outputs(double variance_m2) {
  relative_poses_t m{};
  m.poses = {pose(2, relative_pose_t::SOURCE_UWB, variance_m2), pose(2, relative_pose_t::SOURCE_FUSED, 0.1),
             pose(3, relative_pose_t::SOURCE_UWB, variance_m2)};
  m.num_poses = static_cast<int32_t>(m.poses.size());
  return m;
}

}  // namespace

TEST(RejoinPolicy, ANeighbourSilentLongerThanTheThresholdIsForgotten) {
  RejoinPolicy r(params());
  std::string why;
  EXPECT_EQ(r.onBroadcast(2, 0, false, &why), Action::kNone);
  EXPECT_EQ(r.onBroadcast(2, 1000000, false, &why), Action::kNone);
  EXPECT_EQ(r.onBroadcast(2, 4000000, false, &why), Action::kNone);  // 3.0 s: not longer
  EXPECT_EQ(r.onBroadcast(2, 7500000, false, &why), Action::kForgetNeighbour);
  EXPECT_EQ(why, "aircraft 2 silent for 3.5 s: its estimate starts over (invalid until re-acquired)");
  EXPECT_EQ(r.rejoins(), 1);
  EXPECT_TRUE(r.reacquiring(2));
  EXPECT_EQ(r.restarts(), 0);
}

TEST(RejoinPolicy, NeighbourSilenceIsOffByDefault) {
  RejoinPolicy r;
  EXPECT_EQ(r.onBroadcast(2, 0, false, nullptr), Action::kNone);
  EXPECT_EQ(r.onBroadcast(2, 60000000, false, nullptr), Action::kNone);
  EXPECT_FALSE(r.reacquiring(2));
}

TEST(RejoinPolicy, TheObserversOwnSilenceRestartsAndEveryNeighbourIsReacquired) {
  RejoinPolicy r(params());
  std::string why;
  r.onBroadcast(0, 0, true, &why);
  r.onBroadcast(3, 100000, false, &why);
  r.onBroadcast(4, 100000, false, &why);
  EXPECT_EQ(r.onBroadcast(0, 2500000, true, &why), Action::kRestartAll);
  EXPECT_EQ(why, "own broadcasts silent for 2.5 s: the estimator starts over");
  EXPECT_EQ(r.restarts(), 1);
  EXPECT_TRUE(r.reacquiring(3));
  EXPECT_TRUE(r.reacquiring(4));
  EXPECT_FALSE(r.reacquiring(0));
  EXPECT_EQ(r.rejoins(), 0);
}

TEST(RejoinPolicy, ARebasedClockMeasuresSilenceAfresh) {
  RejoinPolicy r(params());
  r.onBroadcast(2, 0, false, nullptr);
  r.rebase(2, 100000000);
  EXPECT_EQ(r.onBroadcast(2, 100500000, false, nullptr), Action::kNone);
  EXPECT_FALSE(r.reacquiring(2));
}

TEST(RejoinPolicy, AReturnedNeighbourIsInvalidUntilSettledForTheHoldTime) {
  RejoinPolicy r(params());
  r.onBroadcast(2, 0, false, nullptr);
  ASSERT_EQ(r.onBroadcast(2, 4000001, false, nullptr), Action::kForgetNeighbour);  // returned at 4.000001 s
  std::vector<std::string> reasons;

  relative_poses_t m = outputs(1.0);  // spread sqrt(3) m: settled
  r.gate(4100000, &m, &reasons);
  for (int k = 0; k < 2; ++k) {
    const relative_pose_t& p = m.poses[static_cast<size_t>(k)];
    EXPECT_FALSE(p.valid);
    EXPECT_EQ(p.position_m[0], 0.0);
    EXPECT_EQ(p.yaw_rad, 0.0);
    EXPECT_EQ(p.covariance[0], 0.0);
    EXPECT_EQ(p.num_measurements, 0);
    EXPECT_EQ(p.utime, 42);  // who, when and which source stay
    EXPECT_EQ(p.target_id, 2);
  }
  EXPECT_EQ(m.poses[1].source, relative_pose_t::SOURCE_FUSED);
  EXPECT_TRUE(m.poses[2].valid);  // neighbour 3 is not returning
  EXPECT_EQ(m.poses[2].position_m[0], 3.0);

  m = outputs(4.0);  // spread sqrt(12) m > 2.5 m: not settled, the hold starts over
  r.gate(4600000, &m, &reasons);
  EXPECT_FALSE(m.poses[0].valid);

  m = outputs(1.0);
  r.gate(5200000, &m, &reasons);  // settled since 5.2 s
  EXPECT_FALSE(m.poses[0].valid);
  m = outputs(1.0);
  r.gate(6100000, &m, &reasons);  // 0.9 s settled: not yet
  EXPECT_FALSE(m.poses[0].valid);
  EXPECT_TRUE(reasons.empty());

  m = outputs(1.0);
  r.gate(6200000, &m, &reasons);  // 1.0 s settled, 2.2 s since the return
  EXPECT_TRUE(m.poses[0].valid);
  EXPECT_TRUE(m.poses[1].valid);
  EXPECT_EQ(m.poses[0].position_m[0], 3.0);
  ASSERT_EQ(reasons.size(), 1u);
  EXPECT_EQ(reasons[0], "aircraft 2 re-acquired 2.2 s after its return");
  EXPECT_FALSE(r.reacquiring(2));
}

TEST(RejoinPolicy, AStalePoseIsNotSettled) {
  RejoinPolicy r(params());
  r.onBroadcast(2, 0, false, nullptr);
  r.onBroadcast(2, 4000001, false, nullptr);
  std::vector<std::string> reasons;
  for (int64_t t = 4100000; t <= 9100000; t += 100000) {
    relative_poses_t m = outputs(1.0);
    m.poses[0].stale = true;
    r.gate(t, &m, &reasons);
    EXPECT_FALSE(m.poses[0].valid);
  }
  EXPECT_TRUE(r.reacquiring(2));
  EXPECT_TRUE(reasons.empty());
}
