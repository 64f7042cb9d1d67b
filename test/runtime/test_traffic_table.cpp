// The traffic a heartbeat carries: the bus counts each channel's bytes where it sent them, and
// every fifth heartbeat's table holds exactly what each channel sent since the table before.
#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>
#include <glint/status_t.hpp>

#include <map>
#include <string>

#include "runtime/bus.hpp"
#include "runtime/traffic_table.hpp"

using glint::runtime::BusPlace;
using glint::runtime::BusPlacement;
using glint::runtime::ChannelTraffic;
using glint::runtime::TrafficTable;

namespace {

std::map<std::string, int> tableOf(const glint::status_t& s) {
  std::map<std::string, int> out;
  for (int k = 0; k < s.num_channels; ++k) out[s.channel[k]] = s.channel_bytes[k];
  return out;
}

}  // namespace

TEST(BusTraffic, CountsEachChannelsBytesOnTheBusItWentOn) {
  glint::runtime::BusUrls urls{"memq://", {"memq://"}, "memq://", BusPlacement::parse("ODOM=sim")};
  glint::runtime::LcmBus bus(urls);
  glint::odometry_t o{};
  o.sender_id = 2;
  glint::status_t s{};
  s.process = "glint-agent";
  for (int k = 0; k < 3; ++k) bus.publish("ODOM_2", o);
  bus.publish("STATUS_AGENT_2", s);
  bus.publish("REL_POSE_2", o);  // onboard by the default table (any type will do for the count)
  const auto& sent = bus.sentPerChannel();
  ASSERT_EQ(sent.size(), 3u);
  EXPECT_EQ(sent.at("ODOM_2").place, BusPlace::kSim);
  EXPECT_EQ(sent.at("ODOM_2").messages, 3);
  EXPECT_EQ(sent.at("ODOM_2").bytes, 3 * o.getEncodedSize());
  EXPECT_EQ(sent.at("STATUS_AGENT_2").place, BusPlace::kSwarm);
  EXPECT_EQ(sent.at("STATUS_AGENT_2").bytes, s.getEncodedSize());
  EXPECT_EQ(sent.at("REL_POSE_2").place, BusPlace::kOnboard);
  // One URL: everything on the swarm bus, as before the split.
  glint::runtime::LcmBus one("memq://");
  one.publish("ODOM_2", o);
  EXPECT_EQ(one.sentPerChannel().at("ODOM_2").place, BusPlace::kSwarm);
}

TEST(TrafficTable, EveryFifthHeartbeatCarriesWhatWasSentSinceTheLast) {
  TrafficTable table(0);
  std::map<std::string, ChannelTraffic> sent;
  glint::status_t msg{};
  for (int beat = 1; beat <= 10; ++beat) {
    sent["AGENT_STATE_3"] = {BusPlace::kSwarm, 10 * beat, 250 * 10 * beat};
    sent["REL_POSE_3"] = {BusPlace::kOnboard, 10 * beat, 1700 * 10 * beat};
    if (beat == 7) sent["POSE_SUMMARY_3"] = {BusPlace::kSwarm, 1, 90};
    table.fill(sent, beat * 1'000'000, false, &msg);
    if (beat % 5 != 0) {
      EXPECT_EQ(msg.num_channels, 0) << beat;
      EXPECT_EQ(msg.traffic_period_s, 0.0f);
      EXPECT_TRUE(msg.channel.empty() && msg.channel_bus.empty() && msg.channel_bytes.empty());
      continue;
    }
    EXPECT_FLOAT_EQ(msg.traffic_period_s, 5.0f);
    const auto t = tableOf(msg);
    EXPECT_EQ(t.at("AGENT_STATE_3"), 250 * 50);  // five seconds of 10 messages of 250 B
    EXPECT_EQ(t.at("REL_POSE_3"), 1700 * 50);
    EXPECT_EQ(t.count("POSE_SUMMARY_3"), beat == 10 ? 1u : 0u);
    ASSERT_EQ(msg.num_channels, static_cast<int>(msg.channel_bus.size()));
    for (int k = 0; k < msg.num_channels; ++k)
      EXPECT_EQ(msg.channel_bus[k], msg.channel[k] == "REL_POSE_3" ? 1 : 0) << msg.channel[k];
  }
  // The final heartbeat carries the rest whatever the count; a channel that sent nothing is left out.
  sent["AGENT_STATE_3"].bytes += 500;
  table.fill(sent, 12'000'000, true, &msg);
  EXPECT_FLOAT_EQ(msg.traffic_period_s, 2.0f);
  EXPECT_EQ(tableOf(msg), (std::map<std::string, int>{{"AGENT_STATE_3", 500}}));
  glint::status_t round;
  std::vector<uint8_t> buf(msg.getEncodedSize());
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  ASSERT_EQ(round.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(tableOf(round), tableOf(msg));
}

// The simulator at 40 aircraft publishes more channels than a table holds: per-aircraft channels
// are summed by base, so the total is kept exactly.
TEST(TrafficTable, ManyChannelsAreSummedByBaseAndNoByteIsLost) {
  TrafficTable table(0);
  std::map<std::string, ChannelTraffic> sent;
  int64_t total = 0;
  for (int id = 0; id < 40; ++id) {
    sent["ODOM_" + std::to_string(id)] = {BusPlace::kLink, 250, 250 * 120};
    sent["TRUTH_" + std::to_string(id)] = {BusPlace::kSim, 50, 50 * (1000 + id)};
    total += 250 * 120 + 50 * (1000 + id);
  }
  sent["UWB_RANGE"] = {BusPlace::kSim, 1000, 36000};
  total += 36000;
  glint::status_t msg{};
  table.fill(sent, 1'000'000, true, &msg);
  const auto t = tableOf(msg);
  EXPECT_EQ(t.size(), 3u);
  EXPECT_EQ(t.at("ODOM_*"), 40 * 250 * 120);
  EXPECT_EQ(t.at("UWB_RANGE"), 36000);
  int64_t sum = 0;
  for (int32_t b : msg.channel_bytes) sum += b;
  EXPECT_EQ(sum, total);
  // Past 64 bases: the largest 63 kept, the rest summed as "*".
  TrafficTable wide(0);
  std::map<std::string, ChannelTraffic> bases;
  for (int k = 0; k < 100; ++k) bases["BASE" + std::to_string(1000 + k)] = {BusPlace::kSwarm, 1, 1000 + k};
  wide.fill(bases, 1'000'000, true, &msg);
  ASSERT_EQ(msg.num_channels, 64);
  const auto w = tableOf(msg);
  EXPECT_EQ(w.count("BASE1099"), 1u);  // the largest
  EXPECT_EQ(w.count("BASE1000"), 0u);  // among the smallest, summed
  int64_t rest = 0;
  for (int k = 0; k < 37; ++k) rest += 1000 + k;
  EXPECT_EQ(w.at("*"), rest);
}
