// Which bus a channel lives on (runtime/bus_placement.hpp), the buses' URLs beside a swarm URL
// (runtime/lcm_url.hpp), and an LcmBus on several buses: each message on its channel's bus only,
// a subscription on every bus its regex can hear, no message twice.
#include <gtest/gtest.h>

#include <glint/odometry_t.hpp>
#include <glint/status_t.hpp>

#include <stdexcept>

#include "runtime/bus.hpp"
#include "runtime/bus_placement.hpp"
#include "runtime/lcm_url.hpp"

using glint::runtime::BusPlace;
using glint::runtime::BusPlacement;

TEST(BusPlacement, DefaultTableKeepsAnAircraftsOwnChannelsOnboard) {
  const BusPlacement p;
  for (const char* c : {"ODOM_3", "CMD_VEL_0", "BLOBS_12", "CAMERA_7", "REL_POSE_1", "UWB_RANGE"})
    EXPECT_EQ(p.placeOf(c), BusPlace::kOnboard) << c;
  for (const char* c : {"AGENT_STATE_3", "DATASET", "STATUSX_3", "FORMATIONS"}) EXPECT_EQ(p.placeOf(c), BusPlace::kSwarm) << c;
  // Heartbeats (a family: STATUS_<PROCESS>_<id>) and summaries go down to the ground, the
  // formation comes up from it: neither wakes the estimators listening to the agent states.
  for (const char* c : {"POSE_SUMMARY_3", "STATUS_ESTIMATOR_3", "STATUS_SIM_ALL", "STATUS_LAUNCH_ALL"})
    EXPECT_EQ(p.placeOf(c), BusPlace::kTelemetry) << c;
  EXPECT_EQ(p.placeOf("FORMATION"), BusPlace::kCommand);
  EXPECT_EQ(p.placeOf("TRUTH"), BusPlace::kSim);
  EXPECT_EQ(glint::runtime::channelBase("STATUS_ESTIMATOR_3"), "STATUS_ESTIMATOR");
  EXPECT_EQ(glint::runtime::channelBase("REL_POSE_"), "REL_POSE_");
  EXPECT_EQ(glint::runtime::channelBase("UWB_RANGE"), "UWB_RANGE");
}

TEST(BusPlacement, ARegexListensWhereItsChannelsCanBe) {
  const BusPlacement p = BusPlacement::parse("ODOM=sim,CMD_VEL=sim");
  using V = std::vector<BusPlace>;
  EXPECT_EQ(p.placesFor("CMD_VEL_[0-9]+"), V{BusPlace::kSim});
  EXPECT_EQ(p.placesFor("ODOM_3"), V{BusPlace::kSim});
  EXPECT_EQ(p.placesFor("REL_POSE_[0-9]{1,4}"), V{BusPlace::kOnboard});
  EXPECT_EQ(p.placesFor("AGENT_STATE_[0-9]+"), V{BusPlace::kSwarm});
  EXPECT_EQ(p.placesFor("STATUS_.*"), V{BusPlace::kTelemetry});
  EXPECT_EQ(p.placesFor("STATUS_ESTIMATOR_[0-9]+"), V{BusPlace::kTelemetry});
  EXPECT_EQ(p.placesFor("POSE_SUMMARY_[0-9]+"), V{BusPlace::kTelemetry});
  EXPECT_EQ(p.placesFor("FORMATION"), V{BusPlace::kCommand});
  EXPECT_EQ(p.placesFor("TRUTH"), V{BusPlace::kSim});
  // A head that could start channels of every bus listens on every bus.
  const V all = p.placesFor(".*");
  EXPECT_EQ(all.size(), 5u);  // swarm, onboard, sim, telemetry, command
  const V c = p.placesFor("C.*");  // CMD_VEL (sim), CAMERA (onboard), and any swarm channel
  EXPECT_EQ(c.size(), 3u);
  const V s = p.placesFor("S.*");  // STATUS_* (telemetry), and any swarm channel
  EXPECT_EQ(s, (V{BusPlace::kSwarm, BusPlace::kTelemetry}));
}

