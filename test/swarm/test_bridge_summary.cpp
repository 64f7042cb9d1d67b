// summary.json's mavlink_bridges from the bridges' heartbeats: the detail's key=value pairs, the
// setpoint rate once streaming (start and stop left out), totals over bridges.
#include <gtest/gtest.h>

#include "swarm/bridge_summary.hpp"

namespace {

glint::status_t beat(double uptime_s, const std::string& detail, int8_t state = glint::status_t::STATE_RUNNING) {
  glint::status_t s{};
  s.uptime_s = uptime_s;
  s.state = state;
  s.detail = detail;
  return s;
}

}  // namespace

TEST(BridgeSummary, DetailPairs) {
  const auto p = glint::swarm::detailPairs("state=offboard mode=AUTO.LOITER crc_errors=3 | autopilot lost: no HEARTBEAT");
  EXPECT_EQ(p.at("state"), "offboard");
  EXPECT_EQ(p.at("mode"), "AUTO.LOITER");
  EXPECT_EQ(p.at("crc_errors"), "3");
  EXPECT_EQ(p.count("lost:"), 0u);
}

TEST(BridgeSummary, RatesOnceStreamingAndTotals) {
  glint::swarm::BridgeSummary s;
  s.add("STATUS_MAVLINK_0", beat(1.0, "state=waiting setpoint_hz=0.0 crc_errors=0"));
  s.add("STATUS_MAVLINK_0", beat(2.0, "state=streaming setpoint_hz=12.0 crc_errors=0"));  // the start
  s.add("STATUS_MAVLINK_0", beat(3.0, "state=offboard setpoint_hz=20.1 crc_errors=0"));
  s.add("STATUS_MAVLINK_0", beat(4.0, "state=offboard setpoint_hz=19.8 crc_errors=1"));
  s.add("STATUS_MAVLINK_0", beat(5.0, "state=offboard setpoint_hz=3.0 crc_errors=1", glint::status_t::STATE_STOPPING));
  s.add("STATUS_MAVLINK_1", beat(3.0, "state=lost setpoint_hz=20.0 crc_errors=2 | autopilot lost"));
  s.add("STATUS_MAVLINK_1", beat(4.0, "state=offboard setpoint_hz=20.4 crc_errors=2"));
  const auto j = s.json();
  EXPECT_EQ(j["count"], 2);
  EXPECT_EQ(j["crc_errors"], 3);
  EXPECT_DOUBLE_EQ(j["setpoint_hz_min"].get<double>(), 19.8);
  EXPECT_DOUBLE_EQ(j["bridges"]["STATUS_MAVLINK_0"]["setpoint_hz_median"].get<double>(), 20.1);
  EXPECT_EQ(j["bridges"]["STATUS_MAVLINK_1"]["setpoint_hz_samples"], 1);
  EXPECT_EQ(j["bridges"]["STATUS_MAVLINK_1"]["states"]["lost"], 1);
}
