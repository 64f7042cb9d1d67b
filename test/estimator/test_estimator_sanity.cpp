// EstimatorNode against poisoned agent states: one far-future or absurd broadcast is refused
// before it reaches the localizer, so the run goes on exactly as without it; a swarm whose clock
// restarts is taken again after a few broadcasts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "estimator/estimator_node.hpp"
#include "sanity/carried_range.hpp"
#include "sensor_simulator.hpp"

using namespace glint::estimator;
using glint::estimator::testing::KinematicSwarm;

namespace {

glint::agent_state_t messageOf(const AgentStateSample& s, int64_t time_shift_us = 0) {
  glint::agent_state_t m{};
  m.utime = s.utime + time_shift_us;
  m.sender_id = s.id;
  for (int a = 0; a < 3; ++a) m.vel_mps[a] = s.vel_mps[a];
  m.height_m = s.height_m;
  for (const auto& r : s.ranges) {
    glint::uwb_range_t g{};
    g.utime = r.utime + time_shift_us;
    g.initiator_id = r.id_a;
    g.responder_id = r.id_b;
    g.range_m = r.range_m;
    m.ranges.push_back(*glint::sanity::carry(g, m.utime));
  }
  m.num_ranges = static_cast<int32_t>(m.ranges.size());
  return m;
}

struct FlightRun {
  std::vector<glint::relative_poses_t> out;
  std::vector<std::string> reasons;
  const glint::relative_pose_t* fused(int target) const {
    for (const auto& p : out.back().poses)
      if (p.target_id == target && p.source == glint::relative_pose_t::SOURCE_FUSED) return &p;
    return nullptr;
  }
};

// 30 s of the kinematic swarm seen by aircraft 0; at step `poison_at`, poison(m) is sent as an
// extra broadcast of aircraft 2.
template <class Poison>
FlightRun fly(int poison_at, Poison poison) {
  KinematicSwarm swarm;
  EstimatorNode node(0, SwarmEstimatorParams{});
  FlightRun run;
  for (int k = 0; k < 300; ++k) {
    for (const auto& s : swarm.step()) {
      const auto m = messageOf(s);
      if (k == poison_at && s.id == 2) {
        auto bad = m;
        poison(&bad);
        for (auto& why : node.onAgentState(bad, &run.out)) run.reasons.push_back(why);
      }
      for (auto& why : node.onAgentState(m, &run.out)) run.reasons.push_back(why);
    }
  }
  return run;
}

void expectSamePoses(const FlightRun& a, const FlightRun& b) {
  ASSERT_EQ(a.out.size(), b.out.size());
  const auto& pa = a.out.back().poses;
  const auto& pb = b.out.back().poses;
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) {
    EXPECT_EQ(pa[k].valid, pb[k].valid);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(pa[k].position_m[i], pb[k].position_m[i]);  // bit for bit
    EXPECT_EQ(pa[k].yaw_rad, pb[k].yaw_rad);
  }
}

}  // namespace

TEST(EstimatorSanity, CleanRunRefusesNothing) {
  const FlightRun clean = fly(-1, [](glint::agent_state_t*) {});
  EXPECT_TRUE(clean.reasons.empty()) << clean.reasons.front();
  ASSERT_NE(clean.fused(2), nullptr);
  EXPECT_TRUE(clean.fused(2)->valid);
}

// One far-future AGENT_STATE_2 once made every later state of aircraft 2 rejected, while its
// estimate stayed valid.
TEST(EstimatorSanity, FarFutureStateIsRefusedAndChangesNothing) {
  const FlightRun clean = fly(-1, [](glint::agent_state_t*) {});
  const FlightRun poisoned = fly(100, [](glint::agent_state_t* m) { m->utime += 1000'000'000; });
  ASSERT_EQ(poisoned.reasons.size(), 1u);
  EXPECT_NE(poisoned.reasons[0].find("jumped ahead"), std::string::npos) << poisoned.reasons[0];
  expectSamePoses(clean, poisoned);
  ASSERT_NE(poisoned.fused(2), nullptr);
  EXPECT_TRUE(poisoned.fused(2)->valid);
  EXPECT_FALSE(poisoned.fused(2)->stale);
  EXPECT_LT(poisoned.fused(2)->age_s, 0.5);
}