TEST(BusPlacement, OverridesParseAndPrintBack) {
  const BusPlacement p = BusPlacement::parse("ODOM=sim,CMD_VEL=sim,UWB_RANGE=sim");
  EXPECT_EQ(p.overrides(), "CMD_VEL=sim,ODOM=sim,UWB_RANGE=sim");
  EXPECT_EQ(BusPlacement::parse(p.overrides()), p);
  EXPECT_EQ(BusPlacement::parse("").overrides(), "");
  EXPECT_THROW(BusPlacement::parse("ODOM"), std::invalid_argument);
  EXPECT_THROW(BusPlacement::parse("ODOM=radio"), std::invalid_argument);
  EXPECT_THROW(BusPlacement::parse("odom=sim"), std::invalid_argument);
  EXPECT_THROW(BusPlacement::parse("=sim"), std::invalid_argument);
  // A longer entry wins over the family it extends.
  const BusPlacement q = BusPlacement::parse("STATUS_SIM_ALL=swarm");
  EXPECT_EQ(q.placeOf("STATUS_SIM_ALL"), BusPlace::kSwarm);
  EXPECT_EQ(q.placeOf("STATUS_AGENT_2"), BusPlace::kTelemetry);
  EXPECT_EQ(BusPlacement::parse("FORMATION=swarm,STATUS=swarm").overrides(), "FORMATION=swarm,STATUS=swarm");
}

TEST(BusUrls, SimAndOnboardBusesSitBesideTheSwarmsPort) {
  const std::string swarm = "udpm://239.255.76.67:7667?ttl=1&recv_buf_size=4194304";
  EXPECT_EQ(glint::runtime::simBusUrl(swarm), "udpm://239.255.76.67:7668?ttl=1&recv_buf_size=4194304");
  EXPECT_EQ(glint::runtime::onboardBusUrl(swarm, 3), "udpm://239.255.76.67:7672?ttl=0&recv_buf_size=4194304");
  EXPECT_EQ(glint::runtime::udpmPort("udpm://239.255.76.67"), 7667);
  EXPECT_EQ(glint::runtime::withPort("udpm://239.255.76.67?ttl=0", 9000), "udpm://239.255.76.67:9000?ttl=0");
  EXPECT_THROW(glint::runtime::onboardBusUrl("udpm://239.255.76.67:65534", 5), std::invalid_argument);
  EXPECT_THROW(glint::runtime::udpmPort("udpm://239.255.76.67:x"), std::invalid_argument);
  EXPECT_THROW(glint::runtime::simBusUrl("memq://"), std::invalid_argument);
  EXPECT_THROW(glint::runtime::onboardBusUrl(swarm, -1), std::invalid_argument);
  // Telemetry and command past the last aircraft's link (id 1023 on port + 2049), the swarm's TTL.
  EXPECT_EQ(glint::runtime::linkBusUrl(swarm, 1023), "udpm://239.255.76.67:9716?ttl=1&recv_buf_size=4194304");
  EXPECT_EQ(glint::runtime::telemetryBusUrl(swarm), "udpm://239.255.76.67:9717?ttl=1&recv_buf_size=4194304");
  EXPECT_EQ(glint::runtime::commandBusUrl(swarm), "udpm://239.255.76.67:9718?ttl=1&recv_buf_size=4194304");
  EXPECT_THROW(glint::runtime::telemetryBusUrl("udpm://239.255.76.67:64000"), std::invalid_argument);
}

// The telemetry and command buses: an aircraft's heartbeat and the ground's formation each go on
// their own bus, and a process listening to the agent states hears neither.
TEST(LcmBusRouting, HeartbeatsAndFormationKeepOffTheAgentStates) {
  glint::runtime::BusUrls sender{"memq://", {}, "", BusPlacement()};
  sender.telemetry = "memq://";
  sender.command = "memq://";
  glint::runtime::LcmBus bus(sender);
  int states = 0, status = 0, formation = 0;
  bus.subscribeRecording("AGENT_STATE_[0-9]+", [&](int64_t, const void*, uint32_t, const std::string&) { ++states; }, 10);
  bus.subscribeRecording("STATUS_.*", [&](int64_t, const void*, uint32_t, const std::string&) { ++status; }, 10);
  bus.subscribeRecording("FORMATION", [&](int64_t, const void*, uint32_t, const std::string&) { ++formation; }, 10);
  glint::status_t s{};
  bus.publish("STATUS_ESTIMATOR_2", s);
  bus.publish("FORMATION", s);  // the bytes do not matter to a recording subscription
  bus.publish("AGENT_STATE_2", s);
  for (int k = 0; k < 10; ++k) bus.spinOnce(0);
  EXPECT_EQ(states, 1);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(formation, 1);
  EXPECT_EQ(bus.sentPerChannel().at("STATUS_ESTIMATOR_2").place, BusPlace::kTelemetry);
  EXPECT_EQ(bus.sentPerChannel().at("FORMATION").place, BusPlace::kCommand);
  EXPECT_EQ(bus.sentPerChannel().at("AGENT_STATE_2").place, BusPlace::kSwarm);
  // Without those buses a process sends both on the swarm bus, as on one bus.
  glint::runtime::LcmBus plain(glint::runtime::BusUrls{"memq://", {}, "", BusPlacement()});
  plain.publish("STATUS_ESTIMATOR_2", s);
  EXPECT_EQ(plain.sentPerChannel().at("STATUS_ESTIMATOR_2").place, BusPlace::kSwarm);
}

