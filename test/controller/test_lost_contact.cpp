// A lost leader and lost neighbours at the node level, on message time: the follower hovers
// within 1 s of the leader's last measurement and says why; it follows again as soon as the
// leader is heard; a silent neighbour leaves the computation and is re-acquired.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>

#include "controller/controller_node.hpp"
#include "formation_messages.hpp"

namespace {

using glint::testing::threeAircraftFormation;

using P = glint::relative_pose_t;

// The estimator's pose of target at message time t_s, last measured at heard_s (as the estimator
// reports a neighbour whose broadcasts stopped: the age grows; stale after 2 s).
P pose(int target, double t_s, double heard_s, double x, double y) {
  P p{};
  p.utime = std::llround(t_s * 1e6);
  p.sender_id = 1;
  p.target_id = target;
  p.source = P::SOURCE_UWB;
  p.valid = true;
  p.age_s = t_s - heard_s;
  p.stale = p.age_s > 2.0;
  p.position_m[0] = x;
  p.position_m[1] = y;
  return p;
}

struct Step {
  double t_s;
  glint::velocity_cmd_t cmd;
  glint::controller::VelocityCommand detail;
};

// Follower 1, 0.6 m off its place, at 10 Hz of message time from 0 to end_s; heard(id, t) gives
// when target id was last measured at t (nullopt: never, no pose published).
std::vector<Step> fly(double end_s, const std::function<std::optional<double>(int, double)>& heard) {
  glint::controller::ControllerNode node(1, {});
  EXPECT_TRUE(node.onFormation(threeAircraftFormation()).empty());
  std::vector<Step> steps;
  for (int k = 1; k <= std::lround(end_s * 10); ++k) {
    const double t = k * 0.1;
    glint::relative_poses_t msg{};
    msg.utime = std::llround(t * 1e6);
    msg.sender_id = 1;
    // Seen from 1 (target +1,+1 from the leader), standing 0.6 m short in x.
    if (auto h = heard(0, t)) msg.poses.push_back(pose(0, t, *h, -0.4, -1.0));
    if (auto h = heard(2, t)) msg.poses.push_back(pose(2, t, *h, -2.4, 0.0));
    msg.num_poses = static_cast<int32_t>(msg.poses.size());
    std::vector<glint::velocity_cmd_t> out;
    EXPECT_TRUE(node.onRelativePoses(msg, &out).empty());
    EXPECT_EQ(out.size(), 1u);
    if (!out.empty()) steps.push_back({t, out.front(), node.lastCommand()});
  }
  return steps;
}

double speed(const glint::velocity_cmd_t& c) { return std::sqrt(c.vel_mps[0] * c.vel_mps[0] + c.vel_mps[1] * c.vel_mps[1] + c.vel_mps[2] * c.vel_mps[2]); }

// Measured every 0.1 s (ranges at 25 Hz per pair, broadcasts at 10 Hz): heard 0.1 s ago.
std::optional<double> alwaysHeard(double t) { return t - 0.1; }

}  // namespace

TEST(LostContact, FollowerHoversWithinOneSecondOfTheLeadersSilenceAndResumes) {
  const double silent_from_s = 5.0, silent_to_s = 15.0;
  const auto steps = fly(25.0, [&](int id, double t) -> std::optional<double> {
    if (id == 0 && t >= silent_from_s && t < silent_to_s) return silent_from_s - 0.1;  // last measured before
    return alwaysHeard(t);
  });
  std::optional<double> hover_from, resumed_at;
  for (const auto& s : steps) {
    if (s.t_s < silent_from_s) {
      EXPECT_EQ(s.cmd.mode, glint::velocity_cmd_t::MODE_VELOCITY) << s.t_s;
      EXPECT_GT(speed(s.cmd), 0.2) << s.t_s;  // 0.6 m off: it flies
    } else if (s.t_s < silent_to_s) {
      const bool hovering = s.cmd.mode == glint::velocity_cmd_t::MODE_HOVER && speed(s.cmd) <= 0.05;
      if (hovering && !hover_from) hover_from = s.t_s;
      if (hover_from) {
        EXPECT_TRUE(hovering) << "hovers to the end of the silence, t " << s.t_s;
        EXPECT_NE(s.detail.reason.find("leader 0 silent"), std::string::npos) << s.detail.reason;
      }
    } else if (!resumed_at && s.cmd.mode == glint::velocity_cmd_t::MODE_VELOCITY && speed(s.cmd) > 0.2) {
      resumed_at = s.t_s;
    }
  }
  ASSERT_TRUE(hover_from.has_value());
  EXPECT_LE(*hover_from - silent_from_s, 1.0);
  EXPECT_GE(*hover_from - silent_from_s, 0.5);  // not before the leader's measurements are late
  ASSERT_TRUE(resumed_at.has_value());
  EXPECT_LE(*resumed_at - silent_to_s, 0.15);  // the first pose after it is heard again
}

