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
  for (const char* c : {"AGENT_STATE_3", "POSE_SUMMARY_3", "FORMATION", "STATUS_ESTIMATOR_3", "STATUS_SIM_ALL", "DATASET"})
    EXPECT_EQ(p.placeOf(c), BusPlace::kSwarm) << c;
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
  EXPECT_EQ(p.placesFor("STATUS_.*"), V{BusPlace::kSwarm});
  EXPECT_EQ(p.placesFor("TRUTH"), V{BusPlace::kSim});
  // A head that could start channels of every bus listens on every bus.
  const V all = p.placesFor(".*");
  EXPECT_EQ(all.size(), 3u);
  const V c = p.placesFor("C.*");  // CMD_VEL (sim), CAMERA (onboard), and any swarm channel
  EXPECT_EQ(c.size(), 3u);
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
