// The ground station's digest of REL_POSE_<i> (estimator/pose_summary.hpp): what it keeps of a
// pose and its covariance (within the quantisation's bounds), 2 Hz of message time, and
// neighbours taking turns when there are more than a message carries.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "estimator/pose_summary.hpp"
#include "geometry/compact_covariance.hpp"
#include "sanity/message_checks.hpp"

namespace {

glint::relative_poses_t posesOf(int observer, int neighbours, int64_t utime) {
  glint::relative_poses_t m{};
  m.utime = utime;
  m.sender_id = observer;
  for (int k = 0; k < neighbours; ++k) {
    glint::relative_pose_t p{};
    p.target_id = k + 1;
    p.valid = true;
    p.position_m[0] = 3.217 * (k + 1);
    p.position_m[1] = -1.5;
    p.position_m[2] = 0.25;
    p.yaw_rad = 5.9;  // [0, 2 pi) in the message; folded to -0.383 rad
    p.covariance[0] = 0.04;            // sigma_x 0.2 m
    p.covariance[5] = 0.09;            // sigma_y 0.3 m
    p.covariance[1] = p.covariance[4] = 0.5 * 0.2 * 0.3;  // correlation 0.5
    p.covariance[10] = 0.0001;         // sigma_z 1 cm
    p.covariance[15] = 0.0025;         // sigma_yaw 0.05 rad
    p.sources = glint::relative_pose_t::SOURCE_BIT_UWB;
    m.poses.push_back(p);
  }
  m.num_poses = neighbours;
  return m;
}

}  // namespace

TEST(PoseSummary, KeepsPositionsHeadingsAndTheEllipse) {
  const auto s = glint::estimator::summarizePoses(posesOf(2, 3, 1'000'000), 0, 20);
  ASSERT_STREQ(glint::sanity::check(s), "");
  ASSERT_EQ(s.num_poses, 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(0.01 * s.position_cm[k][0], 3.217 * (k + 1), 0.005);
    EXPECT_NEAR(0.01 * s.position_cm[k][1], -1.5, 0.005);
    EXPECT_NEAR(1e-3 * s.yaw_mrad[k], 5.9 - 2 * M_PI, 5e-4);
    const double expected[4] = {0.2, 0.3, 0.01, 0.05};
    for (int i = 0; i < 4; ++i)  // half a step of 4.4 %
      EXPECT_NEAR(glint::geometry::sigmaFromCode(s.sigma_code[k][i]) / expected[i], 1.0, 0.022) << i;
    EXPECT_EQ(s.xy_correlation_pct[k], 50);
    EXPECT_EQ(s.flags[k], glint::pose_summary_t::FLAG_VALID);
    EXPECT_EQ(s.sources[k], glint::relative_pose_t::SOURCE_BIT_UWB);
  }
}

TEST(PoseSummary, ClampsWhatItCannotCarry) {
  EXPECT_EQ(glint::geometry::sigmaCode(1e-6), 0);
  EXPECT_EQ(glint::geometry::sigmaCode(NAN), 0);
  EXPECT_EQ(glint::geometry::sigmaCode(1e6), 255);
  EXPECT_EQ(glint::geometry::correlationPercent(2.0, 1.0, 1.0), 100);
  auto m = posesOf(0, 1, 0);
  m.poses[0].position_m[0] = 900.0;  // beyond int16 cm
  const auto s = glint::estimator::summarizePoses(m, 0, 20);
  EXPECT_EQ(s.position_cm[0][0], 32767);
  m.poses[0].valid = false;
  EXPECT_EQ(glint::estimator::summarizePoses(m, 0, 20).flags[0], 0);
}

TEST(PoseSummary, TwoAMessageSecondAndNeighboursTakeTurns) {
  glint::estimator::PoseSummarizer summarizer(0.5, 20);
  std::set<int> seen;
  int summaries = 0;
  // 45 neighbours, REL_POSE at 10 Hz for 2 s: 4 summaries of 20 (45 neighbours covered by 3).
  for (int k = 0; k < 20; ++k) {
    if (auto s = summarizer.offer(posesOf(1, 45, 1'000'000 + 100'000 * k))) {
      ++summaries;
      EXPECT_EQ(s->num_poses, 20);
      EXPECT_EQ(s->num_neighbours, 45);
      if (summaries <= 3)
        for (int id : s->target_id) seen.insert(id);
    }
  }
  EXPECT_EQ(summaries, 4);
  EXPECT_EQ(seen.size(), 45u);
  // A clock that went back (a restarted simulator) starts afresh instead of falling silent.
  EXPECT_TRUE(summarizer.offer(posesOf(1, 45, 0)).has_value());
}