TEST(LostContact, LeaderDroppedFromThePosesIsLostToo) {
  // The estimator may stop publishing the leader at all: its last measurement stays the last one.
  const auto steps = fly(10.0, [&](int id, double t) -> std::optional<double> {
    if (id == 0 && t >= 4.0) return std::nullopt;
    return alwaysHeard(t);
  });
  for (const auto& s : steps)
    if (s.t_s >= 4.9) {
      EXPECT_EQ(s.cmd.mode, glint::velocity_cmd_t::MODE_HOVER) << s.t_s;
    }
}

TEST(LostContact, LeaderNeverHeardIsNotLost) {
  // Before the leader's first estimate the follower flies on the others, as it always did.
  const auto steps = fly(5.0, [&](int id, double t) -> std::optional<double> {
    if (id == 0) return std::nullopt;
    return alwaysHeard(t);
  });
  for (const auto& s : steps) EXPECT_EQ(s.cmd.mode, glint::velocity_cmd_t::MODE_VELOCITY) << s.t_s;
}

TEST(LostContact, SilentNeighbourLeavesTheComputationAndIsReacquired) {
  const auto steps = fly(20.0, [&](int id, double t) -> std::optional<double> {
    if (id == 2 && t >= 6.0 && t < 12.0) return 5.9;
    return alwaysHeard(t);
  });
  for (const auto& s : steps) {
    EXPECT_EQ(s.cmd.mode, glint::velocity_cmd_t::MODE_VELOCITY) << s.t_s;  // the leader is there
    if (s.t_s < 6.9) {
      EXPECT_EQ(s.detail.neighbours_used, 2) << s.t_s;  // within 1 s: still used
    }
    if (s.t_s > 7.05 && s.t_s < 12.0) {
      EXPECT_EQ(s.detail.neighbours_used, 1) << s.t_s;
      EXPECT_EQ(s.detail.neighbours_stale, 1) << s.t_s;
    }
    if (s.t_s >= 12.0) {
      EXPECT_EQ(s.detail.neighbours_used, 2) << s.t_s;  // re-acquired at once
    }
  }
  // Without agent 2 the command rests on the leader alone: a different one.
  const auto at = [&](double t) {
    for (const auto& s : steps)
      if (std::abs(s.t_s - t) < 1e-6) return s.cmd;
    return glint::velocity_cmd_t{};
  };
  EXPECT_GT(std::abs(at(9.0).vel_mps[0] - at(5.0).vel_mps[0]) + std::abs(at(9.0).vel_mps[1] - at(5.0).vel_mps[1]), 1e-3);
  EXPECT_DOUBLE_EQ(at(15.0).vel_mps[0], at(5.0).vel_mps[0]);
}

TEST(LostContact, EventsSayWhoWentSilentAndCameBack) {
  glint::controller::LostContact contact(1, 1.0, 0.7);
  std::vector<glint::controller::NeighbourEstimate> est(2);
  est[0].id = 0;
  est[1].id = 2;
  const auto step = [&](double t, double heard0, double heard2) {
    auto e = est;
    e[0].utime = e[1].utime = std::llround(t * 1e6);
    e[0].age_s = t - heard0;
    e[1].age_s = t - heard2;
    contact.update(std::llround(t * 1e6), 0, &e);
    return e.size();
  };
  EXPECT_EQ(step(1.0, 0.9, 0.9), 2u);
  EXPECT_TRUE(contact.events().empty());
  EXPECT_EQ(step(2.0, 1.9, 0.9), 1u);  // agent 2 silent for 1.1 s: removed
  ASSERT_EQ(contact.events().size(), 1u);
  EXPECT_EQ(contact.events()[0], "agent 2 silent");
  EXPECT_FALSE(contact.leaderLost());
  step(2.7, 1.9, 0.9);  // the leader unmeasured for 0.8 s: lost (still used as an agent until 1 s)
  EXPECT_TRUE(contact.leaderLost());
  EXPECT_NEAR(contact.leaderSilentForS(), 0.8, 1e-9);
  ASSERT_EQ(contact.events().size(), 1u);
  EXPECT_EQ(contact.events()[0], "leader 0 lost: holding position");
  EXPECT_EQ(step(3.0, 2.95, 2.95), 2u);
  EXPECT_FALSE(contact.leaderLost());
  EXPECT_EQ(contact.events().size(), 2u);  // 2 heard again, the leader heard again
  // A clock that jumps back (a restart, a new log) forgets what was heard.
  EXPECT_EQ(step(0.5, 0.45, 0.45), 2u);
  EXPECT_FALSE(contact.leaderLost());
}