// One AGENT_STATE_2 with a velocity of 1e20 m/s once put aircraft 2 at 4e18 m, published valid.
TEST(EstimatorSanity, AbsurdVelocityIsRefusedAndChangesNothing) {
  const FlightRun clean = fly(-1, [](glint::agent_state_t*) {});
  const FlightRun poisoned = fly(100, [](glint::agent_state_t* m) {
    m->vel_mps[0] = 1e20;
    m->utime += 1;
  });
  ASSERT_EQ(poisoned.reasons.size(), 1u);
  EXPECT_NE(poisoned.reasons[0].find("velocity"), std::string::npos) << poisoned.reasons[0];
  expectSamePoses(clean, poisoned);
  for (const auto& p : poisoned.out.back().poses) {
    if (!p.valid) continue;
    EXPECT_LT(std::hypot(p.position_m[0], p.position_m[1], p.position_m[2]), 10.0);
  }
}

// A carried range measured far from its broadcast is dropped alone; the broadcast is used.
TEST(EstimatorSanity, FarOffCarriedRangeIsDroppedAlone) {
  const FlightRun poisoned = fly(100, [](glint::agent_state_t* m) {
    m->utime -= 1;  // just before the honest one: both are in order
    m->ranges.clear();
    glint::carried_range_t r{};
    r.age_us = -20'000'000;  // measured 20 s after the broadcast
    r.initiator_id = 2;
    r.responder_id = 0;
    r.range_mm = 2000;
    r.initiator_tag = r.responder_tag = -1;
    m->ranges.push_back(r);
    m->num_ranges = 1;
  });
  // (an empty list must not be read for the message: with the check off there is no reason at all)
  ASSERT_EQ(poisoned.reasons.size(), 1u) << (poisoned.reasons.empty() ? "none" : poisoned.reasons.back());
  EXPECT_NE(poisoned.reasons[0].find("carried range"), std::string::npos) << poisoned.reasons[0];
  EXPECT_TRUE(poisoned.fused(2)->valid);
}

// The whole swarm's clock restarts (a new log): 4 broadcasts per aircraft refused, the fifth
// re-bases it and the estimator starts over; the estimates come back.
TEST(EstimatorSanity, RestartedClockIsReacceptedAfterFiveBroadcasts) {
  KinematicSwarm swarm;
  EstimatorNode node(0, SwarmEstimatorParams{});
  std::vector<glint::relative_poses_t> out;
  std::vector<std::string> reasons;
  for (int k = 0; k < 200; ++k)
    for (const auto& s : swarm.step()) node.onAgentState(messageOf(s, 500'000'000), &out);
  for (int k = 0; k < 200; ++k)
    for (const auto& s : swarm.step())
      for (auto& why : node.onAgentState(messageOf(s), &out)) reasons.push_back(why);
  EXPECT_EQ(node.timeGate().rebased(), 4);  // one per aircraft
  EXPECT_GE(node.restarts(), 1);
  int refused = 0;
  for (const auto& r : reasons) refused += r.find("jumped back") != std::string::npos;
  EXPECT_EQ(refused, 4 * 4);
  bool valid = false;
  for (const auto& p : out.back().poses)
    if (p.target_id == 2 && p.source == glint::relative_pose_t::SOURCE_FUSED) valid = p.valid;
  EXPECT_TRUE(valid);
  EXPECT_LT(out.back().utime, 100'000'000);  // on the new clock
}

