// estimator/swarm_estimator_warm.cpp: what a checkpoint's state becomes in a fresh estimator and
// comes back as -- tracks (contiguous segments only, a gap or an empty segment ends a track),
// ranges (bad ones dropped: id_lo >= id_hi, NaN, <= 0; a duplicate keeps the smaller; sorted by
// (utime, lo, hi, antennas)), each anchored neighbour's solution and heading prior; nothing with
// the joint refinement off; and the restart gate (resuming until trust_after_s of message time).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "estimator/swarm_estimator.hpp"

using namespace glint::estimator;

namespace {
WarmTrack track(int id, int64_t from, int n, double vx) {
  WarmTrack t{id, {}};
  for (int k = 0; k < n; ++k)
    t.segments.push_back(WarmSegment{from + k * 100'000, from + (k + 1) * 100'000, Eigen::Vector3d(vx, 0.1 * id, 0), 1.0 + id});
  return t;
}

WarmState state() {
  WarmState w;
  w.self_id = 0;
  w.utime = 2'000'000;
  for (int id : {0, 1, 2}) w.tracks.push_back(track(id, 1'000'000, 10, 0.2 * id));
  w.ranges = {{1'500'000, 0, 2, -1, -1, 4.0},
              {1'200'000, 0, 1, 1, 2, 3.0},
              {1'200'000, 0, 1, 1, 2, 2.9},   // the same exchange reported again, smaller: it wins
              {1'300'000, 1, 2, -1, -1, 5.0},
              {1'300'000, 2, 1, -1, -1, 5.0},  // lo >= hi: dropped
              {1'400'000, 0, 1, -1, -1, std::numeric_limits<double>::quiet_NaN()},
              {1'400'000, 0, 2, -1, -1, 0.0},
              {1'400'000, 0, 2, -1, -1, -1.0}};
  WarmNeighbour n1{1, 1'800'000, Eigen::Vector3d(3, 1, 0.5), 0.25, Eigen::Vector2d(0.01, -0.02)};
  n1.heading_prior_yaw_rad = 0.3;
  n1.heading_prior_info_per_rad2 = 50.0;
  n1.heading_prior_utime = 1'700'000;
  WarmNeighbour n2{2, 1'900'000, Eigen::Vector3d(-2, 4, 0), 4.0, Eigen::Vector2d::Zero()};  // no prior
  WarmNeighbour n4{4, 1'900'000, Eigen::Vector3d(1, 1, 0), 1.0, Eigen::Vector2d::Zero()};   // no track
  w.neighbours = {n1, n2, n4};
  return w;
}
}  // namespace

TEST(SwarmEstimatorWarm, FreshEstimatorHasNothingToKeep) {
  const SwarmEstimator e(3, SwarmEstimatorParams{});
  const WarmState w = e.warmState();
  EXPECT_EQ(w.self_id, 3);
  EXPECT_EQ(w.utime, -1);
  EXPECT_TRUE(w.tracks.empty());
  EXPECT_TRUE(w.ranges.empty());
  EXPECT_TRUE(w.neighbours.empty());
}

TEST(SwarmEstimatorWarm, StateComesBackAsItWentIn) {
  SwarmEstimator e(0, SwarmEstimatorParams{});
  std::string why;
  ASSERT_TRUE(e.warmStart(state(), &why)) << why;
  EXPECT_EQ(e.warmStartsApplied(), 2);  // 1 and 2; 4 has no track to anchor its solution
  EXPECT_EQ(e.latestUtime(), 2'000'000);
  EXPECT_EQ(e.velocitySegmentsHeld(), 30u);
  const WarmState back = e.warmState();
  EXPECT_EQ(back.self_id, 0);
  EXPECT_EQ(back.utime, 2'000'000);
  ASSERT_EQ(back.tracks.size(), 3u);
  for (const auto& t : back.tracks) {
    const WarmTrack in = track(t.id, 1'000'000, 10, 0.2 * t.id);
    ASSERT_EQ(t.segments.size(), in.segments.size()) << t.id;
    for (size_t k = 0; k < t.segments.size(); ++k) {
      EXPECT_EQ(t.segments[k].start_utime, in.segments[k].start_utime);
      EXPECT_EQ(t.segments[k].end_utime, in.segments[k].end_utime);
      EXPECT_EQ(t.segments[k].vel_mps, in.segments[k].vel_mps);
      EXPECT_EQ(t.segments[k].height_m, in.segments[k].height_m);
    }
  }
  // The three good exchanges, in (utime, lo, hi) order, the duplicate's smaller value kept.
  ASSERT_EQ(back.ranges.size(), 3u);
  EXPECT_EQ(back.ranges[0].utime, 1'200'000);
  EXPECT_EQ(back.ranges[0].id_lo, 0);
  EXPECT_EQ(back.ranges[0].id_hi, 1);
  EXPECT_EQ(back.ranges[0].tag_lo, 1);
  EXPECT_EQ(back.ranges[0].tag_hi, 2);
  EXPECT_EQ(back.ranges[0].range_m, 2.9);
  EXPECT_EQ(back.ranges[1].utime, 1'300'000);
  EXPECT_EQ(back.ranges[1].id_lo, 1);
  EXPECT_EQ(back.ranges[1].id_hi, 2);
  EXPECT_EQ(back.ranges[2].utime, 1'500'000);
  EXPECT_EQ(back.ranges[2].range_m, 4.0);
  // The anchored solutions and the one heading prior.
  ASSERT_EQ(back.neighbours.size(), 2u);
  const auto& n1 = back.neighbours[0].id == 1 ? back.neighbours[0] : back.neighbours[1];
  const auto& n2 = back.neighbours[0].id == 1 ? back.neighbours[1] : back.neighbours[0];
  EXPECT_EQ(n1.id, 1);
  EXPECT_EQ(n1.utime, 1'800'000);
  EXPECT_EQ(n1.p_m, Eigen::Vector3d(3, 1, 0.5));
  EXPECT_EQ(n1.yaw_rad, 0.25);
  EXPECT_EQ(n1.bias_mps, Eigen::Vector2d(0.01, -0.02));
  EXPECT_EQ(n1.heading_prior_yaw_rad, 0.3);
  EXPECT_EQ(n1.heading_prior_info_per_rad2, 50.0);
  EXPECT_EQ(n1.heading_prior_utime, 1'700'000);
  EXPECT_EQ(n2.id, 2);
  EXPECT_EQ(n2.yaw_rad, 4.0);
  EXPECT_EQ(n2.heading_prior_info_per_rad2, 0.0);  // none went in, none comes out
  // A second warm start on the same estimator is refused: it has started.
  EXPECT_FALSE(e.warmStart(state(), &why));
  EXPECT_NE(why.find("started already"), std::string::npos);
}

