// The agents' side of the UWB pipeline: AgentStateBuilder turns simulated odometry and ranges
// into the 10 Hz state broadcasts the estimators consume (their tests: test/estimator).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "agents/agent_state_builder.hpp"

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

// A flood of ranges in one period: the broadcast carries at most the type's declared maximum (a
// larger one every receiver would refuse whole); the rest are refused with a reason.
TEST(AgentStateBuilder, CapsTheRangesOfOneBroadcast) {
  glint::agents::AgentStateBuilder b(1, 100000);
  glint::odometry_t o{};
  o.sender_id = 1;
  o.utime = 1000;
  ASSERT_TRUE(b.addOdometry(o).empty());
  ASSERT_FALSE(b.takeDue().has_value());  // the first period ends at 0.1 s
  const int64_t cap = glint::lcmtypes::limits::agent_state_t_num_ranges;
  int refused = 0;
  for (int64_t k = 0; k < cap + 100; ++k) {
    glint::uwb_range_t r{};
    r.utime = 2000 + k;
    r.initiator_id = 1;
    r.responder_id = 2;
    r.range_m = 3.0;
    refused += b.addRange(r).empty() ? 0 : 1;
  }
  EXPECT_EQ(refused, 100);
  o.utime = 200000;
  ASSERT_TRUE(b.addOdometry(o).empty());
  const auto state = b.takeDue();
  ASSERT_TRUE(state.has_value());
  EXPECT_EQ(state->num_ranges, cap);
  EXPECT_EQ(static_cast<int64_t>(state->ranges.size()), cap);
}