// What the estimator publishes is checked too: a valid pose at 4e18 m or with a NaN is published
// valid = false, with a reason; a plausible one passes untouched.
TEST(EstimatorSanity, ImplausibleEstimateIsPublishedInvalid) {
  glint::relative_poses_t poses{};
  poses.utime = 5'000'000;
  poses.sender_id = 0;
  poses.poses.resize(3);
  for (int k = 0; k < 3; ++k) {
    auto& p = poses.poses[k];
    p.utime = poses.utime;
    p.target_id = k + 1;
    p.valid = true;
    p.source = glint::relative_pose_t::SOURCE_FUSED;
    p.position_m[0] = 3.0;
    p.sources = 1;
  }
  poses.poses[1].position_m[0] = 4e18;
  poses.poses[2].yaw_rad = std::nan("");
  poses.num_poses = 3;
  std::vector<std::string> reasons;
  markImplausibleInvalid(&poses, &reasons);
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_NE(reasons[0].find("aircraft 2 farther than 1 km"), std::string::npos) << reasons[0];
  EXPECT_NE(reasons[1].find("aircraft 3 not finite"), std::string::npos) << reasons[1];
  EXPECT_TRUE(poses.poses[0].valid);
  EXPECT_EQ(poses.poses[0].position_m[0], 3.0);
  for (int k = 1; k < 3; ++k) {
    EXPECT_FALSE(poses.poses[k].valid);
    EXPECT_EQ(poses.poses[k].position_m[0], 0.0);
    EXPECT_EQ(poses.poses[k].sources, 0);
    EXPECT_EQ(poses.poses[k].target_id, k + 1);
  }
}

namespace {

// 40 s of the kinematic swarm seen by aircraft 0; with jump, aircraft 2's clock (its broadcasts
// and the ranges they carry) runs 1000 s ahead over steps [100, 130) and is back after. Every
// output is kept, and aircraft 2's true position in L_0 at the end.
struct JumpRun {
  std::vector<glint::relative_poses_t> out;
  std::vector<std::string> reasons;
  Eigen::Vector3d truth_2_m = Eigen::Vector3d::Zero();
  int64_t forgotten = 0, restarts = 0;
};

JumpRun flyWithJump(const SwarmEstimatorParams& params, bool jump) {
  KinematicSwarm swarm;
  EstimatorNode node(0, params);
  JumpRun run;
  for (int k = 0; k < 400; ++k) {
    for (const auto& s : swarm.step()) {
      const bool off = jump && s.id == 2 && k >= 100 && k < 130;
      for (auto& why : node.onAgentState(messageOf(s, off ? 1000'000'000 : 0), &run.out)) run.reasons.push_back(why);
    }
  }
  const Eigen::Vector3d d = swarm.pos_w[2] - swarm.pos_w[0];
  run.truth_2_m = Eigen::AngleAxisd(-swarm.theta_rad[0], Eigen::Vector3d::UnitZ()) * d;
  run.forgotten = node.forgotten();
  run.restarts = node.restarts();
  return run;
}

const glint::relative_pose_t* fusedOf(const glint::relative_poses_t& m, int target) {
  for (const auto& p : m.poses)
    if (p.target_id == target && p.source == glint::relative_pose_t::SOURCE_FUSED) return &p;
  return nullptr;
}

int countWith(const std::vector<std::string>& reasons, const std::string& needle) {
  int n = 0;
  for (const auto& r : reasons) n += r.find(needle) != std::string::npos;
  return n;
}

}  // namespace