// memq:// gives each LCM instance its own queue: three buses in one process.
TEST(LcmBusRouting, EachMessageArrivesOnceOnItsBus) {
  glint::runtime::BusUrls urls{"memq://", {"memq://"}, "memq://", BusPlacement::parse("ODOM=sim")};
  glint::runtime::LcmBus bus(urls);
  int odom = 0, all = 0, status = 0;
  bus.subscribe<glint::odometry_t>("ODOM_[0-9]+", [&](const glint::odometry_t&, const std::string&) { ++odom; }, 10);
  bus.subscribe<glint::status_t>("STATUS_.*", [&](const glint::status_t&, const std::string&) { ++status; }, 10);
  bus.subscribeRecording(".*", [&](int64_t, const void*, uint32_t, const std::string&) { ++all; }, 10);
  glint::odometry_t o{};
  o.sender_id = 2;
  bus.publish("ODOM_2", o);
  glint::status_t s{};
  bus.publish("STATUS_AGENT_2", s);
  for (int k = 0; k < 10; ++k) bus.spinOnce(0);
  EXPECT_EQ(odom, 1);
  EXPECT_EQ(status, 1);
  EXPECT_EQ(all, 2);  // the recorder listens on all three buses and hears each message once
}

TEST(BusPlacement, LinksCarryOneAircraftsChannels) {
  const BusPlacement p = BusPlacement::parse("ODOM=link,CMD_VEL=link");
  EXPECT_EQ(p.placeOf("ODOM_3"), BusPlace::kLink);
  EXPECT_EQ(glint::runtime::channelId("ODOM_3"), 3);
  EXPECT_EQ(glint::runtime::channelId("UWB_RANGE"), -1);
  EXPECT_EQ(glint::runtime::channelId("STATUS_SIM_ALL"), -1);
  EXPECT_EQ(glint::runtime::linkBusUrl("udpm://239.255.76.67:7667?ttl=1", 4), "udpm://239.255.76.67:8697?ttl=1");
  // The simulator's links: ODOM_3 goes out on aircraft 3's only, and comes back once.
  glint::runtime::BusUrls urls{"memq://", {}, "memq://", p, {{2, "memq://"}, {3, "memq://"}}};
  glint::runtime::LcmBus bus(urls);
  int odom3 = 0, all_odom = 0;
  bus.subscribe<glint::odometry_t>("ODOM_3", [&](const glint::odometry_t&, const std::string&) { ++odom3; }, 10);
  bus.subscribe<glint::odometry_t>("ODOM_[0-9]+", [&](const glint::odometry_t&, const std::string&) { ++all_odom; }, 10);
  glint::odometry_t o{};
  bus.publish("ODOM_3", o);
  bus.publish("ODOM_2", o);
  for (int k = 0; k < 10; ++k) bus.spinOnce(0);
  EXPECT_EQ(odom3, 1);
  EXPECT_EQ(all_odom, 2);
}

// A range names no aircraft in its channel: the simulator sends it for each end on that end's
// link, and an aircraft's process (its own link only) hears its own ranges alone.
TEST(BusPlacement, ARangeGoesOnTheLinkOfTheAircraftItIsFor) {
  const BusPlacement p = BusPlacement::parse("UWB_RANGE=link");
  glint::runtime::BusUrls sim_urls{"memq://", {}, "", p, {{2, "memq://"}, {3, "memq://"}, {4, "memq://"}}};
  glint::runtime::LcmBus sim(sim_urls);
  EXPECT_TRUE(sim.onLinks("UWB_RANGE"));
  int all = 0;
  sim.subscribeRecording("UWB_RANGE", [&](int64_t, const void*, uint32_t, const std::string&) { ++all; }, 10);
  glint::status_t s{};
  sim.publishForAircraft(2, "UWB_RANGE", s);
  sim.publishForAircraft(4, "UWB_RANGE", s);
  for (int k = 0; k < 10; ++k) sim.spinOnce(0);
  EXPECT_EQ(all, 2);  // one copy on link 2, one on link 4, none on link 3
  EXPECT_EQ(sim.sentPerChannel().at("UWB_RANGE").messages, 2);
  // One bus: no links here, so the channel is not on the links (the simulator then sends it once).
  glint::runtime::LcmBus one(glint::runtime::BusUrls{"memq://", {}, "", p});
  EXPECT_FALSE(one.onLinks("UWB_RANGE"));
}
