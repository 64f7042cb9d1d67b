// sim/messages.hpp: each simulator event as its glint message, field by field (the simulator
// sends as -1, the range's tags and the odometry's frame L_i kept, truth's arrays per agent in
// order), through an LCM encode/decode, and accepted by the receive-side checks.
#include <gtest/gtest.h>

#include <vector>

#include "sanity/message_checks.hpp"
#include "sim/messages.hpp"

using namespace glint::sim;

namespace {
template <class M>
M roundTrip(const M& m) {
  std::vector<uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  M back;
  EXPECT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return back;
}
}  // namespace

TEST(SimMessages, RangeEvent) {
  RangeEvent r;
  r.utime = 12'345'678;
  r.id_a = 2;
  r.id_b = 7;
  r.range_m = 4.125;
  r.tag_a = 1;
  r.tag_b = -1;
  r.nlos = true;
  const auto m = roundTrip(toMessage(r));
  EXPECT_EQ(m.utime, 12'345'678);
  EXPECT_EQ(m.sender_id, -1);
  EXPECT_EQ(m.initiator_id, 2);
  EXPECT_EQ(m.responder_id, 7);
  EXPECT_EQ(m.range_m, 4.125);
  EXPECT_EQ(m.initiator_tag, 1);
  EXPECT_EQ(m.responder_tag, -1);
  EXPECT_STREQ(glint::sanity::check(m), "");
  // A default event keeps the body origins (-1) but has no range: the checks refuse it.
  const auto d = toMessage(RangeEvent{});
  EXPECT_EQ(d.initiator_tag, -1);
  EXPECT_EQ(d.responder_tag, -1);
  EXPECT_STRNE(glint::sanity::check(d), "");
}

TEST(SimMessages, OdometryEvent) {
  OdometryEvent o;
  o.utime = 99;
  o.id = 5;
  o.vel_mps = {1.5, -2.25, 0.125};
  o.height_m = 3.5;
  o.roll_rad = 0.1;
  o.pitch_rad = -0.2;
  o.yaw_rad = 2.5;
  o.yaw_rate_radps = -0.75;
  const auto m = roundTrip(toMessage(o));
  EXPECT_EQ(m.utime, 99);
  EXPECT_EQ(m.sender_id, 5);  // the aircraft, not the simulator
  EXPECT_EQ(m.vel_mps[0], 1.5);
  EXPECT_EQ(m.vel_mps[1], -2.25);
  EXPECT_EQ(m.vel_mps[2], 0.125);
  EXPECT_EQ(m.height_m, 3.5);
  EXPECT_EQ(m.roll_rad, 0.1);
  EXPECT_EQ(m.pitch_rad, -0.2);
  EXPECT_EQ(m.yaw_rad, 2.5);
  EXPECT_EQ(m.yaw_rate_radps, -0.75);
  EXPECT_STREQ(glint::sanity::check(m), "");
}

TEST(SimMessages, TruthEventKeepsAgentOrder) {
  TruthEvent t;
  t.utime = 1'000'000;
  for (int i = 0; i < 3; ++i) {
    AgentTruth a;
    a.id = i;
    a.position_m = {10.0 * i, -1.0 * i, 2.0 + i};
    a.vel_mps = {0.5 * i, 0.25, -0.125 * i};
    a.yaw_rad = 0.3 * i;
    a.frame_yaw_offset_rad = -0.1 * i;
    t.agents.push_back(a);
  }
  const auto m = roundTrip(toMessage(t));
  EXPECT_EQ(m.utime, 1'000'000);
  EXPECT_EQ(m.sender_id, -1);
  ASSERT_EQ(m.num_agents, 3);
  ASSERT_EQ(m.position_m.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(m.agent_id[i], i);
    EXPECT_EQ(m.position_m[i][0], 10.0 * i);
    EXPECT_EQ(m.position_m[i][1], -1.0 * i);
    EXPECT_EQ(m.position_m[i][2], 2.0 + i);
    EXPECT_EQ(m.vel_mps[i][0], 0.5 * i);
    EXPECT_EQ(m.vel_mps[i][1], 0.25);
    EXPECT_EQ(m.vel_mps[i][2], -0.125 * i);
    EXPECT_EQ(m.yaw_rad[i], 0.3 * i);
    EXPECT_EQ(m.frame_yaw_rad[i], -0.1 * i);
  }
  EXPECT_STREQ(glint::sanity::check(m), "");
}

TEST(SimMessages, EmptyTruthIsConsistent) {
  const auto m = roundTrip(toMessage(TruthEvent{}));
  EXPECT_EQ(m.num_agents, 0);
  EXPECT_TRUE(m.agent_id.empty());
  EXPECT_TRUE(m.frame_yaw_rad.empty());
  EXPECT_STREQ(glint::sanity::check(m), "");
}