// A neighbour whose clock jumps is forgotten alone: with pairwise estimates (each neighbour on
// its own) the other neighbours' poses are bit-identical to a clean run's at every output, and
// the jumped one is re-acquired once its clock is back.
TEST(EstimatorSanity, JumpedNeighbourIsForgottenAloneOthersBitIdentical) {
  SwarmEstimatorParams params;
  params.joint.enabled = false;
  const JumpRun clean = flyWithJump(params, false);
  const JumpRun jumped = flyWithJump(params, true);
  EXPECT_EQ(jumped.forgotten, 2);  // when it jumped ahead, when it came back
  EXPECT_EQ(jumped.restarts, 0);
  EXPECT_EQ(countWith(jumped.reasons, "jumped ahead"), 4);
  EXPECT_EQ(countWith(jumped.reasons, "jumped back"), 4);
  EXPECT_EQ(countWith(jumped.reasons, "too far from the observer's own time"), 30 - 4);
  ASSERT_EQ(jumped.out.size(), clean.out.size());
  int compared = 0;
  for (std::size_t k = 0; k < clean.out.size(); ++k) {
    for (int target : {1, 3}) {
      for (const auto& a : clean.out[k].poses) {
        if (a.target_id != target) continue;
        const glint::relative_pose_t* b = nullptr;
        for (const auto& p : jumped.out[k].poses)
          if (p.target_id == target && p.source == a.source) b = &p;
        ASSERT_NE(b, nullptr) << "output " << k << " target " << target;
        ASSERT_EQ(a.valid, b->valid) << "output " << k;
        for (int i = 0; i < 3; ++i) ASSERT_EQ(a.position_m[i], b->position_m[i]) << "output " << k;  // bit for bit
        ASSERT_EQ(a.yaw_rad, b->yaw_rad) << "output " << k;
        ASSERT_EQ(a.stale, b->stale) << "output " << k;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 1000);
  // Aircraft 2: invalid or stale right after the jump, valid again and close to the truth at the end.
  const auto* during = fusedOf(jumped.out[125], 2);
  EXPECT_TRUE(during == nullptr || !during->valid || during->stale);
  const auto* last = fusedOf(jumped.out.back(), 2);
  ASSERT_NE(last, nullptr);
  EXPECT_TRUE(last->valid);
  EXPECT_FALSE(last->stale);
  const Eigen::Vector3d p(last->position_m[0], last->position_m[1], last->position_m[2]);
  EXPECT_LT((p - jumped.truth_2_m).norm(), 0.5) << "re-acquired at " << p.transpose() << ", truth "
                                                << jumped.truth_2_m.transpose();
}

// With the joint refinement (the default) the neighbours are coupled through the swarm's ranges,
// so forgetting aircraft 2 changes the others slightly, but they go on: valid at every output
// after the jump (a whole restart would drop them all), near the clean run's poses.
TEST(EstimatorSanity, JumpedNeighbourWithJointRefinementLeavesTheOthersGoingOn) {
  const JumpRun clean = flyWithJump(SwarmEstimatorParams{}, false);
  const JumpRun jumped = flyWithJump(SwarmEstimatorParams{}, true);
  EXPECT_EQ(jumped.forgotten, 2);
  EXPECT_EQ(jumped.restarts, 0);
  ASSERT_EQ(jumped.out.size(), clean.out.size());
  double worst_m = 0.0;
  for (std::size_t k = 100; k < clean.out.size(); ++k) {
    for (int target : {1, 3}) {
      const auto* a = fusedOf(clean.out[k], target);
      const auto* b = fusedOf(jumped.out[k], target);
      ASSERT_NE(a, nullptr);
      ASSERT_NE(b, nullptr) << "output " << k;
      ASSERT_TRUE(a->valid);
      ASSERT_TRUE(b->valid) << "output " << k << " target " << target;
      worst_m = std::max(worst_m, std::hypot(a->position_m[0] - b->position_m[0], a->position_m[1] - b->position_m[1],
                                             a->position_m[2] - b->position_m[2]));
    }
  }
  std::printf("[ jump     ] joint: aircraft 1 and 3 at most %.3f m from the clean run after aircraft 2's jump\n", worst_m);
  EXPECT_LT(worst_m, 0.3);
  const auto* last = fusedOf(jumped.out.back(), 2);
  ASSERT_NE(last, nullptr);
  EXPECT_TRUE(last->valid);
  const Eigen::Vector3d p(last->position_m[0], last->position_m[1], last->position_m[2]);
  EXPECT_LT((p - jumped.truth_2_m).norm(), 0.5) << p.transpose() << " vs " << jumped.truth_2_m.transpose();
}