TEST(SwarmEstimatorWarm, TrackEndsAtAGapOrAnEmptySegment) {
  WarmState w;
  w.self_id = 0;
  w.utime = 3'000'000;
  WarmTrack gap = track(1, 1'000'000, 5, 0.1);
  gap.segments.push_back(WarmSegment{1'600'000, 1'700'000, Eigen::Vector3d::Zero(), 0});  // 0.1 s gap
  WarmTrack empty = track(2, 1'000'000, 3, 0.1);
  empty.segments.push_back(WarmSegment{1'300'000, 1'300'000, Eigen::Vector3d::Zero(), 0});  // (t, t]
  empty.segments.push_back(WarmSegment{1'300'000, 1'400'000, Eigen::Vector3d::Zero(), 0});
  WarmTrack none{3, {WarmSegment{1'000'000, 900'000, Eigen::Vector3d::Zero(), 0}}};  // nothing valid
  w.tracks = {gap, empty, none};
  SwarmEstimator e(0, SwarmEstimatorParams{});
  ASSERT_TRUE(e.warmStart(w));
  EXPECT_EQ(e.velocitySegmentsHeld(), 8u);  // 5 + 3
  const WarmState back = e.warmState();
  ASSERT_EQ(back.tracks.size(), 2u);
  EXPECT_EQ(back.tracks[0].id, 1);
  EXPECT_EQ(back.tracks[0].segments.size(), 5u);
  EXPECT_EQ(back.tracks[1].id, 2);
  EXPECT_EQ(back.tracks[1].segments.size(), 3u);
}

TEST(SwarmEstimatorWarm, JointOffKeepsOnlyWhoAndWhen) {
  SwarmEstimatorParams p;
  p.joint.enabled = false;
  SwarmEstimator e(0, p);
  AgentStateSample s;
  s.id = 0;
  s.utime = 1'000'000;
  s.ranges = {{1'000'000, 0, 1, 3.0}};
  e.addAgentState(s);
  const WarmState w = e.warmState();
  EXPECT_EQ(w.self_id, 0);
  EXPECT_EQ(w.utime, 1'000'000);
  EXPECT_TRUE(w.tracks.empty());
  EXPECT_TRUE(w.ranges.empty());
  EXPECT_TRUE(w.neighbours.empty());
}

TEST(SwarmEstimatorWarm, ResumingUntilTrustTimeOfMessageTime) {
  SwarmEstimator e(0, SwarmEstimatorParams{});
  EXPECT_FALSE(e.resuming());  // a first start
  e.markRestarted(0.5);
  EXPECT_TRUE(e.resuming());
  AgentStateSample s;
  s.id = 0;
  for (int64_t t = 1'000'000; t <= 1'400'000; t += 100'000) {
    s.utime = t;
    e.addAgentState(s);
    e.estimates(t);
    EXPECT_TRUE(e.resuming()) << t;  // 0.4 s since the first estimates after the restart
  }
  s.utime = 1'500'000;
  e.addAgentState(s);
  e.estimates(1'500'000);
  EXPECT_FALSE(e.resuming());  // 0.5 s: trusted again
  // markRestarted(0) still gates for one microsecond (never "not restarted").
  e.markRestarted(0.0);
  EXPECT_TRUE(e.resuming());
}
